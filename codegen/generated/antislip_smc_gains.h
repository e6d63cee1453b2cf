/*
 * antislip_smc_gains.h: the tuned gains as an asmc_gains initializer.
 *
 * Generated from derivations/ by `python -m codegen` (codegen/generate.py): do not edit.
 * Law: exact -- robot slips (Eq. 11), reference does not (Eq. 13); surface shifted by
 *     atan(sigma).
 * Reaching law: tanh -- paper Eqs. 19/26 (soft switching): -xi |s|^alpha tanh(s) - k s
 *     |s|^beta.
 * Surfaces: s1 = X_e, s2 = Y_e*c + theta_e + atan(sigma); omega divides by X_e*c + 1.
 * Law expressions sha256: 66aaeb482319bf28a33b6a989d2199e8336df3a615d56b95dbfb4976297a9a38
 * Gains sha256: e2ec7311230475b696727b30d5b393697df727ef529af38d062df4dd9a7cb6a9 from
 *     tuning/gains.json
 */
#ifndef ANTISLIP_SMC_GAINS_H
#define ANTISLIP_SMC_GAINS_H
#include "antislip_smc.h"

#define ASMC_TUNED_GAINS_SHA256 "e2ec7311230475b696727b30d5b393697df727ef529af38d062df4dd9a7cb6a9"
/* Order: xi1, xi2, k1, k2, alpha, beta, c.  static const asmc_gains g = ASMC_TUNED_GAINS; */
#define ASMC_TUNED_GAINS {ASMC_LITERAL(1000.0001), ASMC_LITERAL(0.022566349), ASMC_LITERAL(1000.0001), ASMC_LITERAL(325.85737), ASMC_LITERAL(1.001), ASMC_LITERAL(0.99900001), ASMC_LITERAL(2.9873693)}

#endif /* ANTISLIP_SMC_GAINS_H */
