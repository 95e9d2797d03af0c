"""The linearised navigation model: Jacobians, the paper's 6x6 recursion (eqs. 20-21) against the
3x3 one, observability (eq. 6), trajectories, and the Monte-Carlo EKF check with LQR and MPC."""

import numpy as np
import pytest
from shapely.geometry import box

from formulations.uncertainty import (DifferentialDrive, HolonomicDrive, LinearizedNavigation, MPCController,
                                      RangeBearingSensor, Trajectory, conservative_observability, monte_carlo,
                                      observability_radius, random_goal_trajectory, visibility_matrix)
from tests.conftest import QUICK


def numeric_jacobian(f, x, eps=1e-6):
    cols = []
    for i in range(x.size):
        d = np.zeros_like(x)
        d[i] = eps
        cols.append((f(x + d) - f(x - d)) / (2 * eps))
    return np.stack(cols, axis=-1)


@pytest.mark.parametrize("drive", [DifferentialDrive(), HolonomicDrive()])
def test_motion_jacobians(drive):
    rng = np.random.default_rng(0)
    x = np.array([1.0, 2.0, 0.7])
    u = rng.uniform(-1, 1, drive.control_dim)
    A, B, V = drive.jacobians(x, u)
    assert np.allclose(A[0], numeric_jacobian(lambda s: drive.motion(s, u), x), atol=1e-6)
    assert np.allclose(B[0], numeric_jacobian(lambda c: drive.motion(x, c), u), atol=1e-6)
    assert np.allclose(V[0], numeric_jacobian(lambda m: drive.motion(x, u, m), np.zeros(drive.noise_dim)),
                       atol=1e-6)


def test_sensor_jacobian():
    s = RangeBearingSensor()
    L = np.array([[3.0, 1.0], [-2.0, 4.0]])
    x = np.array([0.5, -0.3, 0.4])
    H = s.jacobian(x, L)
    num = numeric_jacobian(lambda y: s.measure(y, L), x)
    assert np.allclose(H, num, atol=1e-6)


@pytest.mark.parametrize("drive", [DifferentialDrive(), HolonomicDrive()])
def test_joint_recursion_equals_fast_recursion(drive):
    tr = Trajectory.from_waypoints([(0, 0), (5, 0), (5, 4)], drive, speed=0.5)
    lms = np.array([[2.0, 2.0], [6.0, 1.0], [3.0, 5.0]])
    sensor = RangeBearingSensor()
    obs = conservative_observability(tr, lms, sensor, 0.05)
    sysm = LinearizedNavigation(tr, lms, sensor, obs)
    for subset in ([], [0], [0, 2], [0, 1, 2]):
        R = sysm.joint_covariances(subset)
        _, S = sysm.traces([subset], return_covariances=True)
        assert np.allclose(R[:, :3, :3], S[:, 0], atol=1e-10)


def test_more_landmarks_never_increase_the_trace_here():
    tr = random_goal_trajectory(1)
    rng = np.random.default_rng(1)
    lms = rng.uniform(0, 15, (12, 2))
    sensor = RangeBearingSensor()
    sysm = LinearizedNavigation(tr, lms, sensor, conservative_observability(tr, lms, sensor, 0.05))
    t = sysm.traces([[], [0, 1, 2], list(range(12))])
    assert (t[:, 1] <= t[:, 0] + 1e-12).all() and (t[:, 2] <= t[:, 1] + 1e-12).all()


def test_trajectory_is_consistent_with_the_motion_model():
    tr = random_goal_trajectory(5)
    nxt = tr.drive.motion(tr.states[:-1], tr.controls[:-1])
    assert np.allclose(nxt, tr.states[1:])
    assert np.abs(tr.controls[:, 0]).max() <= 0.5 + 1e-12


def test_observability_radius_and_conservative_disk():
    from scipy.stats import chi2

    assert observability_radius(0.05) == pytest.approx(np.sqrt(chi2.ppf(0.99, 3) * 0.05))
    pts = np.array([[0.0, 0.0]])
    lm = np.array([[4.5, 0.0]])
    assert visibility_matrix(pts, lm, 5.0).all()
    assert not visibility_matrix(pts, lm, 5.0, margin=observability_radius(0.05)).any()
    # an obstacle beside the segment blocks the widened view cone but not the sight line
    ob = [box(2.0, 0.2, 2.5, 1.0)]
    assert visibility_matrix(pts, np.array([[4.0, 0.0]]), 5.0, ob).all()
    assert not visibility_matrix(pts, np.array([[4.0, 0.0]]), 5.0, ob, margin=0.5).any()


def test_bad_matrices_are_rejected():
    with pytest.raises(ValueError, match="positive definite"):
        DifferentialDrive(motion_noise=[[1.0, 0], [0, -1.0]])
    with pytest.raises(ValueError, match="symmetric"):
        HolonomicDrive(motion_noise=[[1.0, 0.5, 0], [0, 1, 0], [0, 0, 1]])
    tr = Trajectory.from_waypoints([(0, 0), (2, 0)], DifferentialDrive())
    with pytest.raises(ValueError, match="state_weight"):
        LinearizedNavigation(tr, [[1.0, 1.0]], RangeBearingSensor(), np.ones((tr.num_steps, 1), bool),
                             state_weight=np.zeros((3, 3)))
    with pytest.raises(ValueError, match="sensor_range"):
        RangeBearingSensor(sensor_range=0)


def line_system():
    tr = Trajectory.from_waypoints([(0, 0), (8, 0)], DifferentialDrive(), speed=0.5)
    lms = np.array([[2.0, 1.5], [6.0, -1.5]])
    s = RangeBearingSensor()
    return LinearizedNavigation(tr, lms, s, conservative_observability(tr, lms, s, 0.05))


def test_monte_carlo_matches_the_linearisation():
    sysm = line_system()
    runs = 400 if QUICK else 1000
    mc = monte_carlo(sysm, [0, 1], runs=runs, seed=2)
    lin = sysm.traces([[0, 1]])[:, 0]
    # sampling error of a variance from `runs` samples is about sqrt(2/runs)
    assert np.abs(mc.traces - lin).max() <= 0.35 * lin.max()
    assert mc.deviation_quantile(0.99) > 0
    again = monte_carlo(sysm, [0, 1], runs=runs, seed=2)
    assert np.array_equal(mc.traces, again.traces)
    hidden = monte_carlo(sysm, [0, 1], runs=runs, seed=2, hidden=[0])
    assert hidden.hidden == (0,) and hidden.max_trace > 0


def test_monte_carlo_occlusion_hides_landmarks():
    sysm = line_system()
    wall = [box(-1, 0.5, 9, 0.7)]  # between the path and landmark 0
    free = monte_carlo(sysm, [0], runs=100, seed=0)
    blocked = monte_carlo(sysm, [0], runs=100, seed=0, obstacles=wall)
    assert blocked.max_trace > free.max_trace


def test_mpc_controller_through_qpsolvers():
    sysm = line_system()
    mpc = monte_carlo(sysm, [0, 1], runs=50, seed=4, controller=MPCController(horizon=4))
    lqr = monte_carlo(sysm, [0, 1], runs=50, seed=4)
    assert np.isfinite(mpc.traces).all()
    # same noise, similar feedback: the deviations stay of the same size
    assert mpc.max_trace < 3 * lqr.max_trace + 0.01
    with pytest.raises(ValueError):
        MPCController(horizon=0)
