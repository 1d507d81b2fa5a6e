/* Named parameter tables: lookup, range checks, no change on refusal. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>

#include "param/param.h"

typedef struct {
    float kd_x;
    float alpha_x;
} gains;

static const param_desc k_desc[] = {
    {"hsmc.kd.x", "N s/m", offsetof(gains, kd_x), 0.0f, 1e4f},
    {"hsmc.alpha.x", "1/s", offsetof(gains, alpha_x), 1e-3f, 100.0f},
};
static const param_table k_table = {k_desc, sizeof k_desc / sizeof k_desc[0]};

static void test_param_set_get_by_name(void **state)
{
    (void)state;
    gains g = {1.0f, 2.0f};
    assert_int_equal(param_find(&k_table, "hsmc.alpha.x"), 1);
    assert_int_equal(param_set(&k_table, &g, "hsmc.kd.x", 500.0f), PARAM_OK);
    float v = 0.0f;
    assert_int_equal(param_get(&k_table, &g, "hsmc.kd.x", &v), PARAM_OK);
    assert_float_equal(v, 500.0f, 0.0f);
    assert_float_equal(g.kd_x, 500.0f, 0.0f);
    assert_float_equal(g.alpha_x, 2.0f, 0.0f);
}

static void test_param_refuses_unknown_out_of_range_and_nonfinite(void **state)
{
    (void)state;
    gains g = {1.0f, 2.0f};
    assert_int_equal(param_set(&k_table, &g, "hsmc.kd.y", 5.0f), PARAM_ENOTFOUND);
    assert_int_equal(param_set(&k_table, &g, "hsmc.kd.x", -1.0f), PARAM_ERANGE);
    assert_int_equal(param_set(&k_table, &g, "hsmc.kd.x", 2e4f), PARAM_ERANGE);
    assert_int_equal(param_set(&k_table, &g, "hsmc.kd.x", NAN), PARAM_ERANGE);
    assert_int_equal(param_set(&k_table, &g, "hsmc.kd.x", INFINITY), PARAM_ERANGE);
    assert_int_equal(param_set(&k_table, &g, NULL, 1.0f), PARAM_ENOTFOUND);
    assert_int_equal(param_set(&k_table, NULL, "hsmc.kd.x", 1.0f), PARAM_EARG);
    assert_float_equal(g.kd_x, 1.0f, 0.0f);
    /* Range edges are inclusive. */
    assert_int_equal(param_set(&k_table, &g, "hsmc.kd.x", 0.0f), PARAM_OK);
    assert_int_equal(param_set(&k_table, &g, "hsmc.kd.x", 1e4f), PARAM_OK);
}

static void test_param_validate_finds_first_bad(void **state)
{
    (void)state;
    gains g = {1.0f, 2.0f};
    size_t bad = 99;
    assert_int_equal(param_validate(&k_table, &g, &bad), PARAM_OK);
    assert_int_equal(bad, 99);
    g.alpha_x = 0.0f;
    assert_int_equal(param_validate(&k_table, &g, &bad), PARAM_ERANGE);
    assert_int_equal(bad, 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_param_set_get_by_name),
        cmocka_unit_test(test_param_refuses_unknown_out_of_range_and_nonfinite),
        cmocka_unit_test(test_param_validate_finds_first_bad),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
