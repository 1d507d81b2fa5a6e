/* Deliberately faulting on-target test (not in the normal run): a bus fault inside a test must
 * end in the port's fault handler, which exits through semihosting with 0x40 + kind
 * (0x43: BOARD_FAULT_BUS, or 0x41 if it escalates to HardFault), never a hang. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

int main(void);

static void test_deliberately_faults(void **state)
{
    (void)state;
    /* 0x1FFFFFF0: reserved (RM0090 Table 1) and unmapped in QEMU: a precise BusFault. */
    volatile uint32_t *bad = (volatile uint32_t *)(uintptr_t)0x1FFFFFF0u;
    *bad = 1u;
    assert_true(0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_deliberately_faults),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
