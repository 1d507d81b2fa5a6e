/* The application cycle: start-up alignment at 0 V, then tracking; guards; parameter routing. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdbool.h>
#include <string.h>

#include "app/app.h"
#include "err/rov_err.h"
#include "math/matn.h"

#define G 9.81f

static void push_static(app_t *a, float t)
{
    const ins_imu_sample imu = {{0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, -G}};
    app_push_imu(a, &imu, t);
    const float v[3] = {0.0f, 0.0f, 0.0f};
    app_push_dvl(a, v, true, t);
    app_push_depth(a, 2.0f, t);
    app_push_heading(a, 0.3f, t);
}

/* One cycle as the SIL composes it: the navigation step, a start as soon as the app is READY,
 * the control step on the estimate (or on eta/nu when given). */
static void run_cycle_on(app_t *a, float t, const float *eta, const float *nu, app_output *out)
{
    app_navigate(a, t, out);
    if (out->mode == APP_MODE_READY) {
        assert_int_equal(app_start(a, t), 0);
    }
    app_control(a, t, eta != NULL ? eta : out->nav.eta, nu != NULL ? nu : out->nav.nu, out);
}

static void run_cycle(app_t *a, float t, app_output *out)
{
    run_cycle_on(a, t, NULL, NULL, out);
}

/* App with a 1 s alignment (200 IMU samples at 200 Hz) so the tests know when tracking starts. */
static void init_app(app_t *a, ctrl_kind kind)
{
    app_params p;
    app_params_default(&p);
    assert_int_equal(app_param_set(&p, "app.align_s", 1.0f), PARAM_OK);
    assert_int_equal(app_param_set(&p, "ins.align_samples", 200.0f), PARAM_OK);
    assert_int_equal(app_init(a, &p, kind), 0);
}

static void test_app_param_routing_by_name(void **state)
{
    (void)state;
    app_params p;
    app_params_default(&p);
    assert_int_equal(app_param_set(&p, "hsmc.kd.x", 321.0f), PARAM_OK);
    assert_int_equal(app_param_set(&p, "app.align_s", 2.0f), PARAM_OK);
    assert_int_equal(app_param_set(&p, "no.such.name", 1.0f), PARAM_ENOTFOUND);
    assert_int_equal(app_param_set(&p, "hsmc.kd.x", -1.0f), PARAM_ERANGE);
    float v = 0.0f;
    assert_int_equal(app_param_get(&p, "hsmc.kd.x", &v), PARAM_OK);
    assert_float_equal(v, 321.0f, 0.0f);
    /* Every listed parameter can be read back by its own name: indices and names agree. */
    const size_t n = app_param_count();
    assert_true(n > 40);
    for (size_t i = 0; i < n; ++i) {
        const char *name, *unit;
        float val, lo, hi, back;
        assert_int_equal(app_param_info(&p, i, &name, &unit, &val, &lo, &hi), PARAM_OK);
        assert_int_equal(app_param_get(&p, name, &back), PARAM_OK);
        assert_float_equal(back, val, 0.0f);
        assert_true(lo <= val && val <= hi);
    }
    const char *name, *unit;
    float val, lo, hi;
    assert_int_equal(app_param_info(&p, n, &name, &unit, &val, &lo, &hi), PARAM_ENOTFOUND);
}

static void test_app_aligns_at_zero_volts_then_tracks(void **state)
{
    (void)state;
    static app_t a;
    init_app(&a, CTRL_HSMC);
    app_output out;
    float t = 0.0f;
    int tracking_at = -1;
    for (int k = 0; k < 400; ++k, t += 0.005f) {
        push_static(&a, t);
        run_cycle(&a, t, &out);
        if (out.mode == APP_MODE_ALIGNING) {
            for (int i = 0; i < 4; ++i) {
                assert_float_equal(out.volts[i], 0.0f, 0.0f);
            }
        } else if (tracking_at < 0) {
            tracking_at = k;
        }
        for (int i = 0; i < 4; ++i) {
            assert_true(isfinite(out.volts[i]));
        }
    }
    /* 200 alignment samples at 200 Hz, collected once heading and depth are known: tracking
     * starts after about 200 cycles. */
    assert_true(tracking_at >= 195 && tracking_at <= 220);
    assert_int_equal(out.mode, APP_MODE_TRACKING);
    /* The trajectory started at the estimated pose: heading and depth of the aiding. */
    assert_float_equal(out.nav.eta[5], 0.3f, 0.02f);
    assert_float_equal(out.nav.eta[2], 2.0f, 0.05f);
}

