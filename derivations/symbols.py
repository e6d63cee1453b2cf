"""The paper's symbols, defined once and shared by every module.

The paper uses alpha twice: for the lateral slip angle (Eq. 7) and for the reaching-law
exponent (Eq. 17). Here ``alpha`` is the exponent and ``alpha_slip`` the slip angle.
"""
import sympy as sp

from .gains import GAIN_NAMES as GAIN_NAMES  # the gain names, defined once with their bounds

# Robot pose in the global frame XOY (Eq. 5) and its inputs.
X_p, Y_p, theta_p = sp.symbols("X_p Y_p theta_p", real=True)
v_p, omega_p = sp.symbols("v_p omega_p", real=True)

# Reference pose and feed-forward (Eq. 13).
X_d, Y_d, theta_d = sp.symbols("X_d Y_d theta_d", real=True)
v_d, omega_d = sp.symbols("v_d omega_d", real=True)

# Tracking error (Eqs. 12, 20) and sliding variables (Eqs. 15, 22).
X_e, Y_e, theta_e = sp.symbols("X_e Y_e theta_e", real=True)
s_1, s_2 = sp.symbols("s_1 s_2", real=True)
R_1, R_2 = sp.symbols("R_1 R_2", real=True)  # reaching-law values s' = (R_1, R_2), kept opaque

# Wheels and slip (Eqs. 1, 6-9).
R_c, b_w = sp.symbols("R_c b_w", positive=True)
omega_L, omega_R = sp.symbols("omega_L omega_R", real=True)
i_L, i_R = sp.symbols("i_L i_R", real=True)
sigma = sp.Symbol("sigma", real=True)  # lateral slip ratio, sigma = tan(alpha_slip), Eq. 7
alpha_slip = sp.Symbol("alpha_slip", real=True)

# Gains of Eqs. 15, 17 (same names in gains.json and in the C struct).
xi_1, xi_2, k_1, k_2 = sp.symbols("xi_1 xi_2 k_1 k_2", positive=True)
alpha, beta, c = sp.symbols("alpha beta c", positive=True)

POSE = (X_p, Y_p, theta_p)
REFERENCE = (X_d, Y_d, theta_d, v_d, omega_d)
ERROR = (X_e, Y_e, theta_e)
GAINS = (xi_1, xi_2, k_1, k_2, alpha, beta, c)
