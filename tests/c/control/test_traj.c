/* Trajectories: start at the vehicle pose at rest, C2 continuity (derivatives match finite
 * differences, no jumps), helix geometry, square and waypoints end where they should,
 * validation, parameter names. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "control/traj.h"
#include "math/angle.h"

static const float k_eta0[6] = {1.0f, -2.0f, 3.0f, 0.1f, -0.1f, 0.7f};

static void start(traj_t *t, const traj_config *c)
{
    assert_int_equal(traj_init(t, c), TRAJ_OK);
    traj_start(t, 10.0f, k_eta0);
}

static void assert_at_rest_at_start(const traj_t *t)
{
    traj_ref r;
    traj_eval(t, 10.0f, &r);
    const int idx[4] = {0, 1, 2, 5};
    for (int j = 0; j < 4; ++j) {
        assert_float_equal((r.eta[idx[j]]), (k_eta0[idx[j]]), 1e-5f);
        assert_float_equal((r.eta_dot[idx[j]]), (0.0f), 1e-6f);
        assert_float_equal((r.eta_ddot[idx[j]]), (0.0f), 1e-6f);
    }
    assert_float_equal((r.eta[3]), (0.0f), 0.0f);
    assert_float_equal((r.eta[4]), (0.0f), 0.0f);
    /* Before the start too. */
    traj_eval(t, 0.0f, &r);
    assert_float_equal((r.eta[0]), (k_eta0[0]), 1e-5f);
    assert_float_equal((r.eta_dot[0]), (0.0f), 0.0f);
}

/* Central differences of eta and eta_dot match eta_dot and eta_ddot, and eta_ddot has no
 * jumps (C2), sampled densely over [t0, t0 + dur]. */
static void assert_c2(const traj_t *t, float dur, float dtol, float ddtol)
{
    const float h = 1e-3f;
    traj_ref prev;
    traj_eval(t, 10.0f, &prev);
    for (float tt = 10.0f + 0.01f; tt < 10.0f + dur; tt += 0.01f) {
        traj_ref a, b, m;
        const float ta = tt - h, tb = tt + h;
        const float h2 = tb - ta; /* the span float time really has (exact subtraction) */
        traj_eval(t, ta, &a);
        traj_eval(t, tb, &b);
        traj_eval(t, tt, &m);
        for (int i = 0; i < 6; ++i) {
            float dp = b.eta[i] - a.eta[i];
            if (i == 5) {
                dp = angle_wrap_pi(dp);
            }
            assert_true(fabsf(dp / h2 - m.eta_dot[i]) < dtol);
            assert_true(fabsf((b.eta_dot[i] - a.eta_dot[i]) / h2 - m.eta_ddot[i]) <
                        ddtol);
            /* No jumps of velocity or acceleration: samples 2 ms apart differ by less than
             * a jerk of 10 (rad or m)/s^3 allows, and 10 ms apart likewise. */
            assert_true(fabsf(b.eta_ddot[i] - a.eta_ddot[i]) < 0.02f);
            assert_true(fabsf(m.eta_ddot[i] - prev.eta_ddot[i]) < 0.1f);
            assert_true(fabsf(m.eta_dot[i] - prev.eta_dot[i]) < 0.01f);
        }
        prev = m;
    }
}

