"""The slope-estimator settings the physics tuning stage can search beside the gains (``--estimator``).

Each is a setting of `derivations.slope_estimator_numeric.SlopeEstimatorParams` that a scenario's
``[estimate.slope]`` table overrides; the stage searches its log value within a factor `ESTIMATOR_RANGE` of
the start's and writes the best as such a table.

Examples
--------
>>> parse_settings("lat_floor, fwd_floor")
('lat_floor', 'fwd_floor')
"""
import argparse

import numpy as np

from common.errors import UserError

ESTIMATOR_SETTINGS = ("lat_floor", "fwd_floor", "head_floor")
"""Slope-estimator settings ``--estimator`` can add to the search (``[estimate.slope]`` of the scenario files):
searched as log values within a factor `ESTIMATOR_RANGE` of the start's."""
ESTIMATOR_RANGE = 10.0


def parse_settings(text):
    """``--estimator``'s value: distinct names of `ESTIMATOR_SETTINGS`."""
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    bad = [n for n in names if n not in ESTIMATOR_SETTINGS]
    if bad or not names or len(set(names)) < len(names):
        raise argparse.ArgumentTypeError(f"{text!r}: give distinct names among {', '.join(ESTIMATOR_SETTINGS)}")
    return names


def start_settings(runs, names):
    """The start values of the ``names`` settings: those every run's slope estimator has (one set for all)."""
    if not names:
        return np.zeros(0)
    from verify.sim.slope_estimator_settings import slope_estimator_params

    values = set()
    for name, s in runs:
        if s.estimate.mode != "imu":
            raise UserError(f'{name}: --estimator tunes the field loop\'s estimator: estimate.mode = "imu" only')
        params = slope_estimator_params(s)
        values.add(tuple(float(getattr(params, n)) for n in names))
    if len(values) > 1:
        raise UserError(f"--estimator: the files start from different {', '.join(names)}; give them one set")
    return np.array(values.pop())


def settings_table(names, values):
    """The ``[estimate.slope]`` TOML table of the settings.

    Examples
    --------
    >>> print(settings_table(("lat_floor",), [3e-4]), end="")
    [estimate.slope]
    lat_floor = 0.0003
    """
    return "[estimate.slope]\n" + "".join(f"{k} = {float(v)!r}\n" for k, v in zip(names, values))
