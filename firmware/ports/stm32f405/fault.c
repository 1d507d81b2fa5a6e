/*
 * Fault handlers: HardFault, MemManage, BusFault, UsageFault and NMI. Each records the cause
 * in no-init RAM (board_fault_record), puts the thrusters at 0 V through the safe hook, and
 * resets (the QEMU build exits through semihosting with code 0x40 + kind, so a test or PIL run
 * fails instead of hanging).
 *
 * The entry is assembly because the stack may be what failed: if SP is outside
 * [_sstack, _estack] (an overflow ran into the reserved area below SRAM, see stm32f405.ld),
 * MSP is moved back to _estack before any C runs and the stacked frame is not read.
 */
#include <stdint.h>
#include <string.h>

#include "board_internal.h"
#include "stm32f405_regs.h"

extern uint32_t _sstack[], _estack[];

__attribute__((noreturn, used)) void board_fault_handler_c(uint32_t kind, const uint32_t *frame);
void NMI_Handler(void);
void HardFault_Handler(void);
void MemManage_Handler(void);
void BusFault_Handler(void);
void UsageFault_Handler(void);

/* The asm below and startup.c's Default_Handler load these kinds as literals. */
typedef char fault_kinds_match_asm[(BOARD_FAULT_HARD == 1 && BOARD_FAULT_MEMMANAGE == 2 &&
                                    BOARD_FAULT_BUS == 3 && BOARD_FAULT_USAGE == 4 &&
                                    BOARD_FAULT_STACK_OVERFLOW == 5 &&
                                    BOARD_FAULT_UNEXPECTED_IRQ == 6 && BOARD_FAULT_NMI == 7)
                                       ? 1
                                       : -1];

static board_fault_record s_noinit __attribute__((section(".noinit")));
static board_fault_record s_last;
static bool s_have_last;
static board_safe_hook s_safe_hook;
static volatile bool s_safe_running;

static uint32_t record_check(const board_fault_record *r)
{
    return ~(r->magic ^ r->kind ^ r->count ^ r->pc);
}

void board_fault_boot_capture(void)
{
    if (s_noinit.magic == BOARD_FAULT_MAGIC && s_noinit.check == record_check(&s_noinit)) {
        s_last = s_noinit;
        s_have_last = true;
    }
    s_noinit.magic = 0u;
}

const board_fault_record *board_last_fault(void)
{
    return s_have_last ? &s_last : NULL;
}

void board_set_safe_hook(board_safe_hook hook)
{
    s_safe_hook = hook;
}

void board_safe_outputs(void)
{
    /* A fault inside the hook comes back here: do not run it twice. */
    if (s_safe_running || s_safe_hook == NULL) {
        return;
    }
    s_safe_running = true;
    s_safe_hook();
}

void board_reset(int code)
{
#ifdef ROV_QEMU
    semihost_exit(code);
#else
    (void)code;
    __asm volatile("dsb" ::: "memory");
    SCB_AIRCR = SCB_AIRCR_VECTKEY | SCB_AIRCR_SYSRESETREQ;
    __asm volatile("dsb" ::: "memory");
    for (;;) {
    }
#endif
}

/*
 * r0 = kind. Picks the stack the exception frame went to (EXC_RETURN bit 2), checks it lies
 * within the stack region, else resets MSP and passes frame = NULL with kind = stack overflow.
 */
__attribute__((naked)) void board_fault_entry(void)
{
    __asm volatile(
        "cpsid i\n"
        "tst lr, #4\n"
        "ite eq\n"
        "mrseq r1, msp\n"
        "mrsne r1, psp\n"
        "ldr r2, =_sstack\n"
        "cmp r1, r2\n"
        "blo 1f\n"
        "ldr r2, =_estack\n"
        "subs r2, r2, #32\n" /* a basic frame must fit below _estack */
        "cmp r1, r2\n"
        "bhi 1f\n"
        "b board_fault_handler_c\n"
        "1:\n"
        "ldr r2, =_estack\n"
        "msr msp, r2\n"
        "movs r0, #5\n" /* BOARD_FAULT_STACK_OVERFLOW */
        "movs r1, #0\n"
        "b board_fault_handler_c\n"
        ".ltorg\n");
}

__attribute__((naked)) void NMI_Handler(void)
{
    __asm volatile("movs r0, #7\n b board_fault_entry\n");
}
__attribute__((naked)) void HardFault_Handler(void)
{
    __asm volatile("movs r0, #1\n b board_fault_entry\n");
}
__attribute__((naked)) void MemManage_Handler(void)
{
    __asm volatile("movs r0, #2\n b board_fault_entry\n");
}
__attribute__((naked)) void BusFault_Handler(void)
{
    __asm volatile("movs r0, #3\n b board_fault_entry\n");
}
__attribute__((naked)) void UsageFault_Handler(void)
{
    __asm volatile("movs r0, #4\n b board_fault_entry\n");
}

void board_fault_handler_c(uint32_t kind, const uint32_t *frame)
{
    const uint32_t cfsr = SCB_CFSR;
    if ((cfsr & (SCB_CFSR_STKERR | SCB_CFSR_MSTKERR)) != 0u) {
        kind = (uint32_t)BOARD_FAULT_STACK_OVERFLOW; /* stacking itself failed */
    }
    board_fault_record r;
    memset(&r, 0, sizeof r);
    r.magic = BOARD_FAULT_MAGIC;
    r.kind = kind;
    r.count = (s_have_last ? s_last.count : 0u) + 1u;
    r.cfsr = cfsr;
    r.hfsr = SCB_HFSR;
    r.mmfar = ((cfsr & SCB_CFSR_MMARVALID) != 0u) ? SCB_MMFAR : 0u;
    r.bfar = ((cfsr & SCB_CFSR_BFARVALID) != 0u) ? SCB_BFAR : 0u;
    /* Stacked frame: r0 r1 r2 r3 r12 lr pc xpsr (PM0214 2.3.7). */
    r.lr = (frame != NULL) ? frame[5] : 0u;
    r.pc = (frame != NULL) ? frame[6] : 0u;
    r.psr = (frame != NULL) ? frame[7] : 0u;
    r.sp = (uint32_t)(uintptr_t)frame;
    r.check = record_check(&r);
    s_noinit = r;
    board_safe_outputs();
#ifdef ROV_QEMU
    semihost_write0("FAULT: board fault handler, exiting\n");
#endif
    board_reset(0x40 + (int)kind);
}
