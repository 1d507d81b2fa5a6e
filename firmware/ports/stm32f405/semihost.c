/*
 * ARM semihosting calls (ARM "Semihosting for AArch32 and AArch64", v3): BKPT 0xAB with the
 * operation in r0 and the argument (block) pointer in r1. Only for QEMU and debugger sessions:
 * on a free-running board without a debugger BKPT itself faults, so the firmware calls these
 * only when built with ROV_QEMU.
 */
#include <stdint.h>

#include "board_internal.h"

#define SYS_WRITE0 0x04u
#define SYS_EXIT 0x18u
#define SYS_EXIT_EXTENDED 0x20u
#define ADP_STOPPED_APPLICATION_EXIT 0x20026u

static uint32_t semihost_call(uint32_t op, const void *arg)
{
    register uint32_t r0 __asm("r0") = op;
    register const void *r1 __asm("r1") = arg;
    __asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void semihost_write0(const char *s)
{
    (void)semihost_call(SYS_WRITE0, s);
}

void semihost_exit(int code)
{
    /* SYS_EXIT_EXTENDED carries the exit code (QEMU passes it on as its own). */
    const uint32_t block[2] = {ADP_STOPPED_APPLICATION_EXIT, (uint32_t)code};
    (void)semihost_call(SYS_EXIT_EXTENDED, block);
    /* Hosts without the extension: plain SYS_EXIT (32-bit: reason in r1 itself). */
    (void)semihost_call(SYS_EXIT, (const void *)(uintptr_t)ADP_STOPPED_APPLICATION_EXIT);
    for (;;) {
    }
}