static void test_app_nonfinite_state_latches_zero_volts(void **state)
{
    (void)state;
    static app_t a;
    init_app(&a, CTRL_PID);
    app_output out;
    float t = 0.0f;
    for (int k = 0; k < 260; ++k, t += 0.005f) {
        push_static(&a, t);
        run_cycle(&a, t, &out);
    }
    assert_int_equal(out.mode, APP_MODE_TRACKING);
    const float eta[6] = {NAN, 0, 2, 0, 0, 0};
    const float nu[6] = {0};
    push_static(&a, t);
    run_cycle_on(&a, t, eta, nu, &out);
    assert_int_equal(out.mode, APP_MODE_FAULT);
    assert_true((out.faults & APP_FAULT_NONFINITE) != 0u);
    for (int i = 0; i < 4; ++i) {
        assert_float_equal(out.volts[i], 0.0f, 0.0f);
    }
    /* Latched: a good state afterwards does not re-arm the outputs. */
    const float eta_ok[6] = {0, 0, 2, 0, 0, 0};
    t += 0.005f;
    push_static(&a, t);
    run_cycle_on(&a, t, eta_ok, nu, &out);
    assert_int_equal(out.mode, APP_MODE_FAULT);
    assert_float_equal(out.volts[0], 0.0f, 0.0f);
}

static void test_app_imu_timeout_gives_zero_volts(void **state)
{
    (void)state;
    static app_t a;
    init_app(&a, CTRL_HSMC);
    app_output out;
    float t = 0.0f;
    for (int k = 0; k < 260; ++k, t += 0.005f) {
        push_static(&a, t);
        run_cycle(&a, t, &out);
    }
    assert_int_equal(out.mode, APP_MODE_TRACKING);
    /* IMU stops; cycles go on for longer than app.sensor_timeout_s. */
    for (int k = 0; k < 30; ++k, t += 0.005f) {
        run_cycle(&a, t, &out);
    }
    assert_int_equal(out.mode, APP_MODE_FAULT);
    assert_true((out.faults & APP_FAULT_IMU_TIMEOUT) != 0u);
    assert_float_equal(out.volts[2], 0.0f, 0.0f);
}

/* app_init passes the refusing module's code up unchanged, and the code names its module. */
static void test_app_init_passes_module_errors_through(void **state)
{
    (void)state;
    static app_t a;
    app_params p;
    app_params_default(&p);
    /* Inside every table range, but the dead zone (4.7 V) is not below vmax: thrmap refuses. */
    assert_int_equal(app_param_set(&p, "thrmap.vmax", 3.0f), PARAM_OK);
    const int rc = app_init(&a, &p, CTRL_HSMC);
    assert_int_equal(rc, THRMAP_ERANGE);
    assert_string_equal(app_error_name(rc), "THRMAP_ERANGE");
    assert_string_equal(rov_err_module(rc), "thrmap");
    /* A value outside its table range is param's refusal. */
    app_params_default(&p);
    p.ctrl.hsmc_kd[0] = -1.0f;
    assert_int_equal(app_init(&a, &p, CTRL_HSMC), PARAM_ERANGE);
    /* app_start before alignment, app_set_params while tracking: the app's own codes. */
    init_app(&a, CTRL_HSMC);
    assert_int_equal(app_start(&a, 0.0f), APP_ENOTREADY);
    assert_string_equal(rov_err_module(APP_ENOTREADY), "app");
}

/* A set refused by the last module initialised (thrmap) after the controller had accepted its
 * new gain: the app runs on its previous parameters, bit for bit as an app that never saw the
 * set, while the same gain accepted changes the voltages. */
