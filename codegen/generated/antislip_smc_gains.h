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
 * Gains sha256: f9832c496bb88c401f59fc260adfda7fe4cea2c13d281ea8035c654ea9d59393 from
 *     tuning/gains.json
 */
#ifndef ANTISLIP_SMC_GAINS_H
#define ANTISLIP_SMC_GAINS_H
#include "antislip_smc.h"

#define ASMC_TUNED_GAINS_SHA256 "f9832c496bb88c401f59fc260adfda7fe4cea2c13d281ea8035c654ea9d59393"
/* Order: xi1, xi2, k1, k2, alpha, beta, c.  static const asmc_gains g = ASMC_TUNED_GAINS; */
#define ASMC_TUNED_GAINS {ASMC_LITERAL(999.99901), ASMC_LITERAL(502.43784), ASMC_LITERAL(31.661556), ASMC_LITERAL(12.230335), ASMC_LITERAL(3.998913), ASMC_LITERAL(0.11645039), ASMC_LITERAL(5.0489781)}

#endif /* ANTISLIP_SMC_GAINS_H */
