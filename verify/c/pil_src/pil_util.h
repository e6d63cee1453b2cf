/* Small helpers shared by the PIL programs (pil_main.c, estimator_pil_main.c): hex output for
   the semihosting result lines, float <-> IEEE-754 bits, and the stack painting that measures
   the stack a call really used. Include after antislip_smc.h (asmc_real). */
#ifndef PIL_UTIL_H
#define PIL_UTIL_H

#include <stdint.h>
#include <string.h>

#define PAINT 0xA5C3E1F0u

/* `digits` hex digits of `value` at `out`; returns the end. */
static inline char *put_hex(char *out, uint32_t value, int digits)
{
    static const char hex[] = "0123456789abcdef";
    int i;
    for (i = digits - 1; i >= 0; --i) {
        out[i] = hex[value & 0xFu];
        value >>= 4;
    }
    return out + digits;
}

static inline uint32_t bits(asmc_real x)
{
    uint32_t u;
    memcpy(&u, &x, sizeof u);
    return u;
}

static inline asmc_real real(uint32_t u)
{
    asmc_real x;
    memcpy(&x, &u, sizeof x);
    return x;
}

/* Always inlined, so it reads the SP of the (noinline) function that measures a call. */
static inline __attribute__((always_inline)) uint32_t stack_pointer(void)
{
    uint32_t sp;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    return sp;
}

/* Paint `words` words below `top` before the measured call ... */
static inline void paint_stack(volatile uint32_t *top, uint32_t words)
{
    uint32_t i;
    for (i = 1; i <= words; ++i) {
        top[-(int32_t)i] = PAINT;
    }
}

/* ... and after it, the bytes down to the lowest overwritten word: the stack the call used. */
static inline uint32_t painted_stack_used(volatile uint32_t *top, uint32_t words)
{
    uint32_t i;
    for (i = words; i > 0 && top[-(int32_t)i] == PAINT; --i) {
    }
    return 4u * i;
}

#endif
