/* Deliberately failing on-target test (not in the normal run): a failed cmocka assertion must
 * make the QEMU run exit non-zero through semihosting, with the summary printed, not hang. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

int main(void);

static void test_deliberately_fails(void **state)
{
    (void)state;
    assert_int_equal(1, 2);
}

static void test_passes(void **state)
{
    (void)state;
    assert_true(1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_passes),
        cmocka_unit_test(test_deliberately_fails),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