static void test_traj_helix_starts_at_rest_and_has_paper_geometry(void **state)
{
    (void)state;
    traj_config c;
    traj_config_default(&c);
    assert_float_equal((c.kind), ((float)TRAJ_HELIX), 0.0f);
    assert_float_equal((c.helix_radius_m), (2.0f), 0.0f);
    assert_float_equal((c.helix_period_s), (40.0f), 0.0f);
    assert_float_equal((c.helix_vz_mps), (0.05f), 0.0f);
    traj_t t;
    start(&t, &c);
    assert_at_rest_at_start(&t);
    /* After the ramp: on a circle of radius 2 about a fixed centre, speed R w, vz, yaw rate w. */
    traj_ref r;
    const float w = ROV_TWO_PI_F / 40.0f;
    float cx = 0.0f, cy = 0.0f;
    for (int k = 0; k < 100; ++k) {
        const float tt = 10.0f + c.ramp_s + 0.5f * (float)k;
        traj_eval(&t, tt, &r);
        const float sp = sqrtf(r.eta_dot[0] * r.eta_dot[0] + r.eta_dot[1] * r.eta_dot[1]);
        assert_float_equal((sp), (2.0f * w), 1e-4f);
        assert_float_equal((r.eta_dot[2]), (0.05f), 1e-6f);
        assert_float_equal((r.eta_dot[5]), (w), 1e-6f);
        /* Centre from position and acceleration (points to the centre, |a| = R w^2). */
        const float ax = r.eta_ddot[0], ay = r.eta_ddot[1];
        const float an = sqrtf(ax * ax + ay * ay);
        assert_float_equal((an), (2.0f * w * w), 1e-4f);
        const float ccx = r.eta[0] + 2.0f * ax / an, ccy = r.eta[1] + 2.0f * ay / an;
        if (k == 0) {
            cx = ccx;
            cy = ccy;
        }
        assert_float_equal((ccx), (cx), 2e-3f);
        assert_float_equal((ccy), (cy), 2e-3f);
        /* Heading along the path: psi_d is the direction of the velocity. */
        assert_float_equal((angle_wrap_pi(atan2f(r.eta_dot[1], r.eta_dot[0]) - r.eta[5])),
                           (0.0f), 1e-3f);
    }
    /* The start point is on the circle. */
    assert_float_equal((hypotf(k_eta0[0] - cx, k_eta0[1] - cy)), (2.0f), 2e-3f);
    assert_c2(&t, 60.0f, 2e-3f, 2e-3f);
}

static void test_traj_helix_port_turn_and_fixed_heading(void **state)
{
    (void)state;
    traj_config c;
    traj_config_default(&c);
    c.helix_dir = -1.0f;
    for (int mode = 0; mode < 2; ++mode) {
        c.helix_heading_mode = (float)mode;
        traj_t t;
        start(&t, &c);
        assert_at_rest_at_start(&t);
        assert_c2(&t, 50.0f, 2e-3f, 2e-3f);
        traj_ref r;
        traj_eval(&t, 10.0f + 20.0f, &r);
        const float w = -ROV_TWO_PI_F / 40.0f;
        if (mode == 0) {
            assert_float_equal((r.eta_dot[5]), (w), 1e-6f);
            assert_float_equal((angle_wrap_pi(atan2f(r.eta_dot[1], r.eta_dot[0]) - r.eta[5])),
                               (0.0f), 1e-3f);
        } else {
            assert_float_equal((r.eta[5]), (k_eta0[5]), 1e-6f);
            assert_float_equal((r.eta_dot[5]), (0.0f), 0.0f);
        }
        /* Port turn: the velocity rotates counter-clockwise seen from above (psi decreasing). */
        const float cross = r.eta_dot[0] * r.eta_ddot[1] - r.eta_dot[1] * r.eta_ddot[0];
        assert_true(cross < 0.0f);
    }
}

static void test_traj_square_is_c2_and_closes(void **state)
{
    (void)state;
    traj_config c;
    traj_config_default(&c);
    c.kind = (float)TRAJ_SQUARE;
    for (int mode = 0; mode < 3; ++mode) {
        c.square_heading_mode = (float)(mode & 1);
        c.square_laps = (mode == 2) ? 2.0f : 1.0f; /* the SIL's square.ini: 2 laps */
        traj_t t;
        start(&t, &c);
        assert_at_rest_at_start(&t);
        /* 4 sides of 4 m at 0.2 m/s = 80 s of path clock per lap + 5 s of ramps. */
        const float dur = 80.0f * c.square_laps + c.ramp_s;
        assert_c2(&t, dur + 5.0f, 3e-3f, 3e-3f);
        traj_ref r;
        traj_eval(&t, 10.0f + dur + 1.0f, &r);
        assert_float_equal((r.eta[0]), (k_eta0[0]), 1e-3f);
        assert_float_equal((r.eta[1]), (k_eta0[1]), 1e-3f);
        assert_float_equal((r.eta_dot[0]), (0.0f), 1e-6f);
        /* Mid first side: moving along the start heading at the side speed. */
        traj_eval(&t, 10.0f + 10.0f, &r);
        assert_float_equal((r.eta_dot[0]), (0.2f * cosf(k_eta0[5])), 1e-4f);
        assert_float_equal((r.eta_dot[1]), (0.2f * sinf(k_eta0[5])), 1e-4f);
        /* Passes near the first corner (within the blend's cut, < 0.25 * v * blend). */
        float dmin = 1e9f;
        const float cxr = k_eta0[0] + 4.0f * cosf(k_eta0[5]), cyr = k_eta0[1] + 4.0f * sinf(k_eta0[5]);
        for (float tt = 10.0f; tt < 40.0f; tt += 0.01f) {
            traj_eval(&t, tt, &r);
            dmin = fminf(dmin, hypotf(r.eta[0] - cxr, r.eta[1] - cyr));
        }
        assert_true(dmin < 0.25f * 0.2f * c.blend_s);
    }
}

