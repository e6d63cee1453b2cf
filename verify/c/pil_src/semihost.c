/* ARM semihosting calls: r0 = operation, r1 = argument, then bkpt 0xAB (Thumb). */
#include "semihost.h"

#define SYS_WRITE0 0x04
#define SYS_EXIT 0x18
#define ADP_STOPPED_APPLICATION_EXIT 0x20026
#define ADP_STOPPED_RUN_TIME_ERROR 0x20023

static void semihost(unsigned op, const void *arg)
{
    __asm__ volatile("mov r0, %0\n\tmov r1, %1\n\tbkpt 0xAB"
                     : : "r"(op), "r"(arg) : "r0", "r1", "memory");
}

void sh_write0(const char *text)
{
    semihost(SYS_WRITE0, text);
}

void sh_exit(int status)
{
    /* On AArch32 SYS_EXIT takes the reason itself; QEMU exits 0 for ApplicationExit, else 1. */
    semihost(SYS_EXIT, (const void *)(status == 0 ? ADP_STOPPED_APPLICATION_EXIT
                                                  : ADP_STOPPED_RUN_TIME_ERROR));
    for (;;) {
    }
}
