/* Plant ocean current: drift to the current's velocity, Eq. 41 profile, piecewise profile. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "plant_test_util.h"

static const double k_zero6[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};

static void ned_velocity(const rovplant *p, double vn[3])
{
    double eta[6], nu[6];
    rovplant_get_eta(p, eta);
    rovplant_get_nu(p, nu);
    {
        const double cf = cos(eta[3]), sf = sin(eta[3]), ct = cos(eta[4]), st = sin(eta[4]);
        const double cp = cos(eta[5]), sp = sin(eta[5]);
        const double r[9] = {cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st,
                             sp * ct, cp * cf + sf * st * sp,  -cp * sf + st * sp * cf,
                             -st,     ct * sf,                 ct * cf};
        for (int k = 0; k < 3; ++k) {
            vn[k] = r[k * 3] * nu[0] + r[k * 3 + 1] * nu[1] + r[k * 3 + 2] * nu[2];
        }
    }
}

static void test_plant_unpowered_vehicle_drifts_with_current(void **state)
{
    static const double vc[3] = {0.3, -0.2, 0.1};
    static const double eta0[6] = {0.0, 0.0, 5.0, 0.0, 0.0, 0.8};
    rovplant *p = pt_create("kaxan");
    double vn[3], nu[6], vcr[3];
    (void)state;
    assert_non_null(p);
    assert_int_equal(pt_set(p, "current.profile", 2.0), 0);
    assert_int_equal(pt_set(p, "current.seg_count", 1.0), 0);
    assert_int_equal(pt_set(p, "current.seg.1.t_s", 1.0), 0);
    assert_int_equal(pt_set(p, "current.seg.1.vn_mps", vc[0]), 0);
    assert_int_equal(pt_set(p, "current.seg.1.ve_mps", vc[1]), 0);
    assert_int_equal(pt_set(p, "current.seg.1.vd_mps", vc[2]), 0);
    rovplant_reset(p, eta0, 0u);
    pt_step_force_n(p, k_zero6, 1e-3, 500);
    rovplant_get_current_ned(p, vcr);
    assert_true(fabs(vcr[0]) < 1e-15); /* segment starts at 1 s */
    pt_step_force_n(p, k_zero6, 1e-3, 59500);
    rovplant_get_current_ned(p, vcr);
    assert_true(fabs(vcr[0] - vc[0]) < 1e-15);
    ned_velocity(p, vn);
    rovplant_get_nu(p, nu);
    for (int k = 0; k < 3; ++k) {
        assert_true(fabs(vn[k] - vc[k]) < 1e-4);
    }
    for (int k = 3; k < 6; ++k) {
        assert_true(fabs(nu[k]) < 1e-4);
    }
    rovplant_destroy(p);
}

/* The current drags the vehicle: without it nothing moves. */
static void test_plant_no_current_no_drift(void **state)
{
    rovplant *p = pt_create("kaxan");
    double eta[6];
    (void)state;
    assert_non_null(p);
    pt_step_force_n(p, k_zero6, 1e-3, 10000);
    rovplant_get_eta(p, eta);
    for (int k = 0; k < 6; ++k) {
        assert_true(fabs(eta[k]) < 1e-15);
    }
    rovplant_destroy(p);
}

static void test_plant_paper_profile_eq41_standard_decomposition(void **state)
{
    rovplant *p = pt_create("kaxan");
    const double va = 0.5, a = 15.0 * PT_PI / 180.0, b = 30.0 * PT_PI / 180.0;
    const double t_check[5] = {10.0, 30.0, 60.0, 99.0, 101.0};
    double expect[5][3] = {{0.0, 0.0, 0.0},
                           {0.5, 0.0, 0.0},
                           {va * cos(a) * cos(b), va * sin(b), va * sin(a) * cos(b)},
                           {va * cos(a) * cos(b), va * sin(b), va * sin(a) * cos(b)},
                           {0.0, 0.0, 0.0}};
    int i = 0;
    (void)state;
    assert_non_null(p);
    assert_int_equal(pt_set(p, "current.profile", 1.0), 0);
    rovplant_reset(p, NULL, 0u);
    for (long k = 0; k < 102000 && i < 5; ++k) {
        rovplant_step_force(p, k_zero6, 1e-3);
        if (rovplant_time(p) >= t_check[i] - 1e-9) {
            double vc[3];
            rovplant_get_current_ned(p, vc);
            for (int c = 0; c < 3; ++c) {
                assert_true(fabs(vc[c] - expect[i][c]) < 1e-12);
            }
            ++i;
        }
    }
    assert_int_equal(i, 5);
    /* Magnitude is va (the paper's printed first component would not give that). */
    assert_true(fabs(sqrt(expect[2][0] * expect[2][0] + expect[2][1] * expect[2][1] +
                          expect[2][2] * expect[2][2]) -
                     va) < 1e-12);
    rovplant_destroy(p);
}

