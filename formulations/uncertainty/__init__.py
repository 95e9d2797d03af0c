r"""Motion and sensing uncertainty: the linearised LQG navigation cycle of Beinhofer et al. (appendix).

A robot with state :math:`\mathbf x = [x, y, \theta]` follows a desired trajectory
:math:`(\mathbf x^\star_t, \mathbf u^\star_t)`.  Its noisy motion model
:math:`\mathbf x_{t} = f(\mathbf x_{t-1}, \mathbf u_{t-1}, \mathbf m_t)` (:class:`DifferentialDrive`,
:class:`HolonomicDrive`), a range-bearing landmark sensor
:math:`\mathbf z = h(\mathbf x, L) + \mathbf n` with a circular field of view
(:class:`RangeBearingSensor`), a Kalman filter linearised around the desired trajectory and the LQR
feedback of eq. (19) give the a-priori covariance of the deviation :math:`\hat S_t^{\mathcal A}`
through the recursion of eqs. (20)–(21) (:class:`LinearizedNavigation`).  Landmarks count as
observed at time :math:`t` only under the conservative observability of eq. (6): from every pose in
the disk of radius :math:`c\sqrt{\epsilon_t}` around :math:`\mathbf x^\star_t`, with
:math:`c^2 = \chi^2_{3}(1-\delta)` (:func:`conservative_observability`).

Because the landmarks enter the Kalman filter only through the information
:math:`J_t(\mathcal A) = \sum_{L} H_{t,L}^\top N^{-1} H_{t,L}` (information form), the recursion is
evaluated for many landmark sets at once (numpy, batched over sets).  Two equivalent recursions are
offered: the paper's joint :math:`6\times 6` recursion of :math:`\hat R_t` (eqs. 20–21) and the
:math:`3\times 3` one :math:`\hat S_t = \hat U_t + \hat P_t`,
:math:`\hat U_t = (A_t + B_t L_{t-1}) \hat U_{t-1} (\cdot)^\top + \hat P^-_t - \hat P_t`
(orthogonality of the estimate and its error in the linear system); the tests check they agree.

:func:`monte_carlo` simulates the non-linear robot with an EKF (vectorised over runs) to check the
linearisation, as in the paper's §VI-A, with an LQR or an input-constrained MPC controller
(:class:`MPCController`, QPs solved through :mod:`solvers.backends.qpsolvers_backend`).

References
----------
M. Beinhofer, J. Müller, A. Krause, W. Burgard, "Robust Landmark Selection for Mobile Robot
Navigation", IROS 2013: §III (eq. 1), §IV-A (eq. 6, Fig. 2), §VI (5 m range, δ = 1 %), appendix
(eqs. 15–21).  J. van den Berg, P. Abbeel, K. Goldberg, "LQG-MP", RSS 2010.
"""

from .control import LQRController, MPCController
from .montecarlo import MonteCarloResult, monte_carlo
from .motion import STATE_DIM, DifferentialDrive, HolonomicDrive, check_spd, wrap_angle
from .navigation import LinearizedNavigation, confidence_ellipse, lqr_gains
from .sensing import (
                      RangeBearingSensor,
                      conservative_observability,
                      observability_radius,
                      obstacle_union,
                      visibility_matrix,
)
from .trajectories import Trajectory, random_goal_trajectory, surveillance_trajectory, sweeping_trajectory

__all__ = [
    "DifferentialDrive", "HolonomicDrive", "RangeBearingSensor", "Trajectory", "lqr_gains",
    "observability_radius", "visibility_matrix", "conservative_observability", "LinearizedNavigation",
    "sweeping_trajectory", "surveillance_trajectory", "random_goal_trajectory", "LQRController",
    "MPCController", "MonteCarloResult", "monte_carlo", "wrap_angle", "confidence_ellipse", "STATE_DIM",
    "check_spd", "obstacle_union",
]
