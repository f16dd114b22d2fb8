"""``plan(..., multistart=True)``: the interior-point method also runs from the sweep method's
result and keeps the shortest motion (plan.rs ``interior_point_on``, reference
``_interior_point``).

- never longer than the default, every bound holding by dense evaluation;
- shorter where the two starts end in different local optima: the Fig. 2 triangle, and noisy
  smooth paths with knot removal (the sweeps' removals are the better start there);
- the same as the NumPy reference;
- no effect with ``method="sweep"``; ``plan_many`` and the CLI pass it on.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import knotshift
from knotshift import examples
from knotshift import reference as ref
from knotshift.cli import main

from checks import check_trajectory


def noisy_smooth(seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A smooth random path of 50-200 points in 2-3 axes with 2% noise (a measured path)."""
    rng = np.random.default_rng(700 + seed)
    m, d = int(rng.integers(50, 200)), int(rng.integers(2, 4))
    pts = examples.random_smooth(m, d, seed) + 0.02 * rng.normal(size=(m, d))
    return pts, 10 ** rng.uniform(-0.5, 0.5, d), 10 ** rng.uniform(0, 1, d)


def walk(seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A jagged random walk of 5-40 points in 1-3 axes."""
    rng = np.random.default_rng(900 + seed)
    m, d = int(rng.integers(5, 40)), int(rng.integers(1, 4))
    pts = np.cumsum(rng.normal(size=(m, d)), axis=0)
    return pts, 10 ** rng.uniform(-0.5, 0.5, d), 10 ** rng.uniform(0, 1, d)


CASES = [("noisy", s) for s in range(12)] + [("walk", s) for s in range(8)]


@pytest.mark.parametrize(("kind", "seed"), CASES)
def test_multistart_is_never_longer_and_holds_the_bounds(kind: str, seed: int) -> None:
    pts, v, a = (noisy_smooth if kind == "noisy" else walk)(seed)
    for jmax in (None, 4.0 * a * a / v):
        label = f"{kind} seed {seed} jmax {jmax is not None}"
        base = knotshift.plan(pts, v, a, jmax=jmax)
        multi = knotshift.plan(pts, v, a, jmax=jmax, multistart=True)
        assert multi.duration <= base.duration * (1 + 1e-12), (label, multi.duration, base.duration)
        assert multi.stats.newton_steps >= base.stats.newton_steps, label
        check_trajectory(multi, pts, v, a, label=label)
        rep = multi.verify()
        assert rep.ok, (label, rep.problems)


def option_case(seed: int) -> tuple[np.ndarray, object, object, dict]:
    """A walk, a noisy smooth path or a point cloud with one option set: a contour tolerance,
    the exact velocity bound, a jerk bound, no removal or no decimation; a third Euclidean."""
    rng = np.random.default_rng(4000 + seed)
    d, m = int(rng.integers(1, 4)), int(rng.integers(10, 60))
    kind = seed % 3
    if kind == 0:
        pts = np.cumsum(rng.normal(size=(m, d)), axis=0)
    elif kind == 1:
        pts = examples.random_smooth(m, d, seed) + 0.02 * rng.normal(size=(m, d))
    else:
        pts = rng.uniform(-1.0, 1.0, (m, d))
    norm = "euclidean" if seed % 3 == 1 else "axis"
    if norm == "euclidean":
        v, a = float(10 ** rng.uniform(-0.5, 0.5)), float(10 ** rng.uniform(0.0, 1.0))
    else:
        v, a = 10 ** rng.uniform(-0.5, 0.5, d), 10 ** rng.uniform(0.0, 1.0, d)
    options = [
        {"tolerance": float(0.05 * np.ptp(pts))},
        {"exact_velocity": True},
        {"jmax": float(4.0 * np.max(a) ** 2 / np.min(v))},
        {"remove_knots": False},
        {"decimate": False},
    ]
    return pts, v, a, {"norm": norm, **options[seed % len(options)]}


@pytest.mark.parametrize("seed", [*range(30), 316])
def test_multistart_is_never_longer_with_any_option(seed: int) -> None:
    # With the exact velocity bound the polygon candidate also runs without multistart, as the
    # default runs it: its polishing sweeps need not shorten a shorter start (Euclidean cases
    # were a few 1e-9 longer when it ran with multistart only; seed 316 is the one of 400
    # here).
    pts, v, a, kw = option_case(seed)
    base = knotshift.plan(pts, v, a, **kw)
    multi = knotshift.plan(pts, v, a, multistart=True, **kw)
    label = f"seed {seed} {kw}"
    assert multi.duration <= base.duration * (1 + 1e-12), (label, multi.duration, base.duration)
    check_trajectory(multi, pts, v, a, norm=kw["norm"], label=label)
    assert multi.verify().ok, label


def exact_multistart_case() -> tuple[np.ndarray, float, float]:
    """A 32-point 4-D smooth path (scaled by 7e5) from a stress run, where the polygon
    candidate without ``multistart`` left the exact bound with ``multistart`` at 47.80 s,
    longer than the polygon bound's 47.44 s with it."""
    data = np.load(Path(__file__).parent / "fixtures" / "exact_multistart.npz")
    return data["points"], float(data["vmax"]), float(data["amax"])


@pytest.mark.parametrize("seed", [*range(1, 30, 5), 264])
def test_the_exact_bound_with_multistart_is_never_longer(seed: int) -> None:
    # With both options plan also runs the polygon candidate as plan runs it with multistart
    # (polished by the exact sweeps): no longer than the polygon bound with multistart, nor
    # than the exact bound without it.
    if seed == 264:
        pts, v, a = exact_multistart_case()
        kw: dict = {}
    else:
        pts, v, a, kw = option_case(seed)
        assert kw.pop("exact_velocity")
    both = knotshift.plan(pts, v, a, exact_velocity=True, multistart=True, **kw)
    poly = knotshift.plan(pts, v, a, multistart=True, **kw)
    exact = knotshift.plan(pts, v, a, exact_velocity=True, **kw)
    label = f"seed {seed} {kw}: both {both.duration!r}, multistart {poly.duration!r}, "
    label += f"exact {exact.duration!r}"
    assert both.duration <= poly.duration, label
    assert both.duration <= exact.duration, label
    assert both.verify().ok, label
    check_trajectory(both, pts, v, a, norm=kw.get("norm", "axis"), label=label)


def test_multistart_shortens_the_triangle() -> None:
    # The barrier from the uniform stretch and from the sweeps' result end in different local
    # optima of problem (8) on the paper's own example.
    tri = examples.triangle(30)
    base = knotshift.plan(tri, 0.5, 2.0)
    multi = knotshift.plan(tri, 0.5, 2.0, multistart=True)
    assert multi.duration < 0.99 * base.duration, (multi.duration, base.duration)
    check_trajectory(multi, tri, 0.5, 2.0, label="triangle")


def test_multistart_pays_on_noisy_paths() -> None:
    # Measured on 100 such paths: 23 more than 1% shorter. Of these 12, at least two.
    gains = []
    for seed in range(12):
        pts, v, a = noisy_smooth(seed)
        base = knotshift.plan(pts, v, a).duration
        gains.append(1.0 - knotshift.plan(pts, v, a, multistart=True).duration / base)
    assert sum(g > 0.01 for g in gains) >= 2, gains


@pytest.mark.parametrize("seed", [0, 3, 5])
def test_multistart_matches_the_reference(seed: int) -> None:
    pts, v, a = walk(seed)
    for jmax in (None, 4.0 * a * a / v):
        rust = knotshift.plan(pts, v, a, jmax=jmax, multistart=True)
        spec = ref.plan(pts, v, a, jmax=jmax, multistart=True)
        info = f"walk seed {seed} jmax {jmax is not None}"
        assert rust.duration == pytest.approx(spec.duration, rel=1e-7), info
        assert list(rust.removed_points) == spec.removed_points, info
        assert rust.stats.newton_steps == spec.stats["newton_steps"], info
        assert rust.stats.sweeps == spec.stats["sweeps"], info


@pytest.mark.parametrize("seed", [1, 4, 6])
def test_multistart_matches_the_reference_with_options(seed: int) -> None:
    # seed 1: Euclidean with the exact velocity bound; seed 4: per axis without decimation;
    # seed 6: per axis with the exact velocity bound.
    pts, v, a, kw = option_case(seed)
    rust = knotshift.plan(pts, v, a, multistart=True, **kw)
    spec = ref.plan(pts, v, a, multistart=True, **kw)
    info = f"seed {seed} {kw}"
    assert rust.duration == pytest.approx(spec.duration, rel=1e-7), info
    assert list(rust.removed_points) == spec.removed_points, info
    assert rust.stats.newton_steps == spec.stats["newton_steps"], info


def test_multistart_matches_the_reference_on_the_triangle() -> None:
    tri = examples.triangle(30)
    rust = knotshift.plan(tri, 0.5, 2.0, multistart=True)
    spec = ref.plan(tri, 0.5, 2.0, multistart=True)
    assert rust.duration == pytest.approx(spec.duration, rel=1e-7)
    assert list(rust.removed_points) == spec.removed_points
    assert rust.stats.newton_steps == spec.stats["newton_steps"]


def test_multistart_has_no_effect_on_the_sweep_method() -> None:
    pts, v, a = noisy_smooth(1)
    base = knotshift.plan(pts, v, a, method="sweep")
    multi = knotshift.plan(pts, v, a, method="sweep", multistart=True)
    assert np.array_equal(base.knots, multi.knots)
    assert np.array_equal(base.control_points, multi.control_points)


def test_plan_many_passes_multistart_on() -> None:
    paths = [examples.triangle(30), noisy_smooth(2)[0][:, :2]]
    many = knotshift.plan_many(paths, 0.5, 2.0, multistart=True)
    for p, got in zip(paths, many, strict=True):
        assert isinstance(got, knotshift.Trajectory)
        one = knotshift.plan(p, 0.5, 2.0, multistart=True)
        assert np.array_equal(got.knots, one.knots)


def test_cli_plan_takes_multistart(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    tri = examples.triangle(30)
    src = tmp_path / "tri.csv"
    np.savetxt(src, tri, delimiter=",", header="x,y", comments="")
    ends = {}
    for flag, extra in ((False, []), (True, ["--multistart"])):
        out = tmp_path / f"out_{flag}.csv"
        argv = ["plan", str(src), "--vmax", "0.5", "--amax", "2", *extra, "-o", str(out)]
        assert main(argv) == 0
        capsys.readouterr()
        ends[flag] = np.loadtxt(out, delimiter=",", skiprows=1)[-1, 0]
        want = knotshift.plan(tri, 0.5, 2.0, multistart=flag).duration
        assert ends[flag] == pytest.approx(want, rel=1e-12), flag
    assert ends[True] < ends[False]