/* current.t0_s moves the whole Eq. 41 schedule: with t0 = 2.5 s the 0.5 m/s north segment
 * runs from 22.5 s to 52.5 s plant time, and the current ends at 102.5 s, not at 100 s. */
static void test_plant_current_t0_shifts_eq41_schedule(void **state)
{
    rovplant *p = pt_create("kaxan");
    const double t_check[6] = {22.4, 22.6, 52.4, 52.6, 102.4, 102.6};
    const double expect_n[6] = {0.0, 0.5, 0.5, -1.0, -1.0, 0.0}; /* -1: the second segment */
    int i = 0;
    (void)state;
    assert_non_null(p);
    assert_int_equal(pt_set(p, "current.profile", 1.0), 0);
    assert_int_equal(pt_set(p, "current.t0_s", 2.5), 0);
    assert_int_not_equal(pt_set(p, "current.t0_s", -1.0), 0); /* before plant time 0 */
    rovplant_reset(p, NULL, 0u);
    for (long k = 0; k < 103000 && i < 6; ++k) {
        rovplant_step_force(p, k_zero6, 1e-3);
        if (rovplant_time(p) >= t_check[i] - 1e-9) {
            double vc[3];
            rovplant_get_current_ned(p, vc);
            if (expect_n[i] < 0.0) {
                assert_true(vc[1] > 0.2 && vc[2] > 0.1); /* va sin(b), va sin(a) cos(b) */
            } else {
                assert_true(fabs(vc[0] - expect_n[i]) < 1e-12);
                assert_true(fabs(vc[1]) < 1e-12 && fabs(vc[2]) < 1e-12);
            }
            ++i;
        }
    }
    assert_int_equal(i, 6);
    rovplant_destroy(p);
}

static void test_plant_piecewise_profile_picks_latest_started_segment(void **state)
{
    rovplant *p = pt_create("kaxan");
    double vc[3];
    (void)state;
    assert_non_null(p);
    assert_int_equal(pt_set(p, "current.profile", 2.0), 0);
    assert_int_equal(pt_set(p, "current.seg_count", 3.0), 0);
    /* Given out of order on purpose. */
    assert_int_equal(pt_set(p, "current.seg.1.t_s", 2.0), 0);
    assert_int_equal(pt_set(p, "current.seg.1.vn_mps", 0.2), 0);
    assert_int_equal(pt_set(p, "current.seg.2.t_s", 1.0), 0);
    assert_int_equal(pt_set(p, "current.seg.2.vn_mps", 0.1), 0);
    assert_int_equal(pt_set(p, "current.seg.3.t_s", 3.0), 0);
    assert_int_equal(pt_set(p, "current.seg.3.ve_mps", -0.3), 0);
    /* A fourth segment beyond seg_count is ignored. */
    assert_int_equal(pt_set(p, "current.seg.4.vn_mps", 9.0), 0);
    rovplant_reset(p, NULL, 0u);
    pt_step_force_n(p, k_zero6, 1e-3, 500);
    rovplant_get_current_ned(p, vc);
    assert_true(fabs(vc[0]) < 1e-15);
    pt_step_force_n(p, k_zero6, 1e-3, 1000); /* t = 1.5 */
    rovplant_get_current_ned(p, vc);
    assert_true(fabs(vc[0] - 0.1) < 1e-15);
    pt_step_force_n(p, k_zero6, 1e-3, 1000); /* t = 2.5 */
    rovplant_get_current_ned(p, vc);
    assert_true(fabs(vc[0] - 0.2) < 1e-15);
    pt_step_force_n(p, k_zero6, 1e-3, 1000); /* t = 3.5 */
    rovplant_get_current_ned(p, vc);
    assert_true(fabs(vc[0]) < 1e-15 && fabs(vc[1] + 0.3) < 1e-15);
    rovplant_destroy(p);
}

