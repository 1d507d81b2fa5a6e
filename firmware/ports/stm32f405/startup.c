/*
 * Cortex-M4F start-up for the STM32F405: vector table (RM0090 Table 61) and reset handler
 * (FPU on, stack painted, .data copied, .bss cleared, then main).
 *
 * Every handler a driver may supply is a weak alias of Default_Handler, so an image links only
 * the drivers it uses (the test and benchmark images use none) and an exception nobody claimed
 * ends in the fault path (fault.c) as BOARD_FAULT_UNEXPECTED_IRQ instead of spinning silently.
 *
 * ROV_SEMIHOST_IMAGE (test and benchmark images, linked with stm32f405_semihost.ld and
 * rdimon): newlib's stdio is set up through initialise_monitor_handles() and main's return
 * value becomes QEMU's exit code.
 */
#include <stdint.h>

#include "board_internal.h"
#include "stm32f405_regs.h"

/* Linker-script symbols, declared as arrays of unknown size: only their addresses mean anything. */
extern uint32_t _sidata[], _sdata[], _edata[], _sbss[], _ebss[], _sstack[], _estack[];
extern int main(void);

void Reset_Handler(void);
void Default_Handler(void);

#define WEAK_DEFAULT __attribute__((weak, alias("Default_Handler")))
void NMI_Handler(void) WEAK_DEFAULT;
void HardFault_Handler(void) WEAK_DEFAULT;
void MemManage_Handler(void) WEAK_DEFAULT;
void BusFault_Handler(void) WEAK_DEFAULT;
void UsageFault_Handler(void) WEAK_DEFAULT;
void SVC_Handler(void) WEAK_DEFAULT;
void DebugMon_Handler(void) WEAK_DEFAULT;
void PendSV_Handler(void) WEAK_DEFAULT;
void SysTick_Handler(void) WEAK_DEFAULT;
void CAN1_TX_IRQHandler(void) WEAK_DEFAULT;
void CAN1_RX0_IRQHandler(void) WEAK_DEFAULT;
void CAN1_RX1_IRQHandler(void) WEAK_DEFAULT;
void CAN1_SCE_IRQHandler(void) WEAK_DEFAULT;
void USART1_IRQHandler(void) WEAK_DEFAULT;

#ifdef ROV_SEMIHOST_IMAGE
extern void initialise_monitor_handles(void);
extern void exit(int code) __attribute__((noreturn));
extern uint32_t __heap_limit;    /* rdimon's _sbrk refuses to grow the heap past it */
extern uint32_t _heap_limit[];   /* from stm32f405_semihost.ld */
#endif

/* The stack is painted with this word so board_stack_free_min() can find the high-water mark. */
#define STACK_PAINT 0xA5A5A5A5u

__attribute__((noreturn)) void Reset_Handler(void)
{
    /* CP10 and CP11 full access before any float instruction (PM0214 4.6.1). */
    SCB_CPACR |= (0xFu << 20);
    __asm volatile("dsb\n isb" ::: "memory");
    /* Go through integers so no pointer compares two different C objects. */
    const uintptr_t data_words = ((uintptr_t)_edata - (uintptr_t)_sdata) / 4u;
    const uintptr_t bss_words = ((uintptr_t)_ebss - (uintptr_t)_sbss) / 4u;
    for (uintptr_t i = 0; i < data_words; ++i) {
        _sdata[i] = _sidata[i];
    }
    for (uintptr_t i = 0; i < bss_words; ++i) {
        _sbss[i] = 0u;
    }
    /* Paint the stack below this frame (256 bytes of margin for the frame itself). */
    uintptr_t sp;
    __asm volatile("mov %0, sp" : "=r"(sp));
    const uintptr_t paint_words = (sp - 256u - (uintptr_t)_sstack) / 4u;
    for (uintptr_t i = 0; i < paint_words; ++i) {
        ((volatile uint32_t *)_sstack)[i] = STACK_PAINT;
    }
    /* Divide by zero traps instead of returning 0 (PM0214 4.3.8); the fault handlers
     * get their own vectors instead of escalating to HardFault. */
    SCB_CCR |= SCB_CCR_DIV_0_TRP | SCB_CCR_STKALIGN;
    SCB_SHCSR |= SCB_SHCSR_MEMFAULTENA | SCB_SHCSR_BUSFAULTENA | SCB_SHCSR_USGFAULTENA;
#ifdef ROV_SEMIHOST_IMAGE
    __heap_limit = (uint32_t)(uintptr_t)_heap_limit;
    initialise_monitor_handles();
    exit(main());
#else
    (void)main();
    board_reset(0);
#endif
}

size_t board_stack_free_min(void)
{
    const volatile uint32_t *p = (const volatile uint32_t *)_sstack;
    const uintptr_t words = ((uintptr_t)_estack - (uintptr_t)_sstack) / 4u;
    size_t n = 0;
    while (n < words && p[n] == STACK_PAINT) {
        ++n;
    }
    return n * 4u;
}

/* An interrupt or exception nobody claimed: the fault path, as BOARD_FAULT_UNEXPECTED_IRQ.
 * Naked so it can be the alias target of every weak handler and keep the stacked frame. */
__attribute__((naked)) void Default_Handler(void)
{
    __asm volatile("movs r0, #6\n"
                   "b board_fault_entry\n");
}

typedef void (*vector_fn)(void);

/* 16 system exceptions + 82 interrupts (RM0090 Table 61). Interrupts without a name here are
 * never enabled; were one to fire, its zero vector faults (INVSTATE) into the fault path. */
__attribute__((section(".isr_vector"), used)) static const vector_fn vector_table[16u + IRQN_COUNT] = {
    [0] = (vector_fn)(uintptr_t)_estack, /* initial MSP */
    [1] = Reset_Handler,
    [2] = NMI_Handler,
    [3] = HardFault_Handler,
    [4] = MemManage_Handler,
    [5] = BusFault_Handler,
    [6] = UsageFault_Handler,
    [11] = SVC_Handler,
    [12] = DebugMon_Handler,
    [14] = PendSV_Handler,
    [15] = SysTick_Handler,
    [16u + IRQN_CAN1_TX] = CAN1_TX_IRQHandler,
    [16u + IRQN_CAN1_RX0] = CAN1_RX0_IRQHandler,
    [16u + IRQN_CAN1_RX1] = CAN1_RX1_IRQHandler,
    [16u + IRQN_CAN1_SCE] = CAN1_SCE_IRQHandler,
    [16u + IRQN_USART1] = USART1_IRQHandler,
};
