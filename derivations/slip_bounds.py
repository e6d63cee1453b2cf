"""Physical bounds of the slip model (`derivations.slip_model`) as plain numbers, readable without SymPy."""
import math

SIGMA_MAX = math.tan(math.radians(30.0))
"""Largest physical |sigma| (a 30 deg slip angle)."""
I_MIN, I_MAX = -0.5, 0.9
"""Signed longitudinal slip bounds: I_MIN <= i < I_MAX."""
CHI_MIN, CHI_MAX = 0.5, 5.0
"""Accepted ICR expansion factors (skid-steer measurements: 1 to about 2.1)."""
I_BOUND = 0.5
"""Largest |i| of the slip model with inputs (`derivations.slope_model`): its output's default bound and its
coefficient i_0's."""
CREEP_MAX = 1.0
"""Largest accepted creep velocity coefficient (m/s): a_g of the slope model, the heading model's creep terms."""