static void test_traj_waypoints_reach_last_and_are_c2(void **state)
{
    (void)state;
    traj_config c;
    traj_config_default(&c);
    c.kind = (float)TRAJ_WAYPOINTS;
    c.wp_relative = 0.0f;
    c.wp_count = 3.0f;
    const float wp[3][4] = {{3.0f, -2.0f, 4.0f, 0.0f}, {3.0f, 1.0f, 4.0f, 1.0f}, {0.0f, 1.0f, 2.0f, -2.0f}};
    memcpy(c.wp, wp, sizeof wp);
    for (int mode = 0; mode < 3; ++mode) {
        c.wp_heading_mode = (float)mode;
        traj_t t;
        start(&t, &c);
        assert_at_rest_at_start(&t);
        assert_c2(&t, 60.0f, 3e-3f, 5e-3f);
        traj_ref r;
        traj_eval(&t, 1000.0f, &r);
        assert_float_equal((r.eta[0]), (0.0f), 1e-3f);
        assert_float_equal((r.eta[1]), (1.0f), 1e-3f);
        assert_float_equal((r.eta[2]), (2.0f), 1e-3f);
        if (mode == 2) {
            assert_float_equal((r.eta[5]), (-2.0f), 1e-3f);
        }
        if (mode == 1) {
            assert_float_equal((r.eta[5]), (k_eta0[5]), 1e-5f);
        }
        assert_float_equal((r.eta_dot[0]), (0.0f), 1e-6f);
    }
}

/* The SIL's direction_change scenario: 6 m forward and straight back (a 180 deg reversal inside
 * one blend). The blended reference still reaches the turning point, at rest there, and is C2. */
static void test_traj_waypoint_reversal_reaches_turning_point(void **state)
{
    (void)state;
    traj_config c;
    traj_config_default(&c);
    c.kind = (float)TRAJ_WAYPOINTS;
    c.wp_relative = 1.0f;
    c.wp_count = 2.0f;
    c.wp_speed_mps = 0.3f;
    c.wp_heading_mode = 1.0f;
    c.wp[0][0] = 6.0f;
    c.wp[1][0] = 0.0f;
    traj_t t;
    start(&t, &c);
    assert_at_rest_at_start(&t);
    assert_c2(&t, 60.0f, 3e-3f, 3e-3f);
    float fwd_max = -1e9f;
    for (float tt = 10.0f; tt < 60.0f; tt += 0.005f) {
        traj_ref r;
        traj_eval(&t, tt, &r);
        const float fwd = (r.eta[0] - k_eta0[0]) * cosf(k_eta0[5]) +
                          (r.eta[1] - k_eta0[1]) * sinf(k_eta0[5]);
        fwd_max = fmaxf(fwd_max, fwd);
    }
    assert_float_equal((fwd_max), (6.0f), 2e-3f);
    traj_ref r;
    traj_eval(&t, 500.0f, &r);
    assert_float_equal((r.eta[0]), (k_eta0[0]), 1e-3f);
    assert_float_equal((r.eta[1]), (k_eta0[1]), 1e-3f);
}

static void test_traj_hold_step_and_ramp(void **state)
{
    (void)state;
    traj_config c;
    traj_config_default(&c);
    c.kind = (float)TRAJ_HOLD;
    c.hold_dx_m = 1.0f;
    c.hold_dpsi_rad = 0.5f;
    c.hold_ramp_s = 0.0f;
    traj_t t;
    start(&t, &c);
    traj_ref r;
    traj_eval(&t, 9.9f, &r);
    assert_float_equal((r.eta[0]), (k_eta0[0]), 1e-6f);
    traj_eval(&t, 10.0f, &r);
    assert_float_equal((r.eta[0]), (k_eta0[0] + 1.0f), 1e-6f);
    assert_float_equal((r.eta[5]), (k_eta0[5] + 0.5f), 1e-6f);
    c.hold_ramp_s = 4.0f;
    start(&t, &c);
    assert_at_rest_at_start(&t);
    traj_eval(&t, 12.0f, &r);
    assert_float_equal((r.eta[0]), (k_eta0[0] + 0.5f), 1e-5f);
    assert_float_equal((r.eta_dot[0]), (1.875f / 4.0f), 1e-5f);
    traj_eval(&t, 20.0f, &r);
    assert_float_equal((r.eta[0]), (k_eta0[0] + 1.0f), 1e-6f);
    assert_float_equal((r.eta_dot[0]), (0.0f), 0.0f);
    assert_c2(&t, 6.0f, 2e-3f, 5e-3f);
}

