/* bxCAN bit timing (can_timing.h) against RM0090 32.7.7 and the usual STM32F4 settings. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "can_timing.h"

int main(void);

static void test_can_timing_1mbit_at_42mhz_is_brp3_bs1_11_bs2_2(void **state)
{
    (void)state;
    can_timing t;
    assert_int_equal(can_timing_compute(42000000u, 1000000u, &t), CAN_TIMING_OK);
    assert_int_equal(t.brp, 3);
    assert_int_equal(t.bs1, 11);
    assert_int_equal(t.bs2, 2);
    assert_int_equal(t.sjw, 2);
    assert_int_equal(t.sample_permille, 857);
    /* BTR: SJW-1 = 1 at [25:24], TS2-1 = 1 at [22:20], TS1-1 = 10 at [19:16], BRP-1 = 2. */
    assert_int_equal(can_timing_btr(&t), 0x011A0002u);
}

static void test_can_timing_every_result_gives_the_exact_rate(void **state)
{
    (void)state;
    const uint32_t clocks[] = {42000000u, 16000000u, 36000000u, 8000000u};
    const uint32_t rates[] = {1000000u, 500000u, 250000u, 125000u};
    for (size_t i = 0; i < sizeof clocks / sizeof clocks[0]; ++i) {
        for (size_t j = 0; j < sizeof rates / sizeof rates[0]; ++j) {
            can_timing t;
            assert_int_equal(can_timing_compute(clocks[i], rates[j], &t), CAN_TIMING_OK);
            assert_int_equal(clocks[i], rates[j] * t.brp * (1u + t.bs1 + t.bs2));
            assert_in_range(t.bs1, 1, 16);
            assert_in_range(t.bs2, 1, 8);
            assert_in_range(t.sample_permille, 750, 900);
        }
    }
}

static void test_can_timing_rejects_impossible_rates(void **state)
{
    (void)state;
    can_timing t;
    assert_int_equal(can_timing_compute(42000000u, 0u, &t), CAN_TIMING_EARG);
    assert_int_equal(can_timing_compute(0u, 1000000u, &t), CAN_TIMING_EARG);
    assert_int_equal(can_timing_compute(42000000u, 2000000u, &t), CAN_TIMING_EARG);
    assert_int_equal(can_timing_compute(42000000u, 1000000u, NULL), CAN_TIMING_EARG);
    /* 42 MHz / 999 kbit/s has no integer divider. */
    assert_int_equal(can_timing_compute(42000000u, 999000u, &t), CAN_TIMING_ENOEXACT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_can_timing_1mbit_at_42mhz_is_brp3_bs1_11_bs2_2),
        cmocka_unit_test(test_can_timing_every_result_gives_the_exact_rate),
        cmocka_unit_test(test_can_timing_rejects_impossible_rates),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
