/* Processor-in-the-loop program: asmc_control on every input of pil_inputs.h (written by
   verify/c/pil.py at build time). Over semihosting it prints the singular threshold the build
   uses, "EPS <bits>", then one result line per input
       R <index> <code> <v as IEEE-754 bits> <omega as bits> <stack bytes used>
   then the cost baselines (baseline.c) on the first inputs, for the cycle estimate. */
#include <stdint.h>
#include <string.h>

#include "antislip_smc.h"
#include "baseline.h"
#include "pil_inputs.h"
#include "asmc_law_row.h"  /* ASMC_LAW_ROW_LOAD: written from derivations.numeric.LAW_ARGS */
#include "semihost.h"
#include "pil_util.h"

#ifdef PIL_HANDWRITTEN
/* codegen/reference/asmc_handwritten.c: the one hand-written copy, the cycle baseline */
int asmc_handwritten(const asmc_gains *g, const asmc_pose *p, const asmc_reference *r,
                     asmc_real sigma, asmc_command *cmd);
#endif

/* Stack painted below the caller's SP before each call; the lowest overwritten word
   gives the stack the call really used (checks the static .su figure). */
#ifndef PIL_PAINT_WORDS
#define PIL_PAINT_WORDS 4096u /* 0 for the instruction-trace build: no painting to trace */
#endif
#define BASELINE_RUNS 8u

static char *put_int(char *out, int value)
{
    char digits[12];
    int n = 0;
    unsigned magnitude = value < 0 ? 0u - (unsigned)value : (unsigned)value;
    if (value < 0) {
        *out++ = '-';
    }
    do {
        digits[n++] = (char)('0' + magnitude % 10u);
        magnitude /= 10u;
    } while (magnitude != 0u);
    while (n > 0) {
        *out++ = digits[--n];
    }
    return out;
}

/* Not inlined, so the SP read here is the SP at the call: everything below it that the
   call overwrote is its stack use (asmc_control plus its callees). */
__attribute__((noinline)) static int measured_call(const asmc_gains *gains, const asmc_pose *pose,
                                                   const asmc_reference *ref, asmc_real sigma,
                                                   asmc_command *cmd, uint32_t *stack_used)
{
    volatile uint32_t *top = (volatile uint32_t *)(uintptr_t)(stack_pointer() & ~3u);
    int code;
    paint_stack(top, PIL_PAINT_WORDS);
    code = asmc_control(gains, pose, ref, sigma, cmd);
    *stack_used = painted_stack_used(top, PIL_PAINT_WORDS);
    return code;
}

/* One input row (derivations.numeric.LAW_ARGS order, asmc_law_row.h) into the API's structs; returns sigma. */
static asmc_real load(const uint32_t *in, asmc_pose *pose, asmc_reference *ref, asmc_gains *gains)
{
    asmc_real sigma;
    ASMC_LAW_ROW_LOAD(in, real, *pose, *ref, sigma, *gains);
    return sigma;
}

/* "<tag> <index> <code> <v bits> <omega bits> <stack bytes>" */
static void report(char tag, uint32_t n, int code, const asmc_command *cmd, uint32_t stack_used);

/* Every input row through the generated law ('R', stack measured by painting) or the
   hand-written copy ('H', stack not measured). */
static void run_rows(char tag, int handwritten)
{
    uint32_t n, stack_used = 0u;
    for (n = 0; n < PIL_N; ++n) {
        asmc_pose pose;
        asmc_reference ref;
        asmc_gains gains;
        asmc_command cmd;
        int code;
        asmc_real sigma = load(pil_inputs[n], &pose, &ref, &gains);
        /* a sentinel, so an error path that forgets to zero the command shows */
        cmd.v = (asmc_real)12345;
        cmd.omega = (asmc_real)-12345;
#ifdef PIL_HANDWRITTEN
        if (handwritten) {
            code = asmc_handwritten(&gains, &pose, &ref, sigma, &cmd);
        } else
#endif
        {
            (void)handwritten;
            code = measured_call(&gains, &pose, &ref, sigma, &cmd, &stack_used);
        }
        report(tag, n, code, &cmd, stack_used);
    }
}

static void report(char tag, uint32_t n, int code, const asmc_command *cmd, uint32_t stack_used)
{
    char line[64];
    char *p = line;
    *p++ = tag;
    *p++ = ' ';
    p = put_hex(p, n, 4);
    *p++ = ' ';
    p = put_int(p, code);
    *p++ = ' ';
    p = put_hex(p, bits(cmd->v), 8);
    *p++ = ' ';
    p = put_hex(p, bits(cmd->omega), 8);
    *p++ = ' ';
    p = put_hex(p, stack_used, 4);
    *p++ = '\n';
    *p = '\0';
    sh_write0(line);
}

int main(void)
{
    char line[64];
    uint32_t n;
    float sink = 0.0f;

    {
        char *p = line;
        p = put_hex(p, bits(ASMC_SINGULAR_EPS), 8);
        *p++ = '\n';
        *p = '\0';
    }
    sh_write0("PIL begin\nEPS ");
    sh_write0(line);
    run_rows('R', 0);
#ifdef PIL_HANDWRITTEN
    run_rows('H', 1);
#endif
    for (n = 0; n < BASELINE_RUNS && n < PIL_N; ++n) {
        sink += pil_baseline_sincos(real(pil_inputs[n][2]));
        sink += pil_baseline_transcendentals(real(pil_inputs[n][2]), real(pil_inputs[n][5]),
                                             real(pil_inputs[n][8]), real(pil_inputs[n][0]),
                                             real(pil_inputs[n][13]));
    }
    {
        char *p = line;
        p = put_hex(p, bits(sink), 8);
        *p++ = '\n';
        *p = '\0';
    }
    sh_write0("B ");
    sh_write0(line);
    sh_write0("PIL end\n");
    return 0;
}
