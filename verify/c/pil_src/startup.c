/* Vector table and reset handler for a Cortex-M4F: enable the FPU, set up .data and .bss,
   run main, report its status through semihosting. Faults print and exit non-zero. */
#include <stdint.h>

#include "semihost.h"

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
int main(void);
void Reset_Handler(void);

#define CPACR (*(volatile uint32_t *)0xE000ED88u)

static void fault_handler(void)
{
    sh_write0("PIL FAULT: the core took an exception\n");
    sh_exit(1);
}

typedef union {
    uint32_t *stack_top;
    void (*handler)(void);
} vector_entry;

/* Cortex-M reset reads the initial SP and PC from the first two words at address 0. */
__attribute__((section(".vectors"), used)) static const vector_entry vectors[16] = {
    {.stack_top = &_estack},     {.handler = Reset_Handler},  {.handler = fault_handler},
    {.handler = fault_handler},  {.handler = fault_handler},  {.handler = fault_handler},
    {.handler = fault_handler},  {.handler = 0},              {.handler = 0},
    {.handler = 0},              {.handler = 0},              {.handler = fault_handler},
    {.handler = fault_handler},  {.handler = 0},              {.handler = fault_handler},
    {.handler = fault_handler},
};

void Reset_Handler(void)
{
    volatile uint32_t *src = &_sidata;
    volatile uint32_t *dst;

    /* CP10 and CP11 full access: any float instruction before this faults (hard-float ABI). */
    CPACR |= 0xFu << 20;
    __asm__ volatile("dsb\n\tisb" : : : "memory");
    for (dst = &_sdata; dst < &_edata;) {
        *dst++ = *src++;
    }
    for (dst = &_sbss; dst < &_ebss;) {
        *dst++ = 0;
    }
    sh_exit(main());
}