static void test_app_refused_set_params_keeps_the_running_configuration(void **state)
{
    (void)state;
    static app_t a, b, c;
    init_app(&a, CTRL_HSMC);
    init_app(&b, CTRL_HSMC);
    init_app(&c, CTRL_HSMC);
    app_output oa, ob, oc;
    float t = 0.0f;
    for (int k = 0; k < 260; ++k, t += 0.005f) {
        push_static(&a, t);
        push_static(&b, t);
        push_static(&c, t);
        app_cycle(&a, t, &oa);
        app_cycle(&b, t, &ob);
        app_cycle(&c, t, &oc);
    }
    assert_int_equal(oa.mode, APP_MODE_READY);
    app_params p = a.p;
    assert_int_equal(app_param_set(&p, "hsmc.kd.x", 321.0f), PARAM_OK);
    assert_int_equal(app_set_params(&c, &p), 0);
    assert_int_equal(app_param_set(&p, "thrmap.vmax", 3.0f), PARAM_OK);
    assert_int_equal(app_set_params(&a, &p), THRMAP_ERANGE);
    assert_memory_equal(&a.p, &b.p, sizeof a.p);
    assert_int_equal(app_start(&a, t), 0);
    assert_int_equal(app_start(&b, t), 0);
    assert_int_equal(app_start(&c, t), 0);
    bool differed = false;
    for (int k = 0; k < 200; ++k, t += 0.005f) {
        push_static(&a, t);
        push_static(&b, t);
        push_static(&c, t);
        /* 0.5 m off in x so the surge gain matters */
        float eta[6];
        app_navigate(&a, t, &oa);
        memcpy(eta, oa.nav.eta, sizeof eta);
        eta[0] += 0.5f;
        app_control(&a, t, eta, oa.nav.nu, &oa);
        app_navigate(&b, t, &ob);
        app_control(&b, t, eta, ob.nav.nu, &ob);
        app_navigate(&c, t, &oc);
        app_control(&c, t, eta, oc.nav.nu, &oc);
        assert_memory_equal(oa.volts, ob.volts, sizeof oa.volts);
        differed = differed || memcmp(oa.volts, oc.volts, sizeof oa.volts) != 0;
    }
    assert_int_equal(oa.mode, APP_MODE_TRACKING);
    assert_true(differed);
}

/* Every code of the modules below the app has its own name and lies in its module's range. */
static void test_app_error_codes_are_distinct_and_named(void **state)
{
    (void)state;
    static const struct {
        int code;
        const char *name;
        const char *module;
    } k[] = {
        {PARAM_ENOTFOUND, "PARAM_ENOTFOUND", "param"}, {PARAM_ERANGE, "PARAM_ERANGE", "param"},
        {PARAM_EARG, "PARAM_EARG", "param"},           {MATN_ENOTPD, "MATN_ENOTPD", "matn"},
        {MATN_EDIM, "MATN_EDIM", "matn"},              {INS_EARG, "INS_EARG", "ins"},
        {INS_ECONFIG, "INS_ECONFIG", "ins"},           {TRAJ_EARG, "TRAJ_EARG", "traj"},
        {TRAJ_ERANGE, "TRAJ_ERANGE", "traj"},
        {TRAJ_EDEGENERATE, "TRAJ_EDEGENERATE", "traj"},
        {CTRL_EARG, "CTRL_EARG", "ctrl"},              {CTRL_ERANGE, "CTRL_ERANGE", "ctrl"},
        {CTRL_EINPUT, "CTRL_EINPUT", "ctrl"},          {CTRL_ENUMERIC, "CTRL_ENUMERIC", "ctrl"},
        {CTRL_EKIND, "CTRL_EKIND", "ctrl"},            {ALLOC_EARG, "ALLOC_EARG", "alloc"},
        {ALLOC_ERANGE, "ALLOC_ERANGE", "alloc"},       {ALLOC_ERANK, "ALLOC_ERANK", "alloc"},
        {THRMAP_EARG, "THRMAP_EARG", "thrmap"},        {THRMAP_ERANGE, "THRMAP_ERANGE", "thrmap"},
        {APP_ENOTREADY, "APP_ENOTREADY", "app"},       {APP_ETRACKING, "APP_ETRACKING", "app"},
    };
    for (size_t i = 0; i < sizeof k / sizeof k[0]; ++i) {
        assert_true(k[i].code < 0);
        assert_string_equal(app_error_name(k[i].code), k[i].name);
        assert_string_equal(rov_err_module(k[i].code), k[i].module);
        for (size_t j = 0; j < i; ++j) {
            assert_int_not_equal(k[i].code, k[j].code);
        }
    }
    assert_string_equal(app_error_name(0), "OK");
    assert_string_equal(app_error_name(-1), "?");
    assert_string_equal(rov_err_module(-1), "?");
    assert_string_equal(rov_err_module(1), "");
}