static void test_traj_refuses_bad_config_and_stays_finite(void **state)
{
    (void)state;
    traj_config c;
    traj_t t;
    traj_config_default(&c);
    c.kind = 1.5f;
    assert_int_equal(traj_init(&t, &c), TRAJ_ERANGE);
    traj_config_default(&c);
    c.helix_period_s = 0.0f;
    assert_int_equal(traj_init(&t, &c), TRAJ_ERANGE);
    traj_config_default(&c);
    c.helix_radius_m = NAN;
    assert_int_equal(traj_init(&t, &c), TRAJ_ERANGE);
    traj_config_default(&c);
    c.helix_dir = 0.0f;
    assert_int_equal(traj_init(&t, &c), TRAJ_ERANGE);
    traj_config_default(&c);
    c.wp_count = 0.0f;
    assert_int_equal(traj_init(&t, &c), TRAJ_ERANGE);
    traj_config_default(&c);
    c.kind = (float)TRAJ_WAYPOINTS;
    c.wp_count = 2.0f;
    c.wp[1][0] = c.wp[0][0];
    c.wp[1][1] = c.wp[0][1];
    c.wp[1][2] = c.wp[0][2];
    assert_int_equal(traj_init(&t, &c), TRAJ_EDEGENERATE);
    assert_int_equal(traj_init(NULL, &c), TRAJ_EARG);
    /* Non-finite start pose and time: finite output. */
    traj_config_default(&c);
    assert_int_equal(traj_init(&t, &c), TRAJ_OK);
    const float bad[6] = {NAN, INFINITY, 0, 0, 0, -INFINITY};
    traj_start(&t, 0.0f, bad);
    traj_ref r;
    traj_eval(&t, NAN, &r);
    for (int i = 0; i < 6; ++i) {
        assert_true(isfinite(r.eta[i]) && isfinite(r.eta_dot[i]) && isfinite(r.eta_ddot[i]));
    }
    traj_eval(&t, 1e6f, &r);
    for (int i = 0; i < 6; ++i) {
        assert_true(isfinite(r.eta[i]) && isfinite(r.eta_dot[i]) && isfinite(r.eta_ddot[i]));
    }
}

static void test_traj_param_names_exist(void **state)
{
    (void)state;
    const param_table *t = traj_param_table();
    const char *names[] = {"traj.kind", "traj.helix.radius", "traj.helix.period", "traj.helix.vz",
                           "traj.helix.heading_mode", "traj.square.side", "traj.square.speed",
                           "traj.hold.dx", "traj.wp_count", "traj.wp.0.x", "traj.wp.15.psi"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        assert_true(param_find(t, names[i]) >= 0);
    }
    traj_config c;
    traj_config_default(&c);
    assert_int_equal(param_validate(t, &c, NULL), PARAM_OK);
    assert_int_equal(param_set(t, &c, "traj.wp.15.psi", 1.0f), PARAM_OK);
    assert_float_equal((c.wp[15][3]), (1.0f), 0.0f);
    assert_int_equal(param_set(t, &c, "traj.wp.3.y", -7.0f), PARAM_OK);
    assert_float_equal((c.wp[3][1]), (-7.0f), 0.0f);
    assert_int_equal(param_set(t, &c, "traj.kind", 4.0f), PARAM_ERANGE);
    assert_int_equal(param_set(t, &c, "traj.helix.period", 0.0f), PARAM_ERANGE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_traj_helix_starts_at_rest_and_has_paper_geometry),
        cmocka_unit_test(test_traj_helix_port_turn_and_fixed_heading),
        cmocka_unit_test(test_traj_square_is_c2_and_closes),
        cmocka_unit_test(test_traj_waypoints_reach_last_and_are_c2),
        cmocka_unit_test(test_traj_waypoint_reversal_reaches_turning_point),
        cmocka_unit_test(test_traj_hold_step_and_ramp),
        cmocka_unit_test(test_traj_refuses_bad_config_and_stays_finite),
        cmocka_unit_test(test_traj_param_names_exist),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