/*
 * Irrotational constant current: the motion relative to the water is the same as without current
 * (Fossen 2011 Property 8.1), for any attitude and rotation. The vehicle starts with a relative
 * velocity nu_r0 in a current vc and must match a no-current run started with nu_r0, with its
 * position offset by vc t. Exercises C_RB's linear-velocity independence and M_A nu_c'.
 */
static void test_plant_motion_relative_to_water_is_current_invariant(void **state)
{
    static const double vc[3] = {0.3, -0.2, 0.1};
    static const double eta0[6] = {0.0, 0.0, 0.0, 0.3, -0.2, 0.5};
    static const double nur0[6] = {0.2, -0.1, 0.05, 0.4, -0.3, 0.6};
    static const double tau[6] = {20.0, 5.0, -8.0, 1.0, 0.5, 2.0};
    rovplant *a = pt_create("kaxan");
    rovplant *b = pt_create("kaxan");
    double r[9], nua[6], nub[6], ea[6], eb[6];
    (void)state;
    assert_non_null(a);
    assert_non_null(b);
    assert_int_equal(pt_set(a, "current.profile", 2.0), 0);
    assert_int_equal(pt_set(a, "current.seg_count", 1.0), 0);
    assert_int_equal(pt_set(a, "current.seg.1.vn_mps", vc[0]), 0);
    assert_int_equal(pt_set(a, "current.seg.1.ve_mps", vc[1]), 0);
    assert_int_equal(pt_set(a, "current.seg.1.vd_mps", vc[2]), 0);
    assert_int_equal(pt_set(a, "vehicle.rg.x", 0.01), 0); /* CG offset: C_RB off-diagonal */
    assert_int_equal(pt_set(b, "vehicle.rg.x", 0.01), 0);
    rovplant_reset(a, eta0, 0u);
    rovplant_reset(b, eta0, 0u);
    {
        const double cf = cos(eta0[3]), sf = sin(eta0[3]), ct = cos(eta0[4]), st = sin(eta0[4]);
        const double cp = cos(eta0[5]), sp = sin(eta0[5]);
        const double rr[9] = {cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st,
                              sp * ct, cp * cf + sf * st * sp,  -cp * sf + st * sp * cf,
                              -st,     ct * sf,                 ct * cf};
        memcpy(r, rr, sizeof r);
    }
    for (int k = 0; k < 6; ++k) {
        nua[k] = nur0[k];
    }
    for (int k = 0; k < 3; ++k) {
        nua[k] += r[k] * vc[0] + r[3 + k] * vc[1] + r[6 + k] * vc[2]; /* + R^T vc */
    }
    assert_int_equal(rovplant_set_nu(a, nua), 0);
    assert_int_equal(rovplant_set_nu(b, nur0), 0);
    pt_step_force_n(a, tau, 1e-3, 10000);
    pt_step_force_n(b, tau, 1e-3, 10000);
    rovplant_get_eta(a, ea);
    rovplant_get_eta(b, eb);
    for (int k = 0; k < 3; ++k) {
        assert_true(fabs(ea[k] - (eb[k] + vc[k] * 10.0)) < 1e-9);
        assert_true(fabs(ea[3 + k] - eb[3 + k]) < 1e-9);
    }
    rovplant_get_nu(a, nua);
    rovplant_get_nu(b, nub);
    for (int k = 3; k < 6; ++k) {
        assert_true(fabs(nua[k] - nub[k]) < 1e-9);
    }
    rovplant_destroy(a);
    rovplant_destroy(b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_plant_unpowered_vehicle_drifts_with_current),
        cmocka_unit_test(test_plant_no_current_no_drift),
        cmocka_unit_test(test_plant_paper_profile_eq41_standard_decomposition),
        cmocka_unit_test(test_plant_current_t0_shifts_eq41_schedule),
        cmocka_unit_test(test_plant_piecewise_profile_picks_latest_started_segment),
        cmocka_unit_test(test_plant_motion_relative_to_water_is_current_invariant),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