/* app_cycle() starts nothing by itself: aligned, it waits in READY at 0 V until app_start(). */
static void test_app_waits_ready_until_started(void **state)
{
    (void)state;
    static app_t a;
    init_app(&a, CTRL_HSMC);
    app_output out;
    float t = 0.0f;
    for (int k = 0; k < 300; ++k, t += 0.005f) {
        push_static(&a, t);
        app_cycle(&a, t, &out);
        assert_int_not_equal(out.mode, APP_MODE_TRACKING);
    }
    assert_int_equal(out.mode, APP_MODE_READY);
    for (int i = 0; i < 4; ++i) {
        assert_float_equal(out.volts[i], 0.0f, 0.0f);
    }
    assert_int_equal(app_start(&a, t), 0);
    push_static(&a, t);
    app_cycle(&a, t, &out);
    assert_int_equal(out.mode, APP_MODE_TRACKING);
}

/* app_cycle() is app_navigate() then app_control() on the estimate, bit for bit; control on
 * another state (here the estimate plus 0.5 m in x) changes the voltages. */
static void test_app_cycle_is_navigate_then_control_on_the_estimate(void **state)
{
    (void)state;
    static app_t a, b, c;
    init_app(&a, CTRL_HSMC);
    init_app(&b, CTRL_HSMC);
    init_app(&c, CTRL_HSMC);
    app_output oa, ob, oc;
    float t = 0.0f;
    bool differed = false;
    for (int k = 0; k < 400; ++k, t += 0.005f) {
        push_static(&a, t);
        push_static(&b, t);
        push_static(&c, t);
        app_cycle(&a, t, &oa);
        app_navigate(&b, t, &ob);
        app_control(&b, t, ob.nav.eta, ob.nav.nu, &ob);
        app_navigate(&c, t, &oc);
        float eta[6];
        memcpy(eta, oc.nav.eta, sizeof eta);
        eta[0] += 0.5f;
        app_control(&c, t, eta, oc.nav.nu, &oc);
        if (k == 250) {
            assert_int_equal(app_start(&a, t), 0);
            assert_int_equal(app_start(&b, t), 0);
            assert_int_equal(app_start(&c, t), 0);
        }
        assert_memory_equal(oa.volts, ob.volts, sizeof oa.volts);
        assert_memory_equal(oa.tau, ob.tau, sizeof oa.tau);
        assert_int_equal(oa.mode, ob.mode);
        differed = differed || memcmp(oa.volts, oc.volts, sizeof oa.volts) != 0;
    }
    assert_int_equal(oa.mode, APP_MODE_TRACKING);
    assert_true(differed);
}

/* The allocator's saturation reaches the controller within the loop: with the vehicle 5 m off
 * the path the X demand saturates the thrusters, and from the next cycle on the controller
 * reports its x integrator frozen (anti-windup), long before the integrator clamp (hsmc.imax
 * = 20 s) could flag it. */
static void test_app_feeds_allocator_saturation_back_to_the_controller(void **state)
{
    (void)state;
    static app_t a;
    init_app(&a, CTRL_HSMC);
    app_output out;
    float t = 0.0f;
    for (int k = 0; k < 260; ++k, t += 0.005f) {
        push_static(&a, t);
        run_cycle(&a, t, &out);
    }
    assert_int_equal(out.mode, APP_MODE_TRACKING);
    assert_int_equal(out.ctrl.sat_flags, 0u);
    const float eta[6] = {out.ref.eta[0] + 5.0f, out.ref.eta[1], out.ref.eta[2], 0.0f, 0.0f,
                          out.ref.eta[5]};
    const float nu[6] = {0};
    bool alloc_saturated = false;
    bool frozen = false;
    for (int k = 0; k < 4; ++k, t += 0.005f) {
        push_static(&a, t);
        run_cycle_on(&a, t, eta, nu, &out);
        if (alloc_saturated && (out.ctrl.sat_flags & CTRL_DOF_X) != 0u) {
            frozen = true;
        }
        alloc_saturated = alloc_saturated || (out.alloc.sat_mask & CTRL_DOF_X) != 0u;
    }
    assert_true(alloc_saturated);
    assert_true(frozen);
}

/* app.align_s is a wait of its own: with 200 alignment samples (1 s) and app.align_s = 3 s,
 * the app is READY (and tracking once started) after 3 s of IMU data, not when the samples
 * are in. */
