/* The board cycle's cheap float helpers against what they replace: clampf (math/clampf.h)
 * against fminf(fmaxf(x, lo), hi), and all_finite / finite_z (math/finite.h) against isfinite,
 * on the values where a wrong version would differ: NaN, +-inf, +-0, subnormals, FLT_MAX, the
 * bounds themselves and their neighbours. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <float.h>
#include <math.h>
#include <stdbool.h>

#include "math/clampf.h"
#include "math/finite.h"
#include "test_util.h"

/* Equal values (+0 and -0 count as equal: fminf/fmaxf may return either) or both NaN. */
static bool same_value(float a, float b)
{
    if (isnan(a) || isnan(b)) {
        return isnan(a) && isnan(b);
    }
    return a <= b && a >= b;
}

static void test_clampf_equals_fminf_fmaxf_on_edge_values(void **state)
{
    (void)state;
    const float xs[] = {NAN,      -NAN,     INFINITY, -INFINITY, 0.0f,      -0.0f,
                        FLT_MIN,  -FLT_MIN, 1e-45f,   -1e-45f,   FLT_MAX,   -FLT_MAX,
                        -2.0f,    -1.0f,    -0.5f,    0.5f,      1.0f,      2.0f,
                        12.0f,    -12.0f,   nextafterf(12.0f, 0.0f), nextafterf(-12.0f, 0.0f),
                        nextafterf(12.0f, 100.0f), nextafterf(-12.0f, -100.0f)};
    const float bounds[][2] = {{-1.0f, 1.0f}, {0.0f, 1.0f}, {-12.0f, 12.0f}, {-0.0f, 0.0f},
                               {2.0f, 2.0f},  {-FLT_MAX, FLT_MAX}, {-INFINITY, INFINITY}};
    for (size_t b = 0; b < sizeof bounds / sizeof bounds[0]; ++b) {
        for (size_t i = 0; i < sizeof xs / sizeof xs[0]; ++i) {
            const float lo = bounds[b][0], hi = bounds[b][1];
            const float want = fminf(fmaxf(xs[i], lo), hi);
            const float got = clampf(xs[i], lo, hi);
            assert_true(same_value(got, want));
            const bool passed_nan = isnan(got) != 0; /* a NaN input is clamped to lo */
            assert_false(passed_nan);
        }
    }
}

static void test_clampf_equals_fminf_fmaxf_on_random_values(void **state)
{
    (void)state;
    test_rng rng = {7u};
    for (int n = 0; n < 100000; ++n) {
        const float lo = test_rng_uniform(&rng, -100.0f, 0.0f);
        const float hi = test_rng_uniform(&rng, 0.0f, 100.0f);
        const float x = test_rng_uniform(&rng, -200.0f, 200.0f);
        assert_true(same_value(clampf(x, lo, hi), fminf(fmaxf(x, lo), hi)));
    }
}

static void test_all_finite_equals_isfinite_of_every_value(void **state)
{
    (void)state;
    const float finite[] = {0.0f, -0.0f, FLT_MIN, 1e-45f, -1e-45f, FLT_MAX, -FLT_MAX, 3.0f};
    const float bad[] = {NAN, -NAN, INFINITY, -INFINITY};
    float v[9];
    for (size_t i = 0; i < 9; ++i) {
        v[i] = finite[i % (sizeof finite / sizeof finite[0])];
    }
    assert_true(all_finite(v, 9));
    assert_true(all_finite(v, 0)); /* no value: nothing non-finite */
    /* One bad value anywhere, the others finite (FLT_MAX included: x * 0 must not overflow). */
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; ++k) {
        for (size_t at = 0; at < 9; ++at) {
            const float keep = v[at];
            v[at] = bad[k];
            assert_false(all_finite(v, 9));
            assert_true(all_finite(v, at)); /* the values before it */
            assert_false(finite_z_ok(finite_z(v, 9) + finite_z(finite, 1)));
            v[at] = keep;
        }
    }
    /* Sums of finite_z of finite parts stay finite: the INS state check adds five of them. */
    assert_true(finite_z_ok(finite_z(finite, 8) + finite_z(finite, 8) + finite_z(v, 9)));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_clampf_equals_fminf_fmaxf_on_edge_values),
        cmocka_unit_test(test_clampf_equals_fminf_fmaxf_on_random_values),
        cmocka_unit_test(test_all_finite_equals_isfinite_of_every_value),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
