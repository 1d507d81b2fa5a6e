/*
 * Cortex-M4F start-up for the STM32F405: vector table, reset handler (FPU on, .data copied,
 * .bss cleared, then main), and fault handlers that stop in a known place.
 */
#include <stdint.h>

/* Linker-script symbols, declared as arrays of unknown size: only their addresses mean anything. */
extern uint32_t _sidata[], _sdata[], _edata[], _sbss[], _ebss[], _estack[];
extern int main(void);

void Reset_Handler(void);
void Default_Handler(void);
void HardFault_Handler(void);

#define SCB_CPACR (*(volatile uint32_t *)0xE000ED88u)

void Reset_Handler(void)
{
    /* CP10 and CP11 full access before any float instruction (PM0214, 4.6.1). */
    SCB_CPACR |= (0xFu << 20);
    __asm volatile("dsb\n isb");
    /* Go through integers so no pointer compares two different C objects. */
    const uintptr_t data_words = ((uintptr_t)_edata - (uintptr_t)_sdata) / 4u;
    const uintptr_t bss_words = ((uintptr_t)_ebss - (uintptr_t)_sbss) / 4u;
    for (uintptr_t i = 0; i < data_words; ++i) {
        _sdata[i] = _sidata[i];
    }
    for (uintptr_t i = 0; i < bss_words; ++i) {
        _sbss[i] = 0u;
    }
    (void)main();
    for (;;) {
        __asm volatile("wfi");
    }
}

void Default_Handler(void)
{
    for (;;) {
    }
}

void HardFault_Handler(void)
{
    for (;;) {
    }
}

typedef void (*vector_fn)(void);

/* Core exceptions only for now; peripheral IRQs are added with their drivers. */
__attribute__((section(".isr_vector"), used)) static const vector_fn vector_table[16] = {
    (vector_fn)(uintptr_t)_estack, /* initial stack pointer */
    Reset_Handler,
    Default_Handler,   /* NMI */
    HardFault_Handler, /* HardFault */
    HardFault_Handler, /* MemManage */
    HardFault_Handler, /* BusFault */
    HardFault_Handler, /* UsageFault */
    0, 0, 0, 0,
    Default_Handler, /* SVCall */
    Default_Handler, /* DebugMon */
    0,
    Default_Handler, /* PendSV */
    Default_Handler, /* SysTick */
};
