"""The tuner's settings: every option of ``python tuning/optimize.py`` with its default, in one place.

`TuningSettings` is a frozen dataclass; its field defaults are the defaults of the command line
(`tuning.optimize` reads them from here, never the other way round), so a caller without a
command line (the benchmarks, the tests) writes ``TuningSettings()`` or
``TuningSettings(quick=True, seed=3)``. Options whose default depends on ``--quick`` are ``None``
until `TuningSettings.resolved` fills them in from `BY_PROFILE`; the output paths follow from
``--out``, ``--figures`` and ``--table`` (`out_path`, `figures_path`, `table_path`).

Examples
--------
>>> s = TuningSettings(quick=True)
>>> s.starts is None, s.resolved().starts, TuningSettings().resolved().starts
(True, 2, 3)
>>> s.out_path().relative_to(ROOT).as_posix()
'build/gains_quick.json'
"""
from dataclasses import dataclass, fields, replace
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_OUT = ROOT / "tuning" / "gains.json"
QUICK_OUT = ROOT / "build" / "gains_quick.json"
QUICK_FIGURES = ROOT / "build" / "figures_quick"
LAMBDA_SIGMA_BOUNDS = (0.8, 0.9995)
"""Default bounds of lambda_sigma: a memory T / (1 - lambda) of 5 to 2000 periods (0.05 to 20 s at 100 Hz)."""
LAMBDA_P_BOUNDS = (0.95, 0.9999)
"""Default bounds of lambda_p: 20 to 10000 periods (the longitudinal slip changes slower; its rows are noisier)."""
BY_PROFILE = {"starts": (3, 2), "max_iter": (100, 60), "population": (2048, 256), "polish": (2, 1),
              "audit": (2000, 100)}
"""Options left ``None``: (value of a full run, value with ``--quick``)."""
QUICK_HORIZON = 4.0
"""Seconds of each tuning run with ``--quick --objective weights`` and no ``--horizon``."""


@dataclass(frozen=True)
class TuningSettings:
    """Every option of the tuner; the field names are the command line's (``--max-iter`` is ``max_iter``).

    Paths are strings as given (``None``: the default). ``None`` for ``starts``, ``max_iter``,
    ``population``, ``polish``, ``audit`` and ``horizon``: chosen by ``quick`` (`resolved`).
    ``sweep`` is (metric, bounds) or ``None``; ``lambda_sigma`` and ``lambda_p`` are (min, max).
    """

    quick: bool = False
    quiet: bool = False
    variant: str = "exact"
    reaching: str = "tanh"
    scenarios: tuple[str, ...] | None = None
    heldout: tuple[str, ...] | None = None
    targets: tuple[str, ...] | None = None
    out: str | None = None
    figures: str | None = None
    no_figures: bool = False
    weights: str | None = None
    w_position: float | None = None
    w_heading: float | None = None
    w_effort: float | None = None
    w_chattering: float | None = None
    w_excess: float | None = None
    w_steady: float | None = None
    starts: int | None = None
    seed: int = 0
    start_gains: str | None = None
    max_iter: int | None = None
    tol: float = 1e-6
    substeps: int = 1
    horizon: float | None = None
    gain_min: float = 1e-3
    gain_max: float = 1e3
    c_min: float = 1e-3
    c_max: float = 50.0
    alpha_max: float = 4.0
    lambda_sigma: tuple[float, float] = LAMBDA_SIGMA_BOUNDS
    lambda_p: tuple[float, float] = LAMBDA_P_BOUNDS
    fixed_estimator: bool = False
    objective: str = "requirements"
    requirements: str | None = None
    population: int | None = None
    polish: int | None = None
    audit: int | None = None
    table: str | None = None
    pick: int | None = None
    sweep: tuple[str, tuple[float, ...]] | None = None
    no_physical_limit: bool = False
    den_min: float = 0.1
    threads: int = 2
    no_jit: bool = False
    max_seconds: float | None = None

    @classmethod
    def from_options(cls, options):
        """Settings from an `argparse.Namespace` (or any object) with one attribute per field;
        lists become tuples.

        Examples
        --------
        >>> import argparse
        >>> TuningSettings.from_options(argparse.Namespace(**{**TuningSettings().as_dict(), "seed": 4})).seed
        4
        """
        def frozen(value):
            if isinstance(value, list | tuple):
                return tuple(frozen(v) for v in value)
            return value

        return cls(**{f.name: frozen(getattr(options, f.name)) for f in fields(cls)})

    def as_dict(self):
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def resolved(self):
        """These settings with every ``None`` of `BY_PROFILE` (and ``horizon``) given its value for ``quick``."""
        chosen = {name: pair[self.quick] for name, pair in BY_PROFILE.items() if getattr(self, name) is None}
        if self.horizon is None and self.quick and self.objective == "weights":
            chosen["horizon"] = QUICK_HORIZON
        return replace(self, **chosen)

    def out_path(self):
        """The gains file: ``out``, else tuning/gains.json (build/gains_quick.json with ``quick``)."""
        return Path(self.out) if self.out else (QUICK_OUT if self.quick else DEFAULT_OUT)

    def figures_path(self):
        """The figure folder: ``figures``, else figures/ beside the gains file (build/figures_quick with
        ``quick`` and no ``out``)."""
        if self.figures:
            return Path(self.figures)
        return QUICK_FIGURES if self.quick and not self.out else self.out_path().parent / "figures"

    def table_path(self):
        """The full requirement table: ``table``, else requirements_table.md beside the gains file."""
        return Path(self.table) if self.table else self.out_path().parent / "requirements_table.md"


def rel(path):
    """``path`` relative to the checkout when it lies inside it (as gains.json records files), else as given.

    Examples
    --------
    >>> rel(ROOT / "tuning" / "gains.json"), rel("/elsewhere/x.toml")
    ('tuning/gains.json', '/elsewhere/x.toml')
    """
    p = Path(path).resolve()
    try:
        return str(p.relative_to(ROOT))
    except ValueError:
        return str(path)
