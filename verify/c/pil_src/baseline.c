/* Cost baselines: library calls only, so the generated law can be read against them. */
#include <math.h>

#include "baseline.h"

__attribute__((noinline)) float pil_baseline_sincos(float angle)
{
    return sinf(angle) + cosf(angle);
}

__attribute__((noinline)) float pil_baseline_transcendentals(float theta_p, float theta_d, float sigma,
                                                             float s, float alpha)
{
    float d = theta_d - theta_p;
    float a = fabsf(s) + 0.25f;
    float b = fabsf(sigma) + 0.5f;
    float sum = sinf(theta_p) + cosf(theta_p) + atan2f(sinf(d), cosf(d)) + atanf(sigma);
    sum += tanhf(s) + tanhf(sigma);
    sum += powf(a, alpha) + powf(a, 0.5f) + powf(b, alpha) + powf(b, 0.5f);
    return sum;
}
