/* Cost baselines for the Cortex-M4 cycle estimate, measured the same way as asmc_control. */
#ifndef PIL_BASELINE_H
#define PIL_BASELINE_H

/* One sinf and one cosf of the same angle: the cheapest trigonometry any heading law needs. */
float pil_baseline_sincos(float angle);

/* The transcendental calls the exact tanh law needs and nothing else (a lower
   bound for any implementation of the law): sin/cos of theta_p and of theta_d - theta_p, atan2, atan(sigma), two tanh,
   four powers (|s_i|^alpha, |s_i|^beta). No arithmetic of the law is repeated here. */
float pil_baseline_transcendentals(float theta_p, float theta_d, float sigma, float s, float alpha);

#endif
