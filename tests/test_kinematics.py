"""The two-joint arm (``knotshift.TwoLinkArm``, Rust ``kinematics``), the working point's motion
of a planned trajectory, and planning in joint space with a Cartesian contour tolerance."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

import knotshift
from knotshift import examples
from knotshift import reference as ref
from knotshift.kinematics import SEED_JOINT_LIMITS_DEG

ARM = knotshift.TwoLinkArm(1.0, 0.8)
DEG = math.pi / 180.0


def _joint_grid(arm: knotshift.TwoLinkArm, n: int = 60) -> np.ndarray:
    """A grid over the joint limits, edges and corners included."""
    (a1, b1), (a2, b2) = arm.joint_limits
    p1, p2 = np.meshgrid(np.linspace(a1, b1, n), np.linspace(a2, b2, n))
    return np.c_[p1.ravel(), p2.ravel()]


# ------------------------------------------------------------------------------------------
# forward, inverse, Jacobian


def test_default_limits_are_the_seed_robots() -> None:
    np.testing.assert_allclose(ARM.joint_limits, np.deg2rad(SEED_JOINT_LIMITS_DEG), rtol=1e-15)
    assert SEED_JOINT_LIMITS_DEG == ((25.0, 106.0), (48.0, 150.0))
    same = knotshift.TwoLinkArm(1.0, 0.8, np.deg2rad(SEED_JOINT_LIMITS_DEG), degrees=False)
    assert same == ARM


def test_forward_is_the_papers_transformation() -> None:
    rng = np.random.default_rng(1)
    phi = rng.uniform(-4, 4, size=(500, 2))
    want = np.c_[
        np.cos(phi[:, 0]) + 0.8 * np.cos(phi.sum(1)), np.sin(phi[:, 0]) + 0.8 * np.sin(phi.sum(1))
    ]
    np.testing.assert_allclose(ARM.forward(phi), want, rtol=0, atol=1e-15)


@pytest.mark.parametrize("lengths", [(1.0, 0.8), (1000.0, 800.0), (0.3, 0.7), (1.0, 1.0)])
def test_round_trip_over_the_working_area(lengths) -> None:
    arm = knotshift.TwoLinkArm(*lengths)
    rng = np.random.default_rng(2)
    (a1, b1), (a2, b2) = arm.joint_limits
    phi = np.vstack([_joint_grid(arm), np.c_[rng.uniform(a1, b1, 5000), rng.uniform(a2, b2, 5000)]])
    xy = arm.forward(phi)
    back = arm.inverse(xy)
    scale = sum(lengths)
    assert np.max(np.abs(back - phi)) <= 1e-12
    assert np.max(np.abs(arm.forward(back) - xy)) <= 1e-12 * scale
    assert np.all(arm.contains(xy))


def test_inverse_of_a_single_point_and_shapes() -> None:
    phi = np.array([60 * DEG, 100 * DEG])
    xy = ARM.forward(phi)
    assert xy.shape == (2,) and ARM.inverse(xy).shape == (2,)
    np.testing.assert_allclose(ARM.inverse(xy), phi, atol=1e-12)
    assert ARM.jacobian(phi).shape == (2, 2)
    assert ARM.jacobian(np.stack([phi, phi])).shape == (2, 2, 2)
    assert ARM.contains(xy) is True
    for bad in (np.zeros(3), np.zeros((4, 3)), np.zeros((2, 2, 2))):
        with pytest.raises(knotshift.ShapeError, match=r"xy: must have shape \(2,\) or \(n, 2\)"):
            ARM.inverse(bad)
    with pytest.raises(knotshift.NonFiniteError, match=r"phi\[1, 0\] = NaN"):
        ARM.forward([[0.0, 1.0], [np.nan, 1.0]])


def test_jacobian_against_finite_differences() -> None:
    rng = np.random.default_rng(3)
    phi = rng.uniform(-3, 3, size=(300, 2))
    jac = ARM.jacobian(phi)
    h = 1e-5
    for col in range(2):
        e = np.zeros(2)
        e[col] = h
        # Fourth-order central difference: error ~ h^4 |f^(5)| ~ 1e-20.
        fd = (
            -ARM.forward(phi + 2 * e)
            + 8 * ARM.forward(phi + e)
            - 8 * ARM.forward(phi - e)
            + ARM.forward(phi - 2 * e)
        ) / (12 * h)
        np.testing.assert_allclose(jac[:, :, col], fd, rtol=0, atol=1e-10)
    # det J = l1 l2 sin(phi2).
    np.testing.assert_allclose(np.linalg.det(jac), 0.8 * np.sin(phi[:, 1]), atol=1e-14)


@pytest.mark.parametrize(
    ("phi_deg", "rule"),
    [
        ((24.9, 100.0), "below the joint limit phi1 >= "),
        ((106.1, 100.0), "above the joint limit phi1 <= "),
        ((60.0, 47.9), "below the joint limit phi2 >= "),
        ((60.0, 150.1), "above the joint limit phi2 <= "),
    ],
)
def test_seed_joint_limits_are_enforced(phi_deg, rule) -> None:
    phi = np.deg2rad(phi_deg)
    xy = ARM.forward(phi)
    inside = ARM.forward(np.deg2rad([[60.0, 100.0], [70.0, 90.0]]))
    pts = np.vstack([inside, xy, xy])
    with pytest.raises(knotshift.ReachError) as info:
        ARM.inverse(pts)
    msg = str(info.value)
    assert isinstance(info.value, knotshift.KnotshiftError)
    assert msg.startswith(f"xy[2] = ({float(xy[0])!r}, {float(xy[1])!r}): needs phi"), msg
    assert rule in msg and "outside the working area" in msg
    assert ARM.contains(pts).tolist() == [True, True, False, False]
    # Just inside the same limit is fine.
    inner = np.deg2rad(np.clip(phi_deg, [25.1, 48.1], [105.9, 149.9]))
    np.testing.assert_allclose(ARM.inverse(ARM.forward(inner)), inner, atol=1e-12)


def test_points_out_of_reach() -> None:
    with pytest.raises(knotshift.ReachError, match=r"xy\[1\] .*exceeds l1 \+ l2 = 1\.8"):
        ARM.inverse([[-0.5, 1.0], [0.0, 2.0]])
    with pytest.raises(knotshift.ReachError, match=r"xy\[0\] .*below \|l1 - l2\|"):
        ARM.inverse([[0.1, 0.05]])


def test_the_limits_make_the_transformation_one_to_one() -> None:
    # Every point of the working area has a second ("elbow down") solution, outside the limits.
    phi = _joint_grid(ARM, 25)
    beta = np.arctan2(0.8 * np.sin(phi[:, 1]), 1.0 + 0.8 * np.cos(phi[:, 1]))
    twin = np.c_[phi[:, 0] + 2 * beta, -phi[:, 1]]
    np.testing.assert_allclose(ARM.forward(twin), ARM.forward(phi), atol=1e-12)
    np.testing.assert_allclose(ARM.inverse(ARM.forward(twin)), phi, atol=1e-12)


def test_working_area_boundary_is_the_image_of_the_limits() -> None:
    edge = ARM.working_area(50)
    assert edge.shape == (201, 2)
    np.testing.assert_array_equal(edge[0], edge[-1])
    assert np.all(ARM.contains(edge))
    # Pushed outwards (away from the area's interior point), the boundary leaves the area.
    phi = ARM.inverse(edge[:-1])
    lo, hi = ARM.joint_limits[:, 0], ARM.joint_limits[:, 1]
    on_limit = np.isclose(phi, lo, atol=1e-12) | np.isclose(phi, hi, atol=1e-12)
    assert np.all(on_limit.any(axis=1))
    outward = phi + 1e-6 * np.where(np.isclose(phi, hi, atol=1e-12), 1.0, -1.0) * on_limit
    assert not np.any(ARM.contains(ARM.forward(outward)))


@pytest.mark.parametrize(
    ("args", "kwargs", "match"),
    [
        ((0.0, 1.0), {}, r"l1 = 0\.0: a link length must be a positive finite number"),
        ((1.0, -2.0), {}, r"l2 = -2\.0"),
        ((1.0, 1.0), {"joint_limits": ((50, 40), (48, 150))}, r"lower < upper"),
        ((1.0, 1.0), {"joint_limits": ((0, 400), (48, 150))}, r"shorter than a full turn"),
        ((1.0, 1.0), {"joint_limits": ((25, 106), (-10, 150))}, r"strictly inside \(0, pi\)"),
        ((1.0, 1.0), {"joint_limits": ((25, 106), (48, 180))}, r"strictly inside \(0, pi\)"),
    ],
)
def test_bad_arms_are_parameter_errors(args, kwargs, match) -> None:
    with pytest.raises(knotshift.ParameterError, match=match):
        knotshift.TwoLinkArm(*args, **kwargs)


def test_bad_limit_shape_and_mirror_arm() -> None:
    with pytest.raises(knotshift.ShapeError, match="joint_limits"):
        knotshift.TwoLinkArm(1, 1, joint_limits=(25, 106, 48, 150))
    mirror = knotshift.TwoLinkArm(1.0, 0.8, ((-106, -25), (-150, -48)))
    phi = np.deg2rad([[-60.0, -100.0], [-30.0, -50.0]])
    np.testing.assert_allclose(mirror.inverse(mirror.forward(phi)), phi, atol=1e-12)


def test_arm_pickles_and_prints() -> None:
    assert pickle.loads(pickle.dumps(ARM)) == ARM
    assert repr(ARM) == "TwoLinkArm(l1=1, l2=0.8, joint_limits=((25, 106), (48, 150)) deg)"
    assert ARM != knotshift.TwoLinkArm(1.0, 0.9)


# ------------------------------------------------------------------------------------------
# the working point's motion


def _triangle_plan(**kwargs) -> knotshift.Trajectory:
    c = knotshift.Contour.polygon([(-0.7, 0.7), (-0.1, 0.8), (-0.5, 1.3)])
    return knotshift.plan(ARM.inverse(c.sample(30)), 3.0, 10.0, arm=ARM, **kwargs)


def test_motion_is_the_derivative_of_the_working_point() -> None:
    traj = _triangle_plan()
    t = np.linspace(0.05, traj.duration - 0.05, 400)
    h = 1e-5
    pos, vel, acc = traj.cartesian(t)
    np.testing.assert_allclose(pos, ARM.forward(traj(t)), atol=1e-15)
    # Velocity = J phi'.
    np.testing.assert_allclose(
        vel, np.einsum("nij,nj->ni", ARM.jacobian(traj(t)), traj(t, 1)), atol=1e-13
    )
    # Against central differences of the working point in time.
    fwd, bwd = ARM.forward(traj(t + h)), ARM.forward(traj(t - h))
    np.testing.assert_allclose(vel, (fwd - bwd) / (2 * h), atol=1e-7)
    np.testing.assert_allclose(acc, (fwd - 2 * pos + bwd) / h**2, atol=2e-4)


def test_path_velocity_and_acceleration() -> None:
    traj = _triangle_plan()
    t, speed = traj.path_velocity()  # the plan's arm
    np.testing.assert_array_equal(t, traj.times(0.001))
    _, vel, _ = traj.cartesian(t)
    np.testing.assert_allclose(speed, np.hypot(vel[:, 0], vel[:, 1]), rtol=1e-15)
    assert speed[0] == 0.0 and speed[-1] == 0.0 and np.all(speed >= 0)
    # The path acceleration is the time derivative of the path velocity.
    tt = np.linspace(0.1, traj.duration - 0.1, 300)
    h = 1e-6
    _, acc = traj.path_acceleration(ARM, tt)
    fd = (traj.path_velocity(ARM, tt + h)[1] - traj.path_velocity(ARM, tt - h)[1]) / (2 * h)
    np.testing.assert_allclose(acc, fd, atol=1e-5)
    # Bounded by the arm's speed bound for the joint bounds.
    assert np.max(speed) <= ARM.speed_bound(traj.max_velocity()) * (1 + 1e-12)
    a_cart = np.hypot(*traj.cartesian(t)[2].T)
    assert np.max(a_cart) <= ARM.acceleration_bound(traj.max_velocity(), traj.max_acceleration())


def test_cartesian_plan_path_velocity_without_arm() -> None:
    traj = knotshift.plan(examples.circle(), 1.0, 2.0)
    t, speed = traj.path_velocity(t=[0.0, 1.0, 2.0])
    np.testing.assert_allclose(speed, np.linalg.norm(traj([0.0, 1.0, 2.0], 1), axis=1))
    six = knotshift.plan(examples.random_smooth(20), 1.0, 2.0)
    with pytest.raises(knotshift.ShapeError, match="6 axes"):
        six.path_velocity()


# ------------------------------------------------------------------------------------------
# planning in joint space


def test_plan_with_arm_keeps_the_arm() -> None:
    traj = _triangle_plan(tolerance=1e-3)
    assert traj.arm == ARM
    again = pickle.loads(pickle.dumps(traj))
    assert again.arm == ARM and again == traj
    with pytest.raises(knotshift.ParameterError, match="arm = "):
        knotshift.plan(np.zeros((3, 2)) + [[0], [1], [2]], 1.0, 1.0, arm=(1.0, 0.8))
    with pytest.raises(knotshift.ShapeError, match="3 columns; planning for a two-joint arm"):
        knotshift.plan(np.eye(3), 1.0, 1.0, arm=ARM)


@pytest.mark.parametrize(
    ("n", "tol", "norm", "vmax", "amax"),
    [
        (30, 1e-3, "axis", 3.0, 10.0),
        (30, 5e-3, "axis", 3.0, 10.0),
        (40, 5e-3, "euclidean", 3.0, 10.0),
        (50, 1e-3, "axis", [1.0, 1.5], [20.0, 15.0]),
    ],
)
def test_arm_tolerance_rust_equals_reference(n, tol, norm, vmax, amax) -> None:
    """Bit-for-bit parity of the sweep with the NumPy reference, which maps every sample through
    the forward transformation the same way (the cases remove 0, 1, 2 and 1 knots). The
    interior-point method's arm parity is in tests/test_parity_interior_point.py."""
    c = (
        knotshift.Contour((-0.6, 0.8))
        .line_to((-0.2, 0.8))
        .arc_to((-0.2, 1.2), center=(-0.2, 1.0))
        .line_to((-0.6, 0.8))
    )
    phi = ARM.inverse(c.sample(n))
    rust = knotshift.plan(phi, vmax, amax, tolerance=tol, arm=ARM, norm=norm, method="sweep")
    spec = ref.plan(phi, vmax, amax, tolerance=tol, arm=ARM, norm=norm, method="sweep")
    assert np.array_equal(rust.knots, spec.knots)
    assert np.array_equal(rust.control_points, spec.control_points)
    assert list(rust.removed_points) == spec.removed_points


