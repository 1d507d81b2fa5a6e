/* J(eta) of Eq. 7: products against the explicit matrix, J^-1 J = I, behaviour near
 * theta = +-90 deg. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "math/angle.h"
#include "math/kin6.h"
#include "math/vec3.h"
#include "test_util.h"

static void random_eta(test_rng *r, float eta[6], float max_pitch_deg)
{
    for (int i = 0; i < 3; ++i) {
        eta[i] = test_rng_uniform(r, -10.0f, 10.0f);
    }
    eta[3] = test_rng_uniform(r, -ROV_PI_F, ROV_PI_F);
    eta[4] = test_rng_uniform(r, -max_pitch_deg, max_pitch_deg) * ROV_DEG2RAD_F;
    eta[5] = test_rng_uniform(r, -ROV_PI_F, ROV_PI_F);
}

static void test_kin6_products_match_explicit_matrix(void **state)
{
    (void)state;
    test_rng rng = {11u};
    for (int n = 0; n < 1000; ++n) {
        float eta[6], nu[6], j[6][6], a[6], b[6];
        random_eta(&rng, eta, 80.0f);
        for (int i = 0; i < 6; ++i) {
            nu[i] = test_rng_uniform(&rng, -1.0f, 1.0f);
        }
        assert_int_equal(kin6_j_matrix(eta, j), KIN6_OK);
        assert_int_equal(kin6_j_mul(eta, nu, a), KIN6_OK);
        assert_int_equal(kin6_jt_mul(eta, nu, b), KIN6_OK);
        for (int i = 0; i < 6; ++i) {
            float jv = 0.0f, jtv = 0.0f;
            for (int k = 0; k < 6; ++k) {
                jv += j[i][k] * nu[k];
                jtv += j[k][i] * nu[k];
            }
            assert_float_equal(a[i], jv, 1e-4f);
            assert_float_equal(b[i], jtv, 1e-4f);
        }
    }
}

/* kin6_prepare evaluates the trigonometry once for both products (the controller's use): R
 * must be rot_from_euler's to the bit, and the prepared products the unprepared ones, also
 * near gimbal lock (the clamp and its status). */
static void test_kin6_prepared_products_are_the_unprepared_ones_bit_for_bit(void **state)
{
    (void)state;
    test_rng rng = {23u};
    for (int n = 0; n < 2000; ++n) {
        float eta[6], v[6];
        random_eta(&rng, eta, (n % 4 == 0) ? 90.0f : 80.0f);
        if (n % 50 == 0) {
            eta[4] = (n % 100 == 0) ? 0.5f * ROV_PI_F : -0.5f * ROV_PI_F; /* clamped */
        }
        for (int i = 0; i < 6; ++i) {
            v[i] = test_rng_uniform(&rng, -2.0f, 2.0f);
        }
        kin6_j j;
        kin6_prepare(eta, &j);
        const euler3f e = {eta[3], eta[4], eta[5]};
        const mat3f r = rot_from_euler(e);
        assert_memory_equal(&j.r, &r, sizeof r);
        float a[6], b[6];
        assert_int_equal(kin6_j_mul_prepared(&j, v, a), kin6_j_mul(eta, v, b));
        assert_memory_equal(a, b, sizeof a);
        assert_int_equal(kin6_jt_mul_prepared(&j, v, a), kin6_jt_mul(eta, v, b));
        assert_memory_equal(a, b, sizeof a);
        if (n % 50 == 0) {
            assert_int_equal(j.status, KIN6_CLAMPED);
        }
    }
}

static void test_kin6_jinv_j_is_identity_away_from_gimbal_lock(void **state)
{
    (void)state;
    test_rng rng = {12u};
    for (int n = 0; n < 2000; ++n) {
        float eta[6], nu[6], x[6], nu2[6];
        random_eta(&rng, eta, 85.0f);
        for (int i = 0; i < 6; ++i) {
            nu[i] = test_rng_uniform(&rng, -2.0f, 2.0f);
        }
        assert_int_equal(kin6_j_mul(eta, nu, x), KIN6_OK);
        kin6_jinv_mul(eta, x, nu2);
        for (int i = 0; i < 6; ++i) {
            /* 1/cos(85 deg) ~ 11.5 amplifies float rounding in T. */
            assert_float_equal(nu2[i], nu[i], 2e-5f * 12.0f);
        }
    }
}

static void test_kin6_pure_yaw_rate_gives_psi_dot(void **state)
{
    (void)state;
    const float eta[6] = {0, 0, 0, 0, 0, 0.7f};
    const float nu[6] = {1.0f, 0, 0, 0, 0, 0.2f};
    float d[6];
    kin6_j_mul(eta, nu, d);
    assert_float_equal(d[0], cosf(0.7f), 1e-6f);
    assert_float_equal(d[1], sinf(0.7f), 1e-6f);
    assert_float_equal(d[5], 0.2f, 1e-6f);
    assert_float_equal(d[3], 0.0f, 1e-6f);
}

static void test_kin6_near_gimbal_lock_is_clamped_finite_and_flagged(void **state)
{
    (void)state;
    const float pitches[4] = {0.5f * ROV_PI_F, -0.5f * ROV_PI_F, 0.5f * ROV_PI_F - 1e-4f,
                              89.5f * ROV_DEG2RAD_F};
    for (int i = 0; i < 4; ++i) {
        const float eta[6] = {0, 0, 0, 0.3f, pitches[i], 0.1f};
        const float nu[6] = {0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f};
        float d[6], f[6], j[6][6];
        assert_int_equal(kin6_j_mul(eta, nu, d), KIN6_CLAMPED);
        assert_int_equal(kin6_jt_mul(eta, nu, f), KIN6_CLAMPED);
        assert_int_equal(kin6_j_matrix(eta, j), KIN6_CLAMPED);
        for (int k = 0; k < 6; ++k) {
            assert_true(isfinite(d[k]) && isfinite(f[k]));
            /* The clamp bounds the growth: |1/cos| <= 1/KIN6_COS_THETA_MIN. */
            assert_true(fabsf(d[k]) <= 2.0f / KIN6_COS_THETA_MIN);
        }
        /* J^-1 is exact even here: T^-1 T = I holds for the clamped T. */
        float nu2[6];
        kin6_jinv_mul(eta, d, nu2);
        assert_float_equal(nu2[0], nu[0], 1e-5f);
    }
    /* Just outside the band: not clamped. */
    const float eta_ok[6] = {0, 0, 0, 0, 89.0f * ROV_DEG2RAD_F, 0};
    const float nu[6] = {0};
    float d[6];
    assert_int_equal(kin6_j_mul(eta_ok, nu, d), KIN6_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_kin6_products_match_explicit_matrix),
        cmocka_unit_test(test_kin6_prepared_products_are_the_unprepared_ones_bit_for_bit),
        cmocka_unit_test(test_kin6_jinv_j_is_identity_away_from_gimbal_lock),
        cmocka_unit_test(test_kin6_pure_yaw_rate_gives_psi_dot),
        cmocka_unit_test(test_kin6_near_gimbal_lock_is_clamped_finite_and_flagged),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
