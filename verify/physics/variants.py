"""Robot variants for physics tuning: a seeded sampler of mass, CoM height, friction and tyre compliance.

`sample_variants(scenarios, count, seed, stream)` draws ``count`` copies of every base scenario,
copy i of base j from its own generator seeded with (seed, stream, j, i): asking for more copies
keeps the first ones, and the tuning and held-out sets (streams `TUNING`, `HELDOUT`) never share
a draw. Each copy changes, from its base file's values:

* ``vehicle.mass`` x U(0.8, 1.2) (+-20 %);
* ``vehicle.com_height`` U(0.6, 0.9) m;
* ``ground.friction`` U(0.4, 0.8);
* ``physics.tyre_compliance`` x log-uniform(0.5, 2) (the friction constraint's time constant,
  `verify.physics.model`: how fast a tyre creeps under a side load).
"""
import math

import numpy as np

RANGES = {
    "mass": ("factor", 0.8, 1.2),
    "com_height": ("m", 0.6, 0.9),
    "friction": ("", 0.4, 0.8),
    "tyre_compliance": ("factor, log-uniform", 0.5, 2.0),
}
"""What a variant changes: name -> (unit, low, high)."""
TUNING, HELDOUT = 1, 2
"""Generator streams of the tuning and the held-out variants."""


def draw(rng):
    """One variant's values of `RANGES` from a NumPy generator."""
    lo, hi = RANGES["tyre_compliance"][1:]
    return {"mass": float(rng.uniform(*RANGES["mass"][1:])),
            "com_height": float(rng.uniform(*RANGES["com_height"][1:])),
            "friction": float(rng.uniform(*RANGES["friction"][1:])),
            "tyre_compliance": float(math.exp(rng.uniform(math.log(lo), math.log(hi))))}


def apply_variant(scenario, values, name):
    """``scenario`` renamed ``name`` with a `draw`'s values (factors on its mass and tyre compliance)."""
    return scenario.with_(name=name,
                          vehicle={"mass": scenario.vehicle.mass * values["mass"],
                                   "com_height": values["com_height"]},
                          ground={"friction": values["friction"]},
                          physics={"tyre_compliance": scenario.physics.tyre_compliance * values["tyre_compliance"]})


def sample_variants(scenarios, count, seed, stream=TUNING):
    """``count`` variants of each scenario: a list of (base name, variant scenario, drawn values).

    Examples
    --------
    >>> from verify.sim.scenario import load_scenario
    >>> base = load_scenario("verify/physics/scenarios/contour_15deg_uncompensated.toml")
    >>> (name, s, v), = sample_variants([base], 1, seed=1)
    >>> name, s.name, 0.4 <= s.ground.friction <= 0.8, 0.6 <= s.vehicle.com_height <= 0.9
    ('contour_15deg_uncompensated', 'contour_15deg_uncompensated~tune1', True, True)
    >>> sample_variants([base], 2, seed=1)[0][1] == s != sample_variants([base], 1, 1, HELDOUT)[0][1]
    True
    """
    tag = {TUNING: "tune", HELDOUT: "heldout"}.get(stream, f"s{stream}")
    out = []
    for j, base in enumerate(scenarios):
        for i in range(count):
            values = draw(np.random.default_rng(np.random.SeedSequence([seed, stream, j, i])))
            out.append((base.name, apply_variant(base, values, f"{base.name}~{tag}{i + 1}"), values))
    return out