@pytest.mark.parametrize("method", ["sweep", "interior-point"])
def test_tolerance_is_cartesian_with_an_arm(method) -> None:
    # A straight 608 mm line for an arm in millimetres: joint angles differ by radians, the
    # tolerance by millimetres. Knot removal must keep the working point within it (or within
    # the deviation the plan has without any removal).
    arm = knotshift.TwoLinkArm(1000.0, 800.0)
    line = knotshift.Contour((-700.0, 700.0)).line_to((-100.0, 800.0))
    for n, tol in [(100, 0.01), (100, 0.1), (300, 0.01)]:
        phi = arm.inverse(line.sample(n))
        plain = knotshift.plan(phi, 3.0, 10.0, remove_knots=False, method=method)
        mapped = knotshift.plan(phi, 3.0, 10.0, tolerance=tol, arm=arm, method=method)
        bound = max(tol, plain.contour_error(line, arm)) + 1e-9
        assert mapped.contour_error(line) <= bound, (method, n, tol)


def test_joint_space_tolerance_lets_the_sweep_remove_more() -> None:
    # The same number read as a joint-space tolerance (radians) lets the sweep's knot removal
    # cut 2.5x deeper. (The interior-point plan of this line is 2.7x shorter and removes no
    # knot with either tolerance, so the comparison is the sweep's.)
    arm = knotshift.TwoLinkArm(1000.0, 800.0)
    line = knotshift.Contour((-700.0, 700.0)).line_to((-100.0, 800.0))
    phi = arm.inverse(line.sample(100))
    mapped = knotshift.plan(phi, 3.0, 10.0, tolerance=0.01, arm=arm, method="sweep")
    joint = knotshift.plan(phi, 3.0, 10.0, tolerance=0.01, method="sweep")
    assert joint.stats.knots_removed > mapped.stats.knots_removed
    assert joint.contour_error(line, arm) > 2 * mapped.contour_error(line)