static void test_app_waits_align_s_beyond_the_alignment_samples(void **state)
{
    (void)state;
    static app_t a;
    app_params p;
    app_params_default(&p);
    assert_int_equal(app_param_set(&p, "app.align_s", 3.0f), PARAM_OK);
    assert_int_equal(app_param_set(&p, "ins.align_samples", 200.0f), PARAM_OK);
    assert_int_equal(app_init(&a, &p, CTRL_HSMC), 0);
    app_output out;
    int tracking_at = -1;
    for (int k = 0; k < 800 && tracking_at < 0; ++k) {
        const float t = 0.005f * (float)k;
        push_static(&a, t);
        run_cycle(&a, t, &out);
        if (out.mode == APP_MODE_TRACKING) {
            tracking_at = k;
        }
    }
    assert_true(tracking_at >= 598 && tracking_at <= 605);
}

/* A vehicle's [gains] are its firmware defaults, and never leak onto another vehicle. */
static void test_app_vehicle_gains_are_defaults_of_that_vehicle_only(void **state)
{
    app_params p;
    float kd = 0.0f, kd0 = 0.0f;
    const vehicle_desc *heavy = vehicle_find("bluerov2_heavy");
    const vehicle_desc *kaxan = vehicle_find("kaxan");
    (void)state;
    assert_non_null(heavy);
    assert_non_null(kaxan);
    assert_true(heavy->n_params > 0u && kaxan->n_params == 0u);
    app_params_default(&p);
    assert_int_equal(app_param_get(&p, "hsmc.kd.x", &kd0), PARAM_OK);
    assert_int_equal(app_params_from_vehicle(&p, heavy), PARAM_OK);
    for (uint32_t i = 0; i < heavy->n_params; ++i) {
        assert_int_equal(app_param_get(&p, heavy->params[i].name, &kd), PARAM_OK);
        assert_true(fabsf(kd - heavy->params[i].value) < 1e-6f * (1.0f + fabsf(kd)));
    }
    assert_int_equal(p.ctrl.dof_mask, 0x3fu); /* 6-DOF */
    assert_int_equal(app_params_from_vehicle(&p, kaxan), PARAM_OK);
    assert_int_equal(app_param_get(&p, "hsmc.kd.x", &kd), PARAM_OK);
    assert_true(fabsf(kd - kd0) < 1e-6f); /* back to the compiled default */
}

/* The degraded hold's horizontal cut (app_set_horizontal_off): with the DVL fresh, for
 * app.brake_s after the call the app is bit for bit an app without it (the controller brakes
 * and holds on all axes); from then on surge and sway are 0 while heave and yaw are still
 * driven; a second call keeps the first time; off = false and app_stop() clear it; a DVL
 * silent before the call shortens the braking by its silence; app.brake_s = 0 or no DVL ever
 * cut at once. The vehicle is put 0.5 m off in x and y, moving at 0.3 m/s, with 0.2 m of
 * depth and 0.2 rad of yaw error. */
