"""Tests of the command line interface (``knotshift demo``, ``knotshift plan``)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import knotshift
from knotshift import examples
from knotshift.cli import InputError, main, parse_points, read_points

# The directory holding the knotshift package this test process imported (the installed
# wheel in CI, the source tree with a built module in development), for subprocesses.
PACKAGE_PARENT = Path(knotshift.__file__).resolve().parents[1]
DEMO_PATHS = ("triangle", "circle", "random_smooth")


def _env() -> dict[str, str]:
    """The environment for a subprocess: the same knotshift package first on PYTHONPATH."""
    env = dict(os.environ)
    parts = [str(PACKAGE_PARENT)]
    if env.get("PYTHONPATH"):
        parts.append(env["PYTHONPATH"])
    env["PYTHONPATH"] = os.pathsep.join(parts)
    return env


def _run(*args: str, stdin: str | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "knotshift", *args],
        input=stdin,
        capture_output=True,
        text=True,
        env=_env(),
        timeout=120,
    )


def _demo_rows(stdout: str) -> dict[str, list[str]]:
    rows = {}
    for line in stdout.splitlines():
        cells = line.split()
        if cells and cells[0] in DEMO_PATHS:
            rows[cells[0]] = cells
    return rows


def _header_index(stdout: str) -> dict[str, int]:
    """Column positions of the demo table, from its header (titles are split on 2+ blanks)."""
    for line in stdout.splitlines():
        if line.startswith("path "):
            titles = re.split(r"\s{2,}", line.strip())
            return {t: i for i, t in enumerate(titles)}
    raise AssertionError(f"no table header in:\n{stdout}")


def _write_circle(path: Path, header: bool) -> np.ndarray:
    pts = examples.circle(40)
    with path.open("w") as fh:
        fh.write("# a circle, radius 1 m\n\n")
        if header:
            fh.write("x, y\n")
        for p in pts:
            fh.write(f"{float(p[0])!r},{float(p[1])!r}\n")
    return pts


def _assert_clean_error(err: str) -> None:
    assert "Traceback" not in err
    assert err.startswith("knotshift: error: ")


# ------------------------------------------------------------------------------------------
# demo


def test_demo_table(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo"]) == 0
    out = capsys.readouterr().out
    col = _header_index(out)
    rows = _demo_rows(out)
    assert set(rows) == set(DEMO_PATHS)
    expected_points = {"triangle": 30, "circle": 60, "random_smooth": 200}
    expected_dim = {"triangle": 2, "circle": 2, "random_smooth": 6}
    for name, cells in rows.items():
        assert len(cells) == len(col), cells
        assert int(cells[col["points"]]) == expected_points[name]
        assert int(cells[col["dim"]]) == expected_dim[name]
        vmax, amax = examples.DEFAULT_BOUNDS[name]
        assert float(cells[col["V"]]) == vmax and float(cells[col["A"]]) == amax
        initial = float(cells[col["T uniform [s]"]])
        planned = float(cells[col["T planned [s]"]])
        assert 0 < planned < initial
        assert float(cells[col["ratio"]]) == pytest.approx(planned / initial, abs=2e-3)
        # Within the bounds (printed to 6 decimals) and some bound binds.
        worst_v = float(cells[col["max|v|/V"]])
        worst_a = float(cells[col["max|a|/A"]])
        assert worst_v <= 1.0 and worst_a <= 1.0
        assert max(worst_v, worst_a) >= 0.9999
        assert int(cells[col["sweeps"]].rstrip("*")) >= 1
        assert int(cells[col["removed"]]) >= 0
        assert float(cells[col["time [ms]"]]) >= 0
    # The triangle row agrees with the library.
    traj = knotshift.plan(examples.triangle(30), 0.5, 2.0)
    assert float(rows["triangle"][col["T planned [s]"]]) == pytest.approx(traj.duration, abs=1e-4)


def test_demo_out_writes_triangle(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out_dir = tmp_path / "new" / "dir"
    assert main(["demo", "--out", str(out_dir)]) == 0
    assert "demo_triangle.csv" in capsys.readouterr().out
    path = out_dir / "demo_triangle.csv"
    assert path.read_text().splitlines()[0] == "t,x0,x1,v0,v1,a0,a1"
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    traj = knotshift.plan(examples.triangle(30), 0.5, 2.0)
    assert data[0, 0] == 0.0
    assert data[-1, 0] == pytest.approx(traj.duration, rel=1e-12)
    np.testing.assert_allclose(np.diff(data[:-1, 0]), 0.005, rtol=1e-9)
    pts = examples.triangle(30)
    np.testing.assert_allclose(data[0, 1:3], pts[0], atol=1e-12)
    np.testing.assert_allclose(data[-1, 1:3], pts[-1], atol=1e-12)
    assert np.all(np.abs(data[:, 3:5]) <= 0.5 * (1 + 1e-9))
    assert np.all(np.abs(data[:, 5:7]) <= 2.0 * (1 + 1e-9))


# ------------------------------------------------------------------------------------------
# plan


@pytest.mark.parametrize("header", [True, False])
def test_plan_round_trip(tmp_path: Path, capsys: pytest.CaptureFixture[str], header: bool) -> None:
    src = tmp_path / "circle.csv"
    pts = _write_circle(src, header)
    out = tmp_path / "out.csv"
    vmax, amax, dt = [1.0, 0.8], 2.0, 0.004
    argv = ["plan", str(src), "--vmax", *map(str, vmax), "--amax", str(amax), "--dt", str(dt)]
    assert main([*argv, "-o", str(out)]) == 0
    captured = capsys.readouterr()
    assert captured.out == ""
    summary = captured.err.strip().splitlines()
    assert len(summary) == 1 and "duration" in summary[0] and "knots removed" in summary[0]

    names = ["x", "y"] if header else ["x0", "x1"]
    vel_names = ["v_x", "v_y"] if header else ["v0", "v1"]
    acc_names = ["a_x", "a_y"] if header else ["a0", "a1"]
    assert out.read_text().splitlines()[0].split(",") == ["t", *names, *vel_names, *acc_names]

    data = np.loadtxt(out, delimiter=",", skiprows=1)
    traj = knotshift.plan(pts, vmax, amax)
    t, pos, vel, acc = data[:, 0], data[:, 1:3], data[:, 3:5], data[:, 5:7]
    assert f"{traj.duration:.6g}" in summary[0]
    assert t[0] == 0.0
    assert t[-1] == pytest.approx(traj.duration, rel=1e-12)
    assert np.all(np.diff(t) > 0)
    np.testing.assert_allclose(np.diff(t[:-1]), dt, rtol=1e-9)
    assert np.all(np.abs(vel) <= np.asarray(vmax) * (1 + 1e-9))
    assert np.all(np.abs(acc) <= amax * (1 + 1e-9))
    assert np.all(np.abs(vel[[0, -1]]) < 1e-9)
    np.testing.assert_allclose(pos[0], pts[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(pos[-1], pts[-1], rtol=0, atol=1e-12)
    # The file holds exactly the library's samples.
    _, p_ref, v_ref, a_ref = traj.sample(dt)
    np.testing.assert_array_equal(pos, p_ref)
    np.testing.assert_array_equal(vel, v_ref)
    np.testing.assert_array_equal(acc, a_ref)


def test_plan_options_passed_through(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "circle.csv"
    pts = _write_circle(src, header=False)
    out = tmp_path / "out.csv"
    argv = ["plan", str(src), "--vmax", "1", "--amax", "2", "--norm", "euclidean"]
    argv += ["--eta", "0.01", "--eps", "1e-4", "--no-remove-knots", "--max-sweeps", "1"]
    assert main([*argv, "-o", str(out)]) == 0
    err = capsys.readouterr().err
    traj = knotshift.plan(
        pts, 1.0, 2.0, norm="euclidean", eta=0.01, eps=1e-4, remove_knots=False, max_sweeps=1
    )
    assert traj.stats.knots_removed == 0
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert data[-1, 0] == pytest.approx(traj.duration, rel=1e-12)
    assert np.all(np.hypot(data[:, 3], data[:, 4]) <= 1.0 * (1 + 1e-9))
    if not traj.stats.converged:
        assert "NOT converged" in err


def _write_points(path: Path, pts: np.ndarray) -> Path:
    """``pts`` as a header-less CSV at ``path``, to full precision."""
    np.savetxt(path, pts, delimiter=",", fmt="%.17g")
    return path


def test_plan_jerk_and_exact_velocity_passed_through(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # Sparse points, where the exact velocity bound shortens the motion and the polygon bound
    # is exceeded; the written samples hold the bounds (velocity and acceleration by the
    # file's columns, the jerk by the trajectory the CLI planned).
    pts = examples.circle(12)
    src = _write_points(tmp_path / "circle.csv", pts)
    out = tmp_path / "out.csv"
    argv = ["plan", str(src), "--vmax", "0.5", "--amax", "20", "--jmax", "200", "150"]
    assert main([*argv, "--exact-velocity", "-o", str(out)]) == 0
    err = capsys.readouterr().err
    traj = knotshift.plan(pts, 0.5, 20.0, jmax=[200.0, 150.0], exact_velocity=True)
    poly = knotshift.plan(pts, 0.5, 20.0, jmax=[200.0, 150.0])
    assert traj.duration < poly.duration * 0.99, (traj.duration, poly.duration)
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert data[-1, 0] == pytest.approx(traj.duration, rel=1e-12)
    assert f"{traj.duration:.6g}" in err
    assert np.all(np.abs(data[:, 3:5]) <= 0.5 * (1 + 1e-9))
    assert np.all(np.abs(data[:, 5:7]) <= 20.0 * (1 + 1e-9))
    report = traj.verify()
    assert report.ok and report.jerk_ratio <= 1 + 1e-9, report
    x1 = traj.derivative_control_points()[0]
    assert float(np.max(np.abs(3.0 * x1))) > 0.5 * 1.001  # beyond the polygon bound


def _summary_duration(err: str) -> float:
    match = re.search(r"duration (\S+) s", err)
    assert match, err
    return float(match.group(1))


@pytest.mark.parametrize(
    ("name", "points"),
    [("circle", examples.circle(40)), ("random_smooth", examples.random_smooth(60, 6, 0))],
)
def test_plan_methods(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str, points: np.ndarray
) -> None:
    src = tmp_path / "in.csv"
    np.savetxt(src, points, delimiter=",", fmt="%.17g")
    vmax, amax = examples.DEFAULT_BOUNDS[name]
    argv = ["plan", str(src), "--vmax", str(vmax), "--amax", str(amax)]
    printed, written = {}, {}
    for method in ("interior-point", "sweep", None):
        out = tmp_path / f"{method}.csv"
        extra = [] if method is None else ["--method", method]
        assert main([*argv, *extra, "-o", str(out)]) == 0
        err = capsys.readouterr().err
        shown = method or "interior-point"  # the default
        assert f"method {shown}:" in err
        assert ("Newton steps" in err) == (shown == "interior-point")
        printed[method] = _summary_duration(err)
        written[method] = np.loadtxt(out, delimiter=",", skiprows=1)[-1, 0]
        traj = knotshift.plan(points, vmax, amax, method=shown)
        assert written[method] == pytest.approx(traj.duration, rel=1e-12)
        assert f"{traj.duration:.6g}" in err
    # The default is the interior-point method, and it is never longer than the sweep.
    assert (tmp_path / "None.csv").read_bytes() == (tmp_path / "interior-point.csv").read_bytes()
    assert printed["interior-point"] <= printed["sweep"]
    assert written["interior-point"] <= written["sweep"]
    # On these smooth paths the joint solve is clearly shorter, not just as short.
    assert written["interior-point"] < 0.99 * written["sweep"]


def test_plan_unknown_method_is_a_usage_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    src = tmp_path / "circle.csv"
    _write_circle(src, header=False)
    argv = ["plan", str(src), "--vmax", "1", "--amax", "2", "--method", "newton", "-o", "-"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    last = err.splitlines()[-1]
    assert last.startswith("knotshift: error: argument --method: ")
    assert "interior-point" in last and "sweep" in last


def test_demo_methods(capsys: pytest.CaptureFixture[str]) -> None:
    planned = {}
    for method in ("interior-point", "sweep"):
        assert main(["demo", "--method", method]) == 0
        out = capsys.readouterr().out
        assert f"method {method}" in out
        col = _header_index(out)
        rows = _demo_rows(out)
        planned[method] = {n: float(c[col["T planned [s]"]]) for n, c in rows.items()}
        traj = knotshift.plan(examples.triangle(30), 0.5, 2.0, method=method)
        assert planned[method]["triangle"] == pytest.approx(traj.duration, abs=1e-4)
    for name in DEMO_PATHS:
        assert planned["interior-point"][name] <= planned["sweep"][name]


def test_plan_to_stdout(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "circle.csv"
    _write_circle(src, header=True)
    assert main(["plan", str(src), "--vmax", "1", "--amax", "2", "-o", "-"]) == 0
    captured = capsys.readouterr()
    lines = captured.out.splitlines()
    assert lines[0] == "t,x,y,v_x,v_y,a_x,a_y"
    assert len(lines) > 100
    assert "duration" in captured.err


# ------------------------------------------------------------------------------------------
# errors


def _plan_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str | None, *extra: str
) -> str:
    """Run ``plan`` on a file with ``text`` (None: a missing file), expect exit 1, return stderr."""
    src = tmp_path / "in.csv"
    if text is not None:
        src.write_text(text)
    out = tmp_path / "out.csv"
    args = list(extra) or ["--vmax", "1", "--amax", "2"]
    assert main(["plan", str(src), *args, "-o", str(out)]) == 1
    captured = capsys.readouterr()
    _assert_clean_error(captured.err)
    assert not out.exists()
    return captured.err


def test_error_nan(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    err = _plan_error(tmp_path, capsys, "x,y\n0,0\n1,NaN\n2,0\n")
    assert "'NaN'" in err and "in.csv:3" in err and "column 2" in err


def test_error_inf(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    err = _plan_error(tmp_path, capsys, "0,0\n1,1\n-inf,0\n")
    assert "'-inf'" in err and "in.csv:3" in err


def test_error_malformed_value(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    err = _plan_error(tmp_path, capsys, "# comment\n0,0\n\n1,1\n1,abc\n2,2\n")
    assert "in.csv:5" in err and "'abc'" in err


def test_error_wrong_column_count(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    err = _plan_error(tmp_path, capsys, "0,0\n1,1\n2,2,2\n")
    assert "in.csv:3" in err and "3 columns" in err and "expected 2" in err


def test_error_wrong_separator(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    err = _plan_error(tmp_path, capsys, "0 0\n1 1\n")
    assert "in.csv:1" in err and "commas" in err


def test_error_empty_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    err = _plan_error(tmp_path, capsys, "# nothing\n\n")
    assert "no data lines" in err


def test_error_missing_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    err = _plan_error(tmp_path, capsys, None)
    assert "in.csv" in err and "no such file" in err


@pytest.mark.parametrize("value", ["0", "-1", "nan", "inf"])
def test_error_nonpositive_vmax(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], value: str
) -> None:
    err = _plan_error(tmp_path, capsys, "0,0\n1,1\n", "--vmax", value, "--amax", "2")
    assert "vmax" in err


def test_error_nonpositive_amax(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    err = _plan_error(tmp_path, capsys, "0,0\n1,1\n", "--vmax", "1", "--amax", "0")
    assert "amax" in err


def test_error_wrong_number_of_vmax(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    err = _plan_error(tmp_path, capsys, "0,0\n1,1\n", "--vmax", "1", "2", "3", "--amax", "2")
    assert "vmax" in err and "3" in err


def test_error_euclidean_needs_one_bound(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    args = ("--vmax", "1", "2", "--amax", "2", "--norm", "euclidean")
    err = _plan_error(tmp_path, capsys, "0,0\n1,1\n", *args)
    assert "vmax" in err and "euclidean" in err


def test_error_bad_dt(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    err = _plan_error(tmp_path, capsys, "0,0\n1,1\n", "--vmax", "1", "--amax", "2", "--dt", "0")
    assert "dt" in err


def test_error_identical_points(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    err = _plan_error(tmp_path, capsys, "1,1\n1,1\n1,1\n")
    assert "identical" in err


def test_error_unwritable_output(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "in.csv"
    src.write_text("0,0\n1,1\n")
    out = tmp_path / "missing" / "out.csv"
    assert main(["plan", str(src), "--vmax", "1", "--amax", "2", "-o", str(out)]) == 1
    err = capsys.readouterr().err
    _assert_clean_error(err)
    assert str(out) in err


@pytest.mark.parametrize(
    "argv",
    [
        [],
        ["bogus"],
        ["plan"],
        ["plan", "in.csv", "--vmax", "1", "--amax", "2"],  # no -o
        ["plan", "in.csv", "--amax", "2", "-o", "-"],  # no --vmax
        ["plan", "in.csv", "--vmax", "fast", "--amax", "2", "-o", "-"],
        ["plan", "in.csv", "--vmax", "1", "--amax", "2", "--norm", "l1", "-o", "-"],
        ["plan", "in.csv", "--vmax", "1", "--amax", "2", "--max-sweeps", "2.5", "-o", "-"],
    ],
)
def test_usage_errors_exit_2(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert err.splitlines()[-1].startswith("knotshift: error: ")


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"knotshift {knotshift.__version__}"


def test_help(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", "--help"]) == 0
    out = capsys.readouterr().out
    for option in ("--vmax", "--amax", "--dt", "--eta", "--eps", "--norm", "--tolerance"):
        assert option in out


# ------------------------------------------------------------------------------------------
# parser unit tests


def test_parse_points_header_comments_and_line_numbers() -> None:
    lines = ["# header follows", "", ' "j1" , j2 ', "1, 2", "  # skip", "3,4", "5,6\r"]
    table = parse_points(lines, "f.csv")
    assert table.names == ("j1", "j2")
    np.testing.assert_array_equal(table.points, [[1, 2], [3, 4], [5, 6]])
    assert table.lines == (4, 6, 7)


def test_read_points_utf8_bom(tmp_path: Path) -> None:
    src = tmp_path / "bom.csv"
    src.write_bytes("\ufeffx,y\r\n0,0\r\n1,2\r\n".encode())
    table = read_points(str(src))
    assert table.names == ("x", "y")
    np.testing.assert_array_equal(table.points, [[0, 0], [1, 2]])


def test_parse_points_rejects_repeated_output_names() -> None:
    with pytest.raises(InputError, match="repeated"):
        parse_points(["x,v_x", "0,0", "1,1"], "f.csv")


# ------------------------------------------------------------------------------------------
# python -m knotshift in a subprocess


def test_subprocess_round_trip(tmp_path: Path) -> None:
    src = tmp_path / "circle.csv"
    pts = _write_circle(src, header=True)
    proc = _run("plan", str(src), "--vmax", "1", "--amax", "2", "-o", "-")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0] == "t,x,y,v_x,v_y,a_x,a_y"
    data = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    traj = knotshift.plan(pts, 1.0, 2.0)
    assert data[0, 0] == 0.0 and data[-1, 0] == pytest.approx(traj.duration, rel=1e-12)
    np.testing.assert_allclose(data[[0, -1], 1:3], pts[[0, -1]], rtol=0, atol=1e-12)
    assert "knots removed" in proc.stderr


def test_subprocess_demo_and_version() -> None:
    proc = _run("demo")
    assert proc.returncode == 0, proc.stderr
    assert set(_demo_rows(proc.stdout)) == set(DEMO_PATHS)
    proc = _run("--version")
    assert proc.returncode == 0
    assert proc.stdout.strip() == f"knotshift {knotshift.__version__}"


def test_subprocess_errors_without_traceback(tmp_path: Path) -> None:
    bad = tmp_path / "bad.csv"
    bad.write_text("0,0\n1,oops\n")
    proc = _run("plan", str(bad), "--vmax", "1", "--amax", "2", "-o", "-")
    assert proc.returncode == 1
    assert "Traceback" not in proc.stderr
    assert f"knotshift: error: {bad}:2" in proc.stderr
    proc = _run("plan", str(tmp_path / "nope.csv"), "--vmax", "1", "--amax", "2", "-o", "-")
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    proc = _run("plan", "-", "--vmax", "1", "--amax", "2", "-o", "-", stdin="0,0\n1,nan\n")
    assert proc.returncode == 1 and "'nan'" in proc.stderr and "<stdin>:2" in proc.stderr
    proc = _run("plan", str(bad), "--vmax", "1")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.splitlines()[-1].startswith("knotshift: error: ")


# ------------------------------------------------------------------------------------------
# plan: G-code, the arm, plots, progress

GCODE = Path(__file__).parent / "fixtures" / "gcode" / "part_mm.nc"


def test_plan_gcode(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out.csv"
    argv = ["plan", "--gcode", str(GCODE), "--vmax", "200", "--amax", "1000", "-o", str(out)]
    assert main([*argv, "--chord", "0.05", "--spacing", "5"]) == 0
    err = capsys.readouterr().err
    assert "contour error" in err
    assert out.read_text().splitlines()[0] == "t,x,y,v_x,v_y,a_x,a_y"
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    contour = knotshift.read_gcode(GCODE).contour
    pts = contour.sample(tolerance=0.05, max_spacing=5.0)
    traj = knotshift.plan(pts, 200.0, 1000.0)
    assert data[-1, 0] == pytest.approx(traj.duration, rel=1e-12)
    np.testing.assert_allclose(data[[0, -1], 1:3], [contour.start, contour.end], atol=1e-9)
    assert np.all(np.abs(data[:, 3:5]) <= 200 * (1 + 1e-9))
    assert f"contour error {traj.contour_error(contour):.6g}" in err


def test_plan_gcode_in_joint_space(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out.csv"
    argv = ["plan", "--gcode", str(GCODE), "--arm", "1000", "800", "--vmax", "2"]
    argv += ["--amax", "8", "--tolerance", "0.05", "--spacing", "5", "-o", str(out)]
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert "joint space of TwoLinkArm(l1=1000, l2=800" in err
    header = out.read_text().splitlines()[0].split(",")
    assert header[:3] == ["t", "phi1", "phi2"] and header[-3:] == ["x", "y", "path_velocity"]
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    arm = knotshift.TwoLinkArm(1000.0, 800.0)
    contour = knotshift.read_gcode(GCODE).contour
    pts = contour.sample(tolerance=0.01, max_spacing=5.0)
    traj = knotshift.plan(arm.inverse(pts), 2.0, 8.0, tolerance=0.05, arm=arm)
    assert data[-1, 0] == pytest.approx(traj.duration, rel=1e-12)
    np.testing.assert_array_equal(data[:, 1:3], traj(data[:, 0]))
    np.testing.assert_allclose(data[:, 7:9], arm.forward(data[:, 1:3]), atol=1e-9)
    np.testing.assert_allclose(data[[0, -1], 7:9], [contour.start] * 2, atol=1e-9)
    assert np.all(np.abs(data[:, 5:7]) <= 8 * (1 + 1e-9))
    assert f"contour error {traj.contour_error(contour):.6g}" in err


def test_plan_csv_with_arm_and_joint_limits(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    src = tmp_path / "tri.csv"
    pts = knotshift.Contour.polygon([(-0.7, 0.7), (-0.1, 0.8), (-0.5, 1.3)]).sample(30)
    src.write_text("x,y\n" + "".join(f"{float(p[0])!r},{float(p[1])!r}\n" for p in pts))
    out = tmp_path / "out.csv"
    argv = ["plan", str(src), "--arm", "1", "0.8", "--vmax", "3", "--amax", "10", "-o", str(out)]
    assert main(argv) == 0
    assert "contour error" in capsys.readouterr().err
    assert out.read_text().splitlines()[0].startswith("t,phi1,phi2,v_phi1")
    # Tighter joint limits (degrees) put the first corner (phi1 = 87.6 deg) out of range.
    assert main([*argv, "--joint-limits", "25", "80", "48", "150"]) == 1
    err = capsys.readouterr().err
    _assert_clean_error(err)
    assert f"{src}:2: point (-0.7, 0.7) is outside the working area of the arm" in err
    assert "above the joint limit phi1 <= " in err


def test_plan_gcode_errors_name_the_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    bad = tmp_path / "bad.nc"
    bad.write_text("G21 G90\nG0 X0 Y0\nG1 X10 Z-1\n")
    argv = ["plan", "--gcode", str(bad), "--vmax", "1", "--amax", "1", "-o", "-"]
    assert main(argv) == 1
    err = capsys.readouterr().err
    _assert_clean_error(err)
    assert f"{bad}:3: word 'Z-1'" in err
    # A contour point outside the arm's working area: the G-code line of its element.
    far = tmp_path / "far.nc"
    far.write_text("G21 G90\nG0 X-600 Y750\nG1 X-300\nG1 X3000\n")
    assert main(["plan", "--gcode", str(far), "--arm", "1000", "800", *argv[3:]]) == 1
    err = capsys.readouterr().err
    assert f"{far}:4: point (" in err and "is outside the working area of the arm" in err


@pytest.mark.parametrize(
    "extra",
    [
        ["--gcode", str(GCODE), "in.csv"],  # both inputs
        [],  # neither
        ["in.csv", "--joint-limits", "25", "106", "48", "150"],  # limits without an arm
    ],
)
def test_plan_input_usage_errors(extra: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", *extra, "--vmax", "1", "--amax", "1", "-o", "-"]) == 2
    err = capsys.readouterr().err
    assert err.splitlines()[-1].startswith("knotshift: error: plan: ")


def test_plan_plot(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    image = pytest.importorskip("matplotlib.image")
    png = tmp_path / "plot.png"
    argv = ["plan", "--gcode", str(GCODE), "--arm", "1000", "800", "--vmax", "2", "--amax", "8"]
    assert main([*argv, "--spacing", "10", "-o", str(tmp_path / "o.csv"), "--plot", str(png)]) == 0
    assert f"plot -> {png}" in capsys.readouterr().err
    pixels = image.imread(png)
    assert pixels.ndim == 3 and pixels.shape[0] > 500
    assert len(np.unique(pixels.reshape(-1, pixels.shape[-1])[:, :3].round(2), axis=0)) > 20


def test_plan_plot_without_matplotlib(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)
    src = tmp_path / "in.csv"
    _write_circle(src, header=False)
    out = tmp_path / "out.csv"
    argv = ["plan", str(src), "--vmax", "1", "--amax", "2", "-o", str(out), "--plot", "p.png"]
    assert main(argv) == 1
    err = capsys.readouterr().err
    _assert_clean_error(err)
    assert "--plot p.png: plotting needs matplotlib: pip install 'knotshift[plot]'" in err
    assert not out.exists()  # checked before any work


def test_progress_bar_on_stderr(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from knotshift import cli

    src = tmp_path / "in.csv"
    _write_circle(src, header=False)
    out = tmp_path / "out.csv"
    argv = ["plan", str(src), "--vmax", "1", "--amax", "2", "-o", str(out)]
    # Not a terminal: no bar, one summary line.
    assert main(argv) == 0
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    # Forced, and with no delay: the bar is drawn and finished.
    monkeypatch.setenv("KNOTSHIFT_PROGRESS", "always")
    monkeypatch.setattr(cli, "PROGRESS_DELAY", 0.0)
    slow = cli.plan

    def plan_slowly(*args, **kwargs):
        import time

        time.sleep(0.3)
        return slow(*args, **kwargs)

    monkeypatch.setattr(cli, "plan", plan_slowly)
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert "\rknotshift: [" in err and "planning" in err
    assert "[########################] 3/3 done" in err
    assert err.strip().splitlines()[-1].startswith("knotshift: 40 points")
    monkeypatch.setenv("KNOTSHIFT_PROGRESS", "never")
    assert main(argv) == 0
    assert "\r" not in capsys.readouterr().err


def test_plan_decimates_dense_points_unless_told_not_to(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # A dense fast circle sits at the eta floor; the default halves its floor runs.
    pts = examples.circle(300)
    src = _write_points(tmp_path / "dense.csv", pts)
    argv = ["plan", str(src), "--vmax", "10", "--amax", "200"]
    ends = {}
    for flag, extra in ((True, []), (False, ["--no-decimate"])):
        out = tmp_path / f"out_{flag}.csv"
        assert main([*argv, *extra, "-o", str(out)]) == 0
        capsys.readouterr()
        traj = knotshift.plan(pts, 10.0, 200.0, decimate=flag)
        ends[flag] = np.loadtxt(out, delimiter=",", skiprows=1)[-1, 0]
        assert ends[flag] == pytest.approx(traj.duration, rel=1e-12), flag
    assert ends[True] < 0.8 * ends[False], ends
