"""Surveillance and inspection planning under SURFNav localisation uncertainty (thesis A6–A8):
:class:`SurveillanceTour`.

* :mod:`.covariance` — A6's covariance propagation, global/local landmark models, the closed-path limit;
* :mod:`.model` — the model (length ``L`` and ``E_max``, recomputed by ``verify()``);
* :mod:`.methods` — ``simple``, ``single-perim``; :mod:`.dadapt` — A7/A8's SOM with double adaptation;
* :mod:`.exact` — exact Pareto fronts over waypoint choices (Loewner-dominance labels);
* :mod:`.replay` — Monte-Carlo replay of a taught route; :mod:`.examples` — scenarios.
"""

from .covariance import CovarianceLimit, LandmarkMap, NoiseModel, closed_path_limit, localisation_error, propagate
from .dadapt import DADAPT_PARAMETERS
from .examples import a7_square, a8_park_analogue, a8_rectangle, charles_square_analogue, suite_examples
from .exact import pareto_front
from .replay import ReplayStatistics, replay
from .model import SurveillanceTour
from .solution import ParetoFront, SurveillanceRoute

__all__ = ["SurveillanceTour", "SurveillanceRoute", "ParetoFront", "NoiseModel", "LandmarkMap", "CovarianceLimit",
           "closed_path_limit", "localisation_error", "propagate", "pareto_front", "DADAPT_PARAMETERS",
           "replay", "ReplayStatistics", "a7_square", "charles_square_analogue", "a8_rectangle", "a8_park_analogue",
           "suite_examples"]