static void test_app_horizontal_off_brakes_for_brake_s_then_zeroes_surge_and_sway(void **state)
{
    (void)state;
    static app_t a, b;
    init_app(&a, CTRL_HSMC);
    init_app(&b, CTRL_HSMC);
    assert_true(a.p.app.brake_s > 0.0f); /* the degraded hold brakes by default */
    app_params p = a.p;
    assert_int_equal(app_param_set(&p, "app.brake_s", 0.5f), PARAM_OK);
    assert_int_equal(app_set_params(&a, &p), 0);
    assert_int_equal(app_set_params(&b, &p), 0);
    app_output oa, ob;
    float t = 0.0f;
    for (int k = 0; k < 260; ++k, t += 0.005f) {
        push_static(&a, t);
        push_static(&b, t);
        run_cycle(&a, t, &oa);
        run_cycle(&b, t, &ob);
    }
    assert_int_equal(oa.mode, APP_MODE_TRACKING);
    const float t_off = t;
    app_set_horizontal_off(&a, true, t_off);
    int braking = 0, cut = 0;
    for (int k = 0; k < 200; ++k, t += 0.005f) {
        if (k == 50) {
            app_set_horizontal_off(&a, true, t); /* again: the first time stays */
        }
        const traj_ref r = oa.ref; /* the previous cycle's (app_navigate clears out) */
        push_static(&a, t);
        push_static(&b, t);
        app_navigate(&a, t, &oa);
        app_navigate(&b, t, &ob);
        const float eta[6] = {r.eta[0] + 0.5f, r.eta[1] + 0.5f, r.eta[2] + 0.2f, 0.0f, 0.0f,
                              r.eta[5] + 0.2f};
        const float nu[6] = {0.3f, 0.3f, 0.0f, 0.0f, 0.0f, 0.0f};
        app_control(&a, t, eta, nu, &oa);
        app_control(&b, t, eta, nu, &ob);
        if (t - t_off < 0.5f - 1e-4f) {
            assert_false(app_horizontal_zeroed(&a, t));
            assert_memory_equal(oa.volts, ob.volts, sizeof oa.volts);
            assert_memory_equal(oa.tau, ob.tau, sizeof oa.tau);
            assert_true(fabsf(oa.tau[0]) > 1.0f && fabsf(oa.tau[1]) > 1.0f);
            ++braking;
        } else if (t - t_off > 0.5f + 1e-4f) {
            assert_true(app_horizontal_zeroed(&a, t));
            assert_float_equal(oa.tau[0], 0.0f, 0.0f);
            assert_float_equal(oa.tau[1], 0.0f, 0.0f);
            assert_float_equal(oa.ctrl.tau[0], 0.0f, 0.0f);
            assert_true(fabsf(oa.tau[2]) > 1.0f && fabsf(oa.tau[5]) > 0.1f);
            assert_true(fabsf(ob.tau[0]) > 1.0f); /* the other app still pushes */
            ++cut;
        }
        assert_int_equal(oa.mode, APP_MODE_TRACKING);
    }
    assert_true(braking >= 99 && cut >= 99);
    app_set_horizontal_off(&a, false, t);
    assert_false(app_horizontal_zeroed(&a, t));
    app_set_horizontal_off(&a, true, t);
    assert_false(app_horizontal_zeroed(&a, t + 0.4f)); /* re-set after a clear: a new time */
    assert_true(app_horizontal_zeroed(&a, t + 0.51f));
    assert_true(app_horizontal_zeroed(&a, NAN)); /* non-finite time: the safe side */
    app_stop(&a);
    assert_false(app_horizontal_zeroed(&a, t + 1.0f));
    assert_false(app_horizontal_zeroed(NULL, t));
    /* A DVL that stopped 0.3 s ago (timed out): the dead reckoning began then, 0.2 s of
     * braking are left; one silent for longer than app.brake_s: none. */
    const float v0[3] = {0.0f, 0.0f, 0.0f};
    app_push_dvl(&a, v0, true, t);
    app_push_dvl(&a, v0, false, t + 0.2f); /* no bottom lock: not a sample */
    app_set_horizontal_off(&a, false, t);
    app_set_horizontal_off(&a, true, t + 0.3f);
    assert_false(app_horizontal_zeroed(&a, t + 0.45f));
    assert_true(app_horizontal_zeroed(&a, t + 0.51f));
    app_set_horizontal_off(&a, false, t);
    app_set_horizontal_off(&a, true, t + 0.6f);
    assert_true(app_horizontal_zeroed(&a, t + 0.6f));
    p.app.brake_s = 0.0f;
    assert_int_equal(app_set_params(&a, &p), 0);
    app_set_horizontal_off(&a, true, t);
    assert_true(app_horizontal_zeroed(&a, t));
    init_app(&b, CTRL_HSMC); /* no valid DVL sample ever: nothing to brake on */
    app_set_horizontal_off(&b, true, 1.0f);
    assert_true(app_horizontal_zeroed(&b, 1.0f));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_app_param_routing_by_name),
        cmocka_unit_test(test_app_aligns_at_zero_volts_then_tracks),
        cmocka_unit_test(test_app_nonfinite_state_latches_zero_volts),
        cmocka_unit_test(test_app_imu_timeout_gives_zero_volts),
        cmocka_unit_test(test_app_init_passes_module_errors_through),
        cmocka_unit_test(test_app_refused_set_params_keeps_the_running_configuration),
        cmocka_unit_test(test_app_error_codes_are_distinct_and_named),
        cmocka_unit_test(test_app_waits_ready_until_started),
        cmocka_unit_test(test_app_cycle_is_navigate_then_control_on_the_estimate),
        cmocka_unit_test(test_app_feeds_allocator_saturation_back_to_the_controller),
        cmocka_unit_test(test_app_waits_align_s_beyond_the_alignment_samples),
        cmocka_unit_test(test_app_vehicle_gains_are_defaults_of_that_vehicle_only),
        cmocka_unit_test(test_app_horizontal_off_brakes_for_brake_s_then_zeroes_surge_and_sway),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
