"""The SURFNav covariance model (A6): the closed-path theorem, the 0.15 m prediction, the landmark models."""

from __future__ import annotations

import numpy as np
import pytest

from formulations.surveillance import LandmarkMap, NoiseModel, closed_path_limit, localisation_error, propagate
from formulations.surveillance.covariance import compose, loewner_leq, segment_transfer


def rotation(alpha):
    return np.array([[np.cos(alpha), np.sin(alpha)], [-np.sin(alpha), np.cos(alpha)]])


def test_segment_transfer_is_the_rotated_jfr_matrices():
    # N = R^T M R and T = R^T S R written out as in A6 Eq. (7)-(10), independently of u u^T + m v v^T
    noise = NoiseModel(0.07, 0.2, 9.0, odometry_power=1)
    rng = np.random.default_rng(3)
    a, b = rng.uniform(-20, 20, (6, 2)), rng.uniform(-20, 20, (6, 2))
    N, T, s = segment_transfer(a, b, noise)
    for i in range(6):
        d = b[i] - a[i]
        R = rotation(np.arctan2(d[1], d[0]))
        M = np.diag([1.0, np.exp(-s[i] / 9.0)])
        S = np.diag([s[i] * 0.07 ** 2, 0.2 ** 2])
        assert np.allclose(N[i], R.T @ M @ R) and np.allclose(T[i], R.T @ S @ R)


def test_square_converges_and_back_and_forth_line_diverges():
    noise = NoiseModel(0.1, 0.1, 5.5)
    square = [[0, 0], [5, 0], [5, 5], [0, 5], [0, 0]]
    line = [[0, 0], [5, 0], [0, 0]]
    lim = closed_path_limit(square, noise)
    assert lim.finite and lim.spectral_radius < 1
    # C_inf is the limit of the loop iteration C <- N C N^T + T
    C = np.zeros((2, 2))
    for _ in range(300):
        C = lim.loop_transfer @ C @ lim.loop_transfer.T + lim.loop_noise
    assert np.allclose(C, lim.C, atol=1e-12)
    div = closed_path_limit(line, noise)
    assert not div.finite and div.spectral_radius == pytest.approx(1.0)
    # the longitudinal variance of the line grows without bound loop after loop
    A = propagate(np.vstack([line] + [line[1:]] * 9), noise)
    assert A[-1][0, 0] > 9 * A[2][0, 0] * 0.99


@pytest.mark.parametrize("seed", range(5))
def test_theorem_on_random_closed_polygons(seed):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(0, 50, (int(rng.integers(3, 7)), 2))
    noise = NoiseModel(0.1, 0.1, 20.0)
    assert closed_path_limit(np.vstack([pts, pts[:1]]), noise).finite
    # collinear closed paths (all segments on one line): diverge
    xs = np.r_[rng.uniform(0, 50, 4), 0.0]
    xs[0] = 0.0
    line = np.column_stack([xs, 2 * xs + 1])
    assert not closed_path_limit(line, noise).finite


def test_a6_repeatability_prediction_and_the_epsilon_reading():
    # A6 §4.1: rho = 20, tau = 0.1, eps = 0.0005, a square 1-km-long path -> "0.15 m"
    square = 250.0 * np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]])
    eps = 0.0005
    jfr_std = closed_path_limit(square, NoiseModel(eps, 0.1, 20.0, odometry_power=2)).error      # s^2 eps^2
    jfr_var = closed_path_limit(square, NoiseModel(np.sqrt(eps), 0.1, 20.0, odometry_power=2)).error  # s^2 eps
    a8_std = closed_path_limit(square, NoiseModel(eps, 0.1, 20.0, odometry_power=1)).error      # s eps^2
    assert jfr_std == pytest.approx(0.160, abs=0.001)      # eps a standard deviation: 0.16 m ~ "0.15 m"
    assert abs(jfr_std - 0.15) <= 0.015
    assert jfr_var == pytest.approx(5.59, abs=0.01)       # eps a variance: 37x too large
    assert a8_std == pytest.approx(0.100, abs=0.001)      # A8's S: the lateral tau floor only


def test_local_landmark_model():
    a, b = np.array([[0.0, 0.0]]), np.array([[10.0, 0.0]])
    wall = LandmarkMap(polygons=[np.array([[15.0, -5.0], [15.0, 5.0], [16.0, 5.0], [16.0, -5.0]])])
    d = wall.expected_distance(a, b)
    assert d[0] == pytest.approx(15.0)
    assert wall.contraction(a, b)[0] == pytest.approx(15.0 / 25.0)
    # nothing ahead: m = 1 (a landmark at infinity), so no lateral correction
    assert wall.contraction(b, a)[0] == 1.0
    N, _, _ = segment_transfer(b, a, NoiseModel(), wall)
    assert np.allclose(N[0], np.eye(2))
    # a point landmark outside the field of view is not used
    pts = LandmarkMap(points=[[12.0, 8.0]], field_of_view=np.radians(60))
    assert np.isinf(pts.expected_distance(a, b)[0])
    wide = LandmarkMap(points=[[12.0, 8.0]], field_of_view=np.radians(120))
    assert wide.expected_distance(a, b)[0] == pytest.approx(np.hypot(12, 8))


def test_loewner_order_and_monotone_transfer():
    rng = np.random.default_rng(0)
    for _ in range(50):
        X = rng.normal(size=(2, 2))
        A = X @ X.T
        Y = rng.normal(size=(2, 2))
        B = A + Y @ Y.T                     # A <= B
        assert loewner_leq(A, B) and (not loewner_leq(B, A) or np.allclose(Y @ Y.T, 0))
        pts = rng.uniform(0, 30, (4, 2))
        Phi, Q = compose(*segment_transfer(pts[:-1], pts[1:], NoiseModel())[:2])
        fa, fb = Phi @ A @ Phi.T + Q, Phi @ B @ Phi.T + Q
        assert loewner_leq(fa, fb, tol=1e-9)
        assert localisation_error(fa) <= localisation_error(fb) + 1e-12


@pytest.mark.parametrize("kw, msg", [
    (dict(odometry=-0.1), "odometry"), (dict(heading=float("nan")), "heading"),
    (dict(landmark_distance=0.0), "landmark_distance"), (dict(landmark_distance=float("inf")), "landmark_distance"),
    (dict(odometry_power=3), "odometry_power"),
])
def test_noise_bad_input(kw, msg):
    with pytest.raises(ValueError, match=msg):
        NoiseModel(**kw)
