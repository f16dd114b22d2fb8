"""The paper's Fig. 2 end to end (``knotshift demo``): the triangle in the arm's working area,
planned in joint space, its table, CSV and three-panel PNG."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import knotshift
from knotshift import cli
from knotshift.cli import FIG2_ARM, FIG2_BOUNDS, FIG2_CORNERS, FIG2_TOLERANCE, fig2_example, main

EX = fig2_example()


def test_fig2_setup_is_the_papers() -> None:
    assert EX.points.shape == (30, 2)
    assert EX.arm == knotshift.TwoLinkArm(*FIG2_ARM)  # the seed robot's joint limits
    # The triangle, corners included, lies in the working area, and the planner's input is its
    # exact image in joint space.
    assert np.all(EX.arm.contains(EX.points))
    for corner in FIG2_CORNERS:
        assert np.any(np.all(EX.points == corner, axis=1))
    np.testing.assert_allclose(EX.arm.forward(EX.joints), EX.points, atol=1e-12)
    # Every point keeps a margin to the joint limits (the whole triangle, not only the points).
    dense = EX.arm.inverse(EX.contour.point(np.linspace(0, EX.contour.length, 2000)))
    lim = EX.arm.joint_limits
    assert np.all(dense > lim[:, 0] + np.deg2rad(5)) and np.all(dense < lim[:, 1] - np.deg2rad(5))


def test_fig2_plan_properties() -> None:
    traj = EX.trajectory
    vmax, amax = FIG2_BOUNDS
    assert traj.arm == EX.arm
    assert traj.duration < traj.stats.initial_duration
    assert np.all(traj.max_acceleration() <= amax * (1 + 1e-9))
    assert np.all(traj.max_velocity() <= vmax * (1 + 1e-9))
    # As in the paper, the acceleration bound governs and binds on both joints.
    assert np.all(traj.max_acceleration() >= amax * (1 - 1e-5))
    assert np.max(traj.max_velocity()) < vmax
    # The executed path starts and ends at rest at the first corner.
    xy, vel, _ = traj.cartesian([0.0, traj.duration])
    np.testing.assert_allclose(xy, [FIG2_CORNERS[0]] * 2, atol=1e-12)
    assert np.all(vel == 0.0)
    assert EX.deviation == knotshift.contour.deviation(traj, EX.contour, EX.arm)


def test_fig2_corners_are_visible_in_the_path_velocity() -> None:
    t, speed = EX.trajectory.path_velocity()
    t2, t3 = EX.corner_times
    assert 0 < t2 < t3 < EX.trajectory.duration
    peak = float(np.max(speed))
    for tc in (t2, t3):
        near = np.abs(t - tc) <= 0.05
        # The path velocity dips at a corner: below a quarter of its peak, a local minimum.
        assert np.min(speed[near]) < 0.25 * peak
        i = int(np.argmin(np.where(near, speed, np.inf)))
        assert abs(t[i] - tc) < 0.02
    # Between the corners the working point is fast again.
    between = (t > t2 + 0.2) & (t < t3 - 0.2)
    assert np.max(speed[between]) > 0.7 * peak


def _table_row(out: str, name: str) -> dict[str, str]:
    lines = out.splitlines()
    head = next(i for i, line in enumerate(lines) if line.startswith("case "))
    titles = re.split(r"\s{2,}", lines[head].strip())
    row = next(line for line in lines[head:] if line.startswith(name + " "))
    return dict(zip(titles, row.split()))


def test_demo_prints_the_fig2_table(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo"]) == 0
    out = capsys.readouterr().out
    row = _table_row(out, "fig2_arm")
    s = EX.trajectory.stats
    assert float(row["T uniform [s]"]) == pytest.approx(s.initial_duration, abs=1e-4)
    assert float(row["T planned [s]"]) == pytest.approx(s.duration, abs=1e-4)
    assert int(row["sweeps"]) == s.sweeps and int(row["removed"]) == s.knots_removed
    worst = EX.trajectory.max_acceleration() / FIG2_BOUNDS[1]
    assert float(row["max|a1|/A1"]) == pytest.approx(worst[0], abs=1e-6)
    assert float(row["max|a2|/A2"]) == pytest.approx(worst[1], abs=1e-6)
    assert float(row["contour dev [mm]"]) == pytest.approx(EX.deviation.hausdorff * 1e3, abs=1e-3)
    # The assumptions are stated: arm lengths, limits, bounds, tolerance (wrapped text).
    text = " ".join(out.split())
    assert "l1 = 1 m, l2 = 0.8 m" in text and "25..106 deg, 48..150 deg" in text
    assert f"V = {FIG2_BOUNDS[0]:g} rad/s, A = {FIG2_BOUNDS[1]:g} rad/s^2" in text
    assert f"contour tolerance {FIG2_TOLERANCE * 1e3:g} mm" in text
    assert " ".join(f"{tc:.3f} s" for tc in EX.corner_times).replace(" s ", " s and ") in text


def test_demo_writes_png_and_csv(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    image = pytest.importorskip("matplotlib.image")
    assert main(["demo", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    png, csv = tmp_path / "demo_fig2.png", tmp_path / "demo_fig2.csv"
    assert f"wrote {png}" in out and f"wrote {csv}" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    pixels = image.imread(png)
    assert pixels.shape[0] >= 600 and pixels.shape[1] >= 900
    # Not a blank canvas: the panels hold lines of several colours.
    assert len(np.unique(pixels.reshape(-1, pixels.shape[-1])[:, :3].round(2), axis=0)) > 50
    header = csv.read_text().splitlines()[0].split(",")
    assert header == [
        "t", "phi1", "phi2", "v_phi1", "v_phi2", "a_phi1", "a_phi2", "x", "y", "path_velocity",
    ]  # fmt: skip
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    traj = EX.trajectory
    assert data[-1, 0] == pytest.approx(traj.duration, rel=1e-12)
    np.testing.assert_array_equal(data[:, 1:3], traj(data[:, 0]))
    np.testing.assert_allclose(data[:, 7:9], EX.arm.forward(data[:, 1:3]), atol=1e-15)
    np.testing.assert_allclose(
        data[:, 9], traj.path_velocity(t=data[:, 0])[1], rtol=1e-14, atol=1e-15
    )


def test_demo_without_matplotlib_says_how_to_install(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import sys

    monkeypatch.setitem(sys.modules, "matplotlib", None)
    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)
    assert main(["demo", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "pip install 'knotshift[plot]'" in out
    assert not (tmp_path / "demo_fig2.png").exists()
    assert (tmp_path / "demo_fig2.csv").exists()


def test_fig2_table_function() -> None:
    table = cli.fig2_table(EX)
    assert table.splitlines()[0].startswith("case ")
    assert "fig2_arm" in table
