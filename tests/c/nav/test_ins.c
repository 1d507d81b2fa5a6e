/*
 * INS + error-state KF: configuration, Jacobians against finite differences, alignment, bias
 * observability, aided vs dead reckoning, one hour of covariance health, outliers, outage,
 * heading wrap, and NEES consistency over a Monte Carlo. The truth is nav_truth.h (double).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "math/matn.h"
#include "nav/ins.h"
#include "nav_truth.h"
#include "test_util.h"

#define DEG (NT_PI / 180.0)

static ins_config default_cfg(void)
{
    ins_config c;
    ins_config_default(&c);
    return c;
}

static double wrap(double a) { return atan2(sin(a), cos(a)); }

static uint32_t health_of(const ins_t *s)
{
    ins_output o;
    ins_get_output(s, &o);
    return o.health;
}

/* Double-precision comparison with an explicit tolerance (cmocka's float macro is float). */
static void near_d(double a, double b, double tol, const char *what, int line)
{
    if (!(fabs(a - b) <= tol)) {
        print_error("line %d: %s = %.9g, expected %.9g +- %.3g\n", line, what, a, b, tol);
        fail();
    }
}
#define assert_near(a, b, tol) near_d((a), (b), (tol), #a, __LINE__)

/* ---------------------------------------------------------------- configuration, API */

static void test_ins_default_config_validates_and_params_are_named(void **state)
{
    (void)state;
    ins_config c = default_cfg();
    const param_table *t = ins_param_table();
    assert_non_null(t);
    assert_true(t->count >= 30u);
    assert_int_equal(param_validate(t, &c, NULL), PARAM_OK);
    for (size_t i = 0; i < t->count; ++i) {
        assert_memory_equal(t->desc[i].name, "ins.", 4);
    }
    assert_true(param_find(t, "ins.gyro_noise") >= 0);
    assert_true(param_find(t, "ins.dvl_sigma_mps") >= 0);
    assert_true(param_find(t, "ins.gate_chi2") >= 0);
    assert_true(param_find(t, "ins.aiding") >= 0);
    assert_int_equal(param_set(t, &c, "ins.dvl_sigma_mps", 0.02f), PARAM_OK);
    assert_float_equal((c.dvl_sigma_mps), (0.02f), 0.0f);
    float g = 0.0f;
    assert_int_equal(param_get(t, &c, "ins.gyro_noise", &g), PARAM_OK);
    assert_float_equal((g), (3.39e-4f), 1e-9f);
    ins_t s;
    assert_int_equal(ins_init(&s, &c), 0);
    assert_false(ins_healthy(&s)); /* not initialised */
    ins_output out;
    ins_get_output(&s, &out);
    assert_true((out.health & INS_HEALTH_NOT_INIT) != 0u);
}

static void test_ins_init_rejects_bad_config_and_null(void **state)
{
    (void)state;
    ins_t s;
    ins_config c = default_cfg();
    assert_int_equal(ins_init(NULL, &c), INS_EARG);
    assert_int_equal(ins_init(&s, NULL), INS_EARG);
    c.gyro_noise = -1.0f;
    assert_int_equal(ins_init(&s, &c), INS_ECONFIG);
    c = default_cfg();
    c.dvl_sigma_mps = NAN;
    assert_int_equal(ins_init(&s, &c), INS_ECONFIG);
    c = default_cfg();
    c.var_min_pos = 1.0f;
    c.var_max_pos = 0.5f; /* floor above ceiling */
    assert_int_equal(ins_init(&s, &c), INS_ECONFIG);
    /* NULL-safe calls */
    ins_predict(NULL, NULL, 0.005f);
    assert_int_equal(ins_update_dvl(NULL, NULL, 0.0f), INS_EARG);
    assert_int_equal(ins_update_depth(NULL, 0.0f, 0.0f), INS_EARG);
    assert_int_equal(ins_update_heading(NULL, 0.0f, 0.0f), INS_EARG);
    assert_false(ins_healthy(NULL));
    /* Updates before initialisation do nothing. */
    c = default_cfg();
    assert_int_equal(ins_init(&s, &c), 0);
    assert_int_equal(ins_update_depth(&s, 1.0f, 0.0f), INS_REJECTED_NOT_READY);
}

/* A static level vehicle with perfect sensors stays where it is. */
static void test_ins_strapdown_static_level_is_stationary(void **state)
{
    (void)state;
    ins_config c = default_cfg();
    ins_t s;
    assert_int_equal(ins_init(&s, &c), 0);
    const float eta[6] = {1.0f, 2.0f, 3.0f, 0.0f, 0.0f, 0.5f};
    const float v0[3] = {0.0f, 0.0f, 0.0f};
    ins_set_state(&s, eta, v0);
    assert_true(ins_healthy(&s));
    const ins_imu_sample imu = {{0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, -9.81f}};
    for (int i = 0; i < 2000; ++i) {
        ins_predict(&s, &imu, 0.005f);
    }
    ins_output out;
    ins_get_output(&s, &out);
    for (int k = 0; k < 3; ++k) {
        assert_float_equal((out.eta[k]), (eta[k]), 1e-4f);
        assert_float_equal((out.vel_ned[k]), (0.0f), 1e-5f);
    }
    assert_float_equal((out.eta[5]), (0.5f), 1e-6f);
    /* Position variance grows (x, y unobservable without aiding). */
    assert_true(out.var_diag[INS_IX_POS] > c.init_sigma_pos_m * c.init_sigma_pos_m);
}

/* ---------------------------------------------------------------- Jacobians */

/* F against a finite difference of a double-precision strapdown of the nominal state,
 * perturbed by dx (the error definitions of ins.h). */
static void strap_d(double r0[3][3], const double v0[3], const double p0[3],
                    const double bg[3], const double ba[3], const ins_imu_sample *imu, double dt,
                    double r1[3][3], double v1[3], double p1[3])
{
    double w[3], f[3], fn[3], e[3][3];
    for (int k = 0; k < 3; ++k) {
        w[k] = ((double)imu->gyro_rps[k] - bg[k]) * dt;
        f[k] = (double)imu->accel_mps2[k] - ba[k];
    }
    for (int i = 0; i < 3; ++i) {
        fn[i] = r0[i][0] * f[0] + r0[i][1] * f[1] + r0[i][2] * f[2];
    }
    fn[2] += NT_G;
    nt_exp(w, e);
    nt_mul(r0, e, r1);
    for (int k = 0; k < 3; ++k) {
        v1[k] = v0[k] + fn[k] * dt;
        p1[k] = p0[k] + v0[k] * dt;
    }
}

/* An INS at a tilted, moving state (the F tests' operating point). */
static const float k_f_eta[6] = {1.0f, -2.0f, 5.0f, 0.2f, -0.3f, 2.0f};
static const float k_f_vel[3] = {0.5f, -0.3f, 0.1f};

static void moving_ins(ins_t *s, ins_config *c)
{
    *c = default_cfg();
    assert_int_equal(ins_init(s, c), 0);
    ins_set_state(s, k_f_eta, k_f_vel);
}

static void test_ins_transition_matrix_matches_finite_difference(void **state)
{
    (void)state;
    ins_t s;
    ins_config c;
    moving_ins(&s, &c);
    const float *eta = k_f_eta, *vel = k_f_vel;
    const ins_imu_sample imu = {{0.1f, -0.2f, 0.3f}, {1.0f, 2.0f, -9.0f}};
    const double dt = 0.05; /* large step: F's first-order terms dominate its error */
    float ff[INS_NX * INS_NX];
    ins_transition_matrix(&s, &imu, (float)dt, ff);

    double r0[3][3], v0[3], p0[3], zero[3] = {0, 0, 0};
    nt_rot_from_quat(ins_get_quat(&s), r0);
    for (int k = 0; k < 3; ++k) {
        v0[k] = (double)vel[k];
        p0[k] = (double)eta[k];
    }
    double r1[3][3], v1[3], p1[3];
    strap_d(r0, v0, p0, zero, zero, &imu, dt, r1, v1, p1);
    test_rng rng = {77u};
    for (int trial = 0; trial < 20; ++trial) {
        double dx[INS_NX];
        for (int i = 0; i < INS_NX; ++i) {
            dx[i] = 1e-4 * test_rng_normal(&rng);
        }
        /* Perturbed truth: R = Exp(dtheta) R0, v = v0 + dv, ..., biases = 0 + db. */
        double e[3][3], r0p[3][3], v0p[3], p0p[3];
        nt_exp(&dx[INS_IX_ATT], e);
        nt_mul(e, r0, r0p);
        for (int k = 0; k < 3; ++k) {
            v0p[k] = v0[k] + dx[INS_IX_VEL + k];
            p0p[k] = p0[k] + dx[INS_IX_POS + k];
        }
        double r1p[3][3], v1p[3], p1p[3];
        strap_d(r0p, v0p, p0p, &dx[INS_IX_BG], &dx[INS_IX_BA], &imu, dt, r1p, v1p, p1p);
        double dx1[INS_NX];
        nt_att_err(r1p, r1, dx1);
        for (int k = 0; k < 3; ++k) {
            dx1[INS_IX_VEL + k] = v1p[k] - v1[k];
            dx1[INS_IX_POS + k] = p1p[k] - p1[k];
            dx1[INS_IX_BG + k] = dx[INS_IX_BG + k];
            dx1[INS_IX_BA + k] = dx[INS_IX_BA + k];
        }
        for (int i = 0; i < INS_NX; ++i) {
            double pred = 0.0;
            for (int j = 0; j < INS_NX; ++j) {
                pred += (double)ff[i * INS_NX + j] * dx[j];
            }
            /* Second-order terms (dt^2 |A|^2 |dx|) ~ 1e-6 here, float F ~ 1e-7 relative. */
            assert_near(pred, dx1[i], 3e-6);
        }
    }
}

/* ins_predict's block-sparse P <- F P F^T + Q (docs/nav.md, "Block-sparse propagation": one
 * triangle of the 9 x 9 part, the skew's six non-zeros) against the dense product in double,
 * with ins_transition_matrix's F, on a P made dense by DVL updates; exactly symmetric after. */
static void test_ins_predict_covariance_is_f_p_ft_plus_q(void **state)
{
    (void)state;
    ins_t s;
    ins_config c;
    moving_ins(&s, &c);
    test_rng rng = {91u};
    const ins_imu_sample base = {{0.1f, -0.2f, 0.3f}, {1.0f, 2.0f, -9.0f}};
    ins_imu_sample imu = base;
    for (int k = 0; k < 200; ++k) { /* turning and accelerating: correlations between blocks */
        for (int i = 0; i < 3; ++i) { /* noise within the fault detection's rate and freeze */
            imu.gyro_rps[i] = base.gyro_rps[i] + test_rng_uniform(&rng, -1e-3f, 1e-3f);
            imu.accel_mps2[i] = base.accel_mps2[i] + test_rng_uniform(&rng, -1e-2f, 1e-2f);
        }
        ins_predict(&s, &imu, 0.005f);
        if (k % 10 == 0) {
            ins_output o;
            ins_get_output(&s, &o);
            const float z[3] = {o.nu[0] + 0.01f, o.nu[1] - 0.01f, o.nu[2]};
            (void)ins_update_dvl(&s, z, 0.005f * (float)k);
        }
    }
    const float dt = 0.05f;
    float p0[INS_NX * INS_NX], p1[INS_NX * INS_NX], ff[INS_NX * INS_NX];
    ins_get_covariance(&s, p0);
    ins_transition_matrix(&s, &imu, dt, ff);
    ins_predict(&s, &imu, dt);
    ins_get_covariance(&s, p1);
    /* Q = diag(qc dt) per block (none on position), in float as the filter forms it. */
    const double q[5] = {(double)(c.gyro_noise * c.gyro_noise * dt),
                         (double)(c.accel_noise * c.accel_noise * dt), 0.0,
                         (double)(c.gyro_bias_rw * c.gyro_bias_rw * dt),
                         (double)(c.accel_bias_rw * c.accel_bias_rw * dt)};
    int off_diag_nonzero = 0;
    for (int i = 0; i < INS_NX; ++i) {
        for (int j = 0; j < INS_NX; ++j) {
            double want = (i == j) ? q[i / 3] : 0.0;
            for (int a = 0; a < INS_NX; ++a) {
                for (int b = 0; b < INS_NX; ++b) {
                    want += (double)ff[i * INS_NX + a] * (double)p0[a * INS_NX + b] *
                            (double)ff[j * INS_NX + b];
                }
            }
            const double scale = sqrt((double)p1[i * INS_NX + i] * (double)p1[j * INS_NX + j]);
            assert_near((double)p1[i * INS_NX + j], want, 1e-5 * scale);
            assert_true(p1[i * INS_NX + j] <= p1[j * INS_NX + i] &&
                        p1[i * INS_NX + j] >= p1[j * INS_NX + i]); /* exactly symmetric */
            off_diag_nonzero += (i / 3 != j / 3 && fabs(want) > 1e-3 * scale) ? 1 : 0;
        }
    }
    assert_true(off_diag_nonzero > 40); /* the blocks F mixes were really correlated */
}

static void test_ins_measurement_jacobians_match_finite_difference(void **state)
{
    (void)state;
    ins_config c = default_cfg();
    ins_t s;
    assert_int_equal(ins_init(&s, &c), 0);
    const float eta[6] = {0.0f, 0.0f, 3.0f, 0.3f, -0.4f, 2.5f};
    const float vel[3] = {0.8f, -0.5f, 0.2f};
    const double veld[3] = {0.8, -0.5, 0.2};
    ins_set_state(&s, eta, vel);
    float hd[3 * INS_NX], hz[INS_NX], hp[INS_NX];
    assert_int_equal(ins_measurement_jacobians(&s, hd, hz, hp), 0);
    double r[3][3];
    nt_rot_from_quat(ins_get_quat(&s), r);
    test_rng rng = {5u};
    for (int trial = 0; trial < 20; ++trial) {
        double dx[INS_NX];
        for (int i = 0; i < INS_NX; ++i) {
            dx[i] = 1e-4 * test_rng_normal(&rng);
        }
        double e[3][3], rp[3][3], vp[3];
        nt_exp(&dx[INS_IX_ATT], e);
        nt_mul(e, r, rp);
        for (int k = 0; k < 3; ++k) {
            vp[k] = (double)vel[k] + dx[INS_IX_VEL + k];
        }
        for (int i = 0; i < 3; ++i) {
            const double z0 = r[0][i] * veld[0] + r[1][i] * veld[1] + r[2][i] * veld[2];
            const double z1 = rp[0][i] * vp[0] + rp[1][i] * vp[1] + rp[2][i] * vp[2];
            double pred = 0.0;
            for (int j = 0; j < INS_NX; ++j) {
                pred += (double)hd[i * INS_NX + j] * dx[j];
            }
            assert_near(pred, z1 - z0, 1e-6);
        }
        double pz = 0.0, pp = 0.0;
        for (int j = 0; j < INS_NX; ++j) {
            pz += (double)hz[j] * dx[j];
            pp += (double)hp[j] * dx[j];
        }
        assert_near(pz, dx[INS_IX_POS + 2], 1e-12);
        const double dpsi = wrap(atan2(rp[1][0], rp[0][0]) - atan2(r[1][0], r[0][0]));
        assert_near(pp, dpsi, 1e-6);
    }
}

/* ---------------------------------------------------------------- alignment */

static void test_ins_align_static_levels_and_takes_heading(void **state)
{
    (void)state;
    ins_config c = default_cfg();
    ins_t s;
    assert_int_equal(ins_init(&s, &c), 0);
    nt_traj tr = {NT_STATIC, {0, 0, 4.0}, {3.0 * DEG, -2.0 * DEG, 170.0 * DEG}, 0, 1, 0, 0, 0, 0};
    nt_sensors ss;
    nt_sensors_default(&ss, 3u, 1.0, 0.0);
    ss.bg[0] = 0.003;
    ss.bg[1] = -0.002;
    ss.bg[2] = 0.004;
    int rc = 0, n = 0;
    while (rc == 0 && n < 10000) {
        ins_imu_sample imu;
        nt_imu(&ss, &tr, 0.005 * n, 0.005, &imu);
        rc = ins_align_static(&s, &imu, nt_heading(&ss, &tr, 0.005 * n), 4.0f);
        ++n;
    }
    assert_int_equal(rc, 1);
    assert_int_equal(n, 400);
    ins_output out;
    ins_get_output(&s, &out);
    assert_true(ins_healthy(&s));
    assert_float_equal((out.eta[3]), (3.0f * (float)DEG), 0.1f * (float)DEG);
    assert_float_equal((out.eta[4]), (-2.0f * (float)DEG), 0.1f * (float)DEG);
    assert_near(wrap((double)out.eta[5] - 170.0 * DEG), 0.0, 0.3 * DEG);
    assert_float_equal((out.eta[2]), (4.0f), 1e-6f);
    assert_float_equal((out.gyro_bias[0]), (0.003f), 5e-4f);
    assert_float_equal((out.gyro_bias[2]), (0.004f), 5e-4f);
    /* Motion restarts the averaging. */
    assert_int_equal(ins_init(&s, &c), 0);
    ins_imu_sample still = {{0, 0, 0}, {0, 0, -9.81f}}, moving = {{0.5f, 0, 0}, {0, 0, -9.81f}};
    for (int i = 0; i < 399; ++i) {
        assert_int_equal(ins_align_static(&s, &still, 0.0f, 1.0f), 0);
    }
    assert_int_equal(ins_align_static(&s, &moving, 0.0f, 1.0f), 0);
    assert_int_equal(ins_align_static(&s, &still, 0.0f, 1.0f), 0);
}

/* ---------------------------------------------------------------- bias observability */

static void test_ins_static_estimates_gyro_biases_and_vertical_accel_bias(void **state)
{
    (void)state;
    ins_config c = default_cfg();
    nt_traj tr = {NT_STATIC, {0, 0, 10.0}, {2.0 * DEG, -1.0 * DEG, 30.0 * DEG}, 0, 1, 0, 0, 0, 0};
    static nt_sim m;
    nt_sim_init(&m, &tr, &c, 11u, 1.0, 0.0, false);
    const double bg[3] = {0.3 * DEG, -0.4 * DEG, 0.45 * DEG}, ba[3] = {0.08, -0.1, 0.19};
    memcpy(m.ss.bg, bg, sizeof bg);
    memcpy(m.ss.ba, ba, sizeof ba);
    double worst_tilt = 0.0, worst_yaw = 0.0, worst_bg = 0.0, worst_baz = 0.0;
    const double t_conv = 120.0;
    while (m.t < 240.0) {
        nt_sim_step(&m);
        double e[INS_NX];
        nt_sim_error(&m, e);
        worst_tilt = fmax(worst_tilt, fmax(fabs(e[0]), fabs(e[1])));
        worst_yaw = fmax(worst_yaw, fabs(e[2]));
        if (m.t >= t_conv) {
            for (int k = 0; k < 3; ++k) {
                worst_bg = fmax(worst_bg, fabs(e[INS_IX_BG + k]) / fabs(bg[k]));
            }
            worst_baz = fmax(worst_baz, fabs(e[INS_IX_BA + 2]) / fabs(ba[2]));
        }
    }
    double e_end[INS_NX];
    nt_sim_error(&m, e_end);
    const double end_tilt = fmax(fabs(e_end[0]), fabs(e_end[1]));
    double rt[3][3];
    nt_rot(tr.eul0, rt);
    /* -f_n x dtheta with f_n = [0, 0, -g]: [-g dtheta_y, g dtheta_x]. */
    const double cx = -NT_G * e_end[1] - (rt[0][0] * e_end[INS_IX_BA] +
                                          rt[0][1] * e_end[INS_IX_BA + 1] +
                                          rt[0][2] * e_end[INS_IX_BA + 2]);
    const double cy = NT_G * e_end[0] - (rt[1][0] * e_end[INS_IX_BA] +
                                         rt[1][1] * e_end[INS_IX_BA + 1] +
                                         rt[1][2] * e_end[INS_IX_BA + 2]);
    const double comb = sqrt(cx * cx + cy * cy);
    print_message("static: combination %.4f m/s^2, end tilt %.3f deg, worst tilt %.3f deg yaw %.3f deg, after %.0f s: gyro bias rel %.3f, "
                  "accel z rel %.3f\n",
                  comb, end_tilt / DEG, worst_tilt / DEG, worst_yaw / DEG, t_conv, worst_bg, worst_baz);
    /* Static, tilt and horizontal accel bias are one observable combination (docs/nav.md):
     * the tilt accumulated while the unknown gyro bias (0.3-0.4 deg/s) was being estimated and
     * |ba_h| / g = 0.7 deg are split between the two by the prior, so the tilt error is bounded
     * (not small), while the observable combination -f_n x dtheta - R dba (the horizontal
     * velocity-error rate) is small. */
    assert_true(worst_tilt < 2.0 * DEG);
    assert_true(comb < 0.1 * sqrt(ba[0] * ba[0] + ba[1] * ba[1]));
    assert_true(worst_yaw < 3.0 * DEG);
    assert_true(worst_bg < 0.10);  /* within 10 % from 120 s on */
    assert_true(worst_baz < 0.10);
    assert_true(ins_healthy(&m.ins));
}

/* Static: g dtheta_y + (R dba)_x is observable, not each; a turn rotates the body-frame bias
 * against the NED-frame tilt error and separates them (docs/nav.md, observability). */
static void test_ins_horizontal_accel_bias_needs_attitude_change(void **state)
{
    (void)state;
    ins_config c = default_cfg();
    const double ba[3] = {0.12, -0.15, 0.1};
    /* Static: the horizontal accel bias stays poorly known. */
    nt_traj st = {NT_STATIC, {0, 0, 10.0}, {0, 0, 0.3}, 0, 1, 0, 0, 0, 0};
    static nt_sim m;
    nt_sim_init(&m, &st, &c, 21u, 1.0, 0.0, false);
    memcpy(m.ss.ba, ba, sizeof ba);
    while (m.t < 150.0) {
        nt_sim_step(&m);
    }
    ins_output out;
    ins_get_output(&m.ins, &out);
    const double sd_static = sqrt((double)out.var_diag[INS_IX_BA]);
    double e[INS_NX];
    nt_sim_error(&m, e);
    const double err_static = fmax(fabs(e[INS_IX_BA]), fabs(e[INS_IX_BA + 1]));
    /* Yaw back and forth on the spot, +-90 deg over 60 s. A constant-rate spin would not do:
     * a horizontal gyro bias then makes a tilt error rotating at the spin rate, the same
     * signature as a horizontal accel bias (docs/nav.md). */
    nt_traj sp = {NT_SPIN, {0, 0, 10.0}, {0, 0, 0.3}, 0, 1, 0, 1.0 * DEG, 2.0 * NT_PI / 60.0,
                  0.5 * NT_PI};
    nt_sim_init(&m, &sp, &c, 21u, 1.0, 0.0, false);
    memcpy(m.ss.ba, ba, sizeof ba);
    double worst = 0.0;
    while (m.t < 240.0) {
        nt_sim_step(&m);
        if (m.t >= 120.0) {
            nt_sim_error(&m, e);
            worst = fmax(worst, fmax(fabs(e[INS_IX_BA]) / fabs(ba[0]),
                                     fabs(e[INS_IX_BA + 1]) / fabs(ba[1])));
        }
    }
    ins_get_output(&m.ins, &out);
    const double sd_spin = sqrt((double)out.var_diag[INS_IX_BA]);
    print_message("horizontal accel bias: static sd %.4f err %.4f; spin sd %.4f worst rel err "
                  "%.3f\n", sd_static, err_static, sd_spin, worst);
    assert_true(sd_static > 0.05);   /* not observable while static */
    assert_true(sd_spin < 0.2 * sd_static);
    /* Within 25 % from 120 s on. With the REFERENCE bias random walk (6e-3 m/s^3/sqrt(Hz)) the
     * filter's steady-state sigma is ~0.02 m/s^2 (16 % of 0.12): 10 % is not reachable here. */
    assert_true(worst < 0.25);
}

/* ---------------------------------------------------------------- aided vs dead reckoning */

typedef struct {
    double rms, max;
} pos_stats;

static pos_stats run_helix(bool aiding, uint64_t seed, double t_end)
{
    ins_config c = default_cfg();
    c.aiding = aiding ? 1.0f : 0.0f;
    /* The paper's helix: R = 2 m, period 40 s, 0.05 m/s descent. */
    nt_traj tr = {NT_HELIX, {0, 0, 5.0}, {0, 0, 0}, 2.0, 40.0, 0.05, 2.0 * DEG, 0, 0};
    static nt_sim m;
    nt_sim_init(&m, &tr, &c, seed, 1.0, 1.0, false);
    /* Turn-on biases (REFERENCE: up to 0.5 deg/s and 0.196 m/s^2). */
    const double bg[3] = {0.2 * DEG, -0.3 * DEG, 0.25 * DEG}, ba[3] = {0.05, -0.08, 0.1};
    memcpy(m.ss.bg, bg, sizeof bg);
    memcpy(m.ss.ba, ba, sizeof ba);
    double se = 0.0, mx = 0.0;
    long n = 0;
    while (m.t < t_end) {
        nt_sim_step(&m);
        double e[INS_NX];
        nt_sim_error(&m, e);
        const double d2 = e[6] * e[6] + e[7] * e[7] + e[8] * e[8];
        se += d2;
        mx = fmax(mx, sqrt(d2));
        ++n;
    }
    pos_stats r = {sqrt(se / (double)n), mx};
    return r;
}

static void test_ins_aided_beats_dead_reckoning_on_helix(void **state)
{
    (void)state;
    const pos_stats kf = run_helix(true, 31u, 100.0);
    const pos_stats dr = run_helix(false, 31u, 100.0);
    print_message("helix 100 s: aided rms %.4f m max %.4f m; INS alone rms %.2f m max %.2f m; "
                  "ratio %.0f\n", kf.rms, kf.max, dr.rms, dr.max, dr.rms / kf.rms);
    assert_true(kf.rms < 0.25);
    assert_true(kf.max < 0.5);
    assert_true(dr.rms > 50.0 * kf.rms);
}

/* ---------------------------------------------------------------- long run numerics */

static void check_cov(const ins_t *s, const ins_config *c)
{
    float p[INS_NX * INS_NX], l[INS_NX * INS_NX];
    ins_get_covariance(s, p);
    for (int i = 0; i < INS_NX; ++i) {
        for (int j = 0; j < i; ++j) {
            assert_float_equal((p[i * INS_NX + j]), (p[j * INS_NX + i]), 0.0f);
        }
        const float d = p[i * INS_NX + i];
        const float lo[5] = {c->var_min_att, c->var_min_vel, c->var_min_pos, c->var_min_bg,
                             c->var_min_ba};
        const float hi[5] = {c->var_max_att, c->var_max_vel, c->var_max_pos, c->var_max_bg,
                             c->var_max_ba};
        assert_true(isfinite(d));
        assert_true(d >= lo[i / 3] && d <= hi[i / 3]);
    }
    assert_int_equal(matn_cholesky(l, p, INS_NX), MATN_OK);
}

/* ins_cov_condition's ceiling in use: coasting (no aiding), the position variances grow with
 * the velocity's, x and y (tilt errors times g) faster than z, so the position block is met
 * with some variances above the ceiling and some below. Each step: every variance within its
 * bounds, P exactly symmetric, no numeric fault. (Not checked: positive definiteness;
 * matn_cholesky refuses this coasting P in float32 after the cap, with main's conditioning as
 * with this one.) */
static void test_ins_cov_ceiling_caps_a_partly_exceeded_block(void **state)
{
    (void)state;
    ins_config c = default_cfg();
    c.var_max_pos = 0.02f; /* init 0.1 m (0.01 m^2): reached after a few seconds of coasting */
    ins_t s;
    assert_int_equal(ins_init(&s, &c), 0);
    ins_set_state(&s, k_f_eta, k_f_vel);
    test_rng rng = {5u};
    const ins_imu_sample base = {{0.01f, -0.02f, 0.03f}, {0.1f, 0.2f, -9.8f}};
    int capped = 0, mixed = 0;
    for (int k = 0; k < 4000; ++k) {
        ins_imu_sample imu = base;
        for (int i = 0; i < 3; ++i) {
            imu.gyro_rps[i] += test_rng_uniform(&rng, -1e-3f, 1e-3f);
            imu.accel_mps2[i] += test_rng_uniform(&rng, -1e-2f, 1e-2f);
        }
        ins_predict(&s, &imu, 0.005f);
        float p[INS_NX * INS_NX];
        ins_get_covariance(&s, p);
        for (int i = 0; i < INS_NX; ++i) {
            for (int j = 0; j < i; ++j) {
                assert_true(p[i * INS_NX + j] <= p[j * INS_NX + i] &&
                            p[i * INS_NX + j] >= p[j * INS_NX + i]);
            }
        }
        ins_output o;
        ins_get_output(&s, &o);
        const float lo[5] = {c.var_min_att, c.var_min_vel, c.var_min_pos, c.var_min_bg,
                             c.var_min_ba};
        const float hi[5] = {c.var_max_att, c.var_max_vel, c.var_max_pos, c.var_max_bg,
                             c.var_max_ba};
        for (int i = 0; i < INS_NX; ++i) {
            assert_true(o.var_diag[i] >= lo[i / 3] && o.var_diag[i] <= hi[i / 3]);
        }
        int at_cap = 0;
        for (int i = INS_IX_POS; i < INS_IX_POS + 3; ++i) {
            at_cap += (o.var_diag[i] >= c.var_max_pos) ? 1 : 0; /* never above: just checked */
        }
        capped += (at_cap > 0) ? 1 : 0;
        mixed += (at_cap > 0 && at_cap < 3) ? 1 : 0;
        assert_int_equal(o.health & INS_HEALTH_NUMERIC, 0);
    }
    assert_true(capped > 100);
    assert_true(mixed > 0); /* the block with one variance inside and one outside was met */
}

static void test_ins_one_hour_float32_covariance_stays_spd_and_bounded(void **state)
{
    (void)state;
    ins_config c = default_cfg();
    /* Cheap truth: a slow circle (R = 5 m, 200 s) at constant depth, gentle tilt. */
    nt_traj tr = {NT_CIRCLE, {0, 0, 20.0}, {0, 0, 0}, 5.0, 200.0, 0.0, 1.0 * DEG, 0, 0};
    static nt_sim m;
    nt_sim_init(&m, &tr, &c, 41u, 1.0, 1.0, true);
    float var_first[INS_NX] = {0};
    float var_max_seen[INS_NX] = {0};
    double max_pos_err = 0.0;
    while (m.t < 3600.0) {
        nt_sim_step(&m);
        if (m.k % 2000 == 0) {
            check_cov(&m.ins, &c);
            ins_output out;
            ins_get_output(&m.ins, &out);
            for (int i = 0; i < INS_NX; ++i) {
                var_max_seen[i] = fmaxf(var_max_seen[i], out.var_diag[i]);
                if (m.k == 120000) { /* 10 min */
                    var_first[i] = out.var_diag[i];
                }
            }
            double e[INS_NX];
            nt_sim_error(&m, e);
            max_pos_err = fmax(max_pos_err, sqrt(e[6] * e[6] + e[7] * e[7] + e[8] * e[8]));
        }
    }
    ins_output out;
    ins_get_output(&m.ins, &out);
    print_message("1 h: var pos x %.3g (10 min %.3g) z %.3g att z %.3g bg z %.3g ba z %.3g; max "
                  "pos err %.3f m; accepted dvl %u rejected %u\n",
                  (double)out.var_diag[6], (double)var_first[6], (double)out.var_diag[8],
                  (double)out.var_diag[2], (double)out.var_diag[11], (double)out.var_diag[14],
                  max_pos_err, out.accepted[0], out.rejected[0]);
    assert_true(ins_healthy(&m.ins));
    /* Observable states reach a steady state: the last value is not above the 10 min one by
     * more than noise; x, y position (unobservable) grow slowly, well below the ceiling. */
    for (int i = 0; i < INS_NX; ++i) {
        if (i == INS_IX_POS || i == INS_IX_POS + 1) {
            assert_true(out.var_diag[i] < 100.0f);
        } else {
            assert_true(out.var_diag[i] < 2.0f * var_first[i]);
        }
    }
    assert_true(max_pos_err < 5.0);
    assert_true(out.rejected[0] < out.accepted[0] / 100u);
}

/* ---------------------------------------------------------------- robustness */

static void settle(nt_sim *m, double t_end)
{
    while (m->t < t_end) {
        nt_sim_step(m);
    }
}

static void test_ins_dvl_outlier_and_nan_rejected_without_touching_state(void **state)
{
    (void)state;
    ins_config c = default_cfg();
    nt_traj tr = {NT_HELIX, {0, 0, 5.0}, {0, 0, 0}, 2.0, 40.0, 0.05, 0.0, 0, 0};
    static nt_sim m;
    nt_sim_init(&m, &tr, &c, 51u, 1.0, 0.0, false);
    settle(&m, 20.0);
    static float p_before[INS_NX * INS_NX], p_after[INS_NX * INS_NX];
    ins_get_covariance(&m.ins, p_before);
    ins_output o0, o1;
    ins_get_output(&m.ins, &o0);
    const float big[3] = {10.0f, 0.0f, 0.0f};
    const float nan3[3] = {0.1f, NAN, 0.0f};
    const float inf3[3] = {INFINITY, 0.0f, 0.0f};
    assert_int_not_equal(ins_update_dvl(&m.ins, big, (float)m.t), INS_ACCEPTED);
    assert_int_equal(ins_update_dvl(&m.ins, nan3, (float)m.t), INS_REJECTED_NONFINITE);
    assert_int_equal(ins_update_dvl(&m.ins, inf3, (float)m.t), INS_REJECTED_NONFINITE);
    assert_int_equal(ins_update_depth(&m.ins, NAN, (float)m.t), INS_REJECTED_NONFINITE);
    assert_int_equal(ins_update_heading(&m.ins, INFINITY, (float)m.t), INS_REJECTED_NONFINITE);
    /* A plausible-range outlier is caught by the gate: 0.5 m/s off the truth. */
    float vb[3];
    nt_dvl(&m.ss, &m.tr, m.t, vb);
    vb[1] += 0.5f;
    assert_int_equal(ins_update_dvl(&m.ins, vb, (float)m.t), INS_REJECTED_GATE);
    assert_int_equal(ins_update_depth(&m.ins, (float)nt_depth(&m.ss, &m.tr, m.t) + 2.0f,
                                      (float)m.t),
                     INS_REJECTED_GATE);
    ins_get_output(&m.ins, &o1);
    ins_get_covariance(&m.ins, p_after);
    assert_memory_equal(p_after, p_before, sizeof p_before);
    assert_memory_equal(o1.eta, o0.eta, sizeof o0.eta);
    assert_memory_equal(o1.vel_ned, o0.vel_ned, sizeof o0.vel_ned);
    assert_memory_equal(o1.gyro_bias, o0.gyro_bias, sizeof o0.gyro_bias);
    assert_memory_equal(o1.accel_bias, o0.accel_bias, sizeof o0.accel_bias);
    assert_int_equal(o1.rejected[INS_SENSOR_DVL], o0.rejected[INS_SENSOR_DVL] + 4u);
    assert_int_equal(o1.rejected[INS_SENSOR_DEPTH], o0.rejected[INS_SENSOR_DEPTH] + 2u);
    assert_int_equal(o1.accepted[INS_SENSOR_DVL], o0.accepted[INS_SENSOR_DVL]);
    /* A non-finite IMU sample is skipped and flagged, then clears. */
    const ins_imu_sample bad = {{NAN, 0, 0}, {0, 0, -9.81f}};
    ins_predict(&m.ins, &bad, 0.005f);
    assert_true((health_of(&m.ins) & INS_HEALTH_IMU_BAD) != 0u);
    ins_get_output(&m.ins, &o1);
    assert_memory_equal(o1.eta, o0.eta, sizeof o0.eta);
    nt_sim_step(&m);
    assert_true(ins_healthy(&m.ins));
    /* And the filter goes on accepting good data. */
    settle(&m, 25.0);
    assert_int_equal(m.last_dvl, INS_ACCEPTED);
}

static void test_ins_dvl_outage_30s_coasts_flags_and_recovers(void **state)
{
    (void)state;
    ins_config c = default_cfg();
    nt_traj tr = {NT_HELIX, {0, 0, 5.0}, {0, 0, 0}, 2.0, 40.0, 0.05, 2.0 * DEG, 0, 0};
    static nt_sim m;
    nt_sim_init(&m, &tr, &c, 61u, 1.0, 1.0, false);
    const double ba[3] = {0.05, -0.08, 0.1};
    memcpy(m.ss.ba, ba, sizeof ba);
    settle(&m, 40.0);
    m.dvl_on = false;
    bool flagged = false;
    while (m.t < 70.0) {
        nt_sim_step(&m);
        flagged = flagged || (health_of(&m.ins) & INS_HEALTH_DVL_TIMEOUT) != 0u;
    }
    assert_true(flagged);
    assert_false(ins_healthy(&m.ins));
    double e[INS_NX];
    nt_sim_error(&m, e);
    const double err_coast = sqrt(e[6] * e[6] + e[7] * e[7] + e[8] * e[8]);
    m.dvl_on = true;
    ins_output o0;
    ins_get_output(&m.ins, &o0);
    settle(&m, 75.0);
    ins_output o1;
    ins_get_output(&m.ins, &o1);
    nt_sim_error(&m, e);
    const double err_back = sqrt(e[3] * e[3] + e[4] * e[4] + e[5] * e[5]);
    print_message("outage: pos err after 30 s coast %.3f m; vel err 5 s after return %.4f m/s; "
                  "dvl accepted after return %u, rejected %u\n",
                  err_coast, err_back, o1.accepted[0] - o0.accepted[0],
                  o1.rejected[0] - o0.rejected[0]);
    assert_true(ins_healthy(&m.ins));
    assert_true(o1.accepted[0] - o0.accepted[0] >= 45u);
    assert_true(err_back < 0.02);
    assert_true(err_coast < 20.0);
}

/* A filter whose velocity is far off (beyond its own P) rejects the DVL, then after
 * ins.reject_limit rejections in a row takes it ungated, flags it, and recovers. */
static void test_ins_diverged_filter_recovers_after_reject_limit(void **state)
{
    (void)state;
    ins_config c = default_cfg();
    nt_traj tr = {NT_STATIC, {0, 0, 10.0}, {0, 0, 0.3}, 0, 1, 0, 0, 0, 0};
    static nt_sim m;
    nt_sim_init(&m, &tr, &c, 71u, 1.0, 0.0, false);
    const float eta[6] = {0, 0, 10.0f, 0, 0, 0.3f};
    const float vbad[3] = {0.8f, -0.5f, 0.0f}; /* 0.94 m/s off, init sigma 0.05 m/s */
    ins_set_state(&m.ins, eta, vbad);
    settle(&m, 0.1);
    assert_int_equal(m.last_dvl, INS_REJECTED_GATE);
    bool flagged = false;
    while (m.t < 30.0) {
        nt_sim_step(&m);
        flagged = flagged || (health_of(&m.ins) & INS_HEALTH_DVL_REJECTING) != 0u;
    }
    ins_output out;
    ins_get_output(&m.ins, &out);
    double e[INS_NX];
    nt_sim_error(&m, e);
    print_message("recovery: dvl rejected %u accepted %u, vel err %.4f m/s\n", out.rejected[0],
                  out.accepted[0], sqrt(e[3] * e[3] + e[4] * e[4] + e[5] * e[5]));
    assert_true(flagged);
    assert_true(out.rejected[0] >= (uint32_t)c.reject_limit);
    assert_true(out.rejected[0] < 2u * (uint32_t)c.reject_limit);
    assert_true(ins_healthy(&m.ins));
    assert_true(sqrt(e[3] * e[3] + e[4] * e[4] + e[5] * e[5]) < 0.02);
    assert_int_equal(m.last_dvl, INS_ACCEPTED);
}

static void test_ins_tick_flags_each_sensor_timeout_and_clears(void **state)
{
    (void)state;
    ins_config c = default_cfg();
    c.fdi_imu_timeout_s = 10.0f; /* no IMU here: the aiding time-outs alone (IMU: test_fdi.c) */
    ins_t s;
    assert_int_equal(ins_init(&s, &c), 0);
    const float eta[6] = {0, 0, 2.0f, 0, 0, 0};
    const float v0[3] = {0, 0, 0};
    ins_set_state(&s, eta, v0);
    ins_tick(&s, 100.0f); /* the clock starts here */
    assert_true(ins_healthy(&s));
    (void)ins_update_depth(&s, 2.0f, 103.0f);
    (void)ins_update_heading(&s, 0.0f, 100.5f);
    ins_tick(&s, 105.2f); /* DVL: 5.2 s, heading 4.7 s, depth 2.2 s */
    assert_int_equal(health_of(&s), INS_HEALTH_DVL_TIMEOUT);
    ins_tick(&s, 105.6f);
    assert_int_equal(health_of(&s), INS_HEALTH_DVL_TIMEOUT | INS_HEALTH_HEADING_TIMEOUT);
    ins_tick(&s, 108.5f);
    assert_int_equal(health_of(&s), INS_HEALTH_DVL_TIMEOUT | INS_HEALTH_HEADING_TIMEOUT |
                                   INS_HEALTH_DEPTH_TIMEOUT);
    const float vz[3] = {0, 0, 0};
    assert_int_equal(ins_update_dvl(&s, vz, 108.5f), INS_ACCEPTED);
    (void)ins_update_depth(&s, 2.0f, 108.5f);
    (void)ins_update_heading(&s, 0.0f, 108.5f);
    ins_tick(&s, 108.6f);
    assert_true(ins_healthy(&s));
    /* A NaN sample does not count as an arrival. */
    assert_int_equal(ins_update_depth(&s, NAN, 113.0f), INS_REJECTED_NONFINITE);
    ins_tick(&s, 113.7f);
    assert_true((health_of(&s) & INS_HEALTH_DEPTH_TIMEOUT) != 0u);
}

static void test_ins_heading_innovation_wraps_at_pi(void **state)
{
    (void)state;
    ins_config c = default_cfg();
    ins_t s;
    assert_int_equal(ins_init(&s, &c), 0);
    const float eta[6] = {0, 0, 1, 0, 0, 3.13f};
    const float v0[3] = {0, 0, 0};
    ins_set_state(&s, eta, v0);
    /* Measured -3.13 rad = 3.153 rad: 0.023 rad away, not 6.26. */
    assert_int_equal(ins_update_heading(&s, -3.13f, 0.0f), INS_ACCEPTED);
    ins_output out;
    ins_get_output(&s, &out);
    assert_true(fabs(wrap((double)out.eta[5] - 3.13)) < 0.03);
    assert_true(fabs(wrap((double)out.eta[5] - 3.13)) > 0.005); /* moved towards the fix */
    assert_true(fabs((double)out.eta[5]) > 3.1);
    /* Multi-turn input is wrapped too. */
    assert_int_equal(ins_update_heading(&s, 3.14f + 4.0f * 3.14159265f, 0.0f), INS_ACCEPTED);
}

static void test_ins_aiding_off_is_pure_strapdown(void **state)
{
    (void)state;
    ins_config c = default_cfg();
    c.aiding = 0.0f;
    c.fdi_enable = 0.0f; /* noise-free constant samples (the ideal-sensor case): see test_fdi.c */
    ins_t a, b;
    assert_int_equal(ins_init(&a, &c), 0);
    assert_int_equal(ins_init(&b, &c), 0);
    const float eta[6] = {0, 0, 1, 0.01f, 0.02f, 1.0f};
    const float v0[3] = {0.1f, 0, 0};
    ins_set_state(&a, eta, v0);
    ins_set_state(&b, eta, v0);
    const ins_imu_sample imu = {{0.001f, 0.002f, 0.01f}, {0.1f, 0.0f, -9.8f}};
    const float vb[3] = {0.5f, 0.0f, 0.0f};
    for (int i = 0; i < 400; ++i) {
        ins_predict(&a, &imu, 0.005f);
        ins_predict(&b, &imu, 0.005f);
        if (i % 20 == 0) {
            assert_int_equal(ins_update_dvl(&a, vb, 0.005f * (float)i), INS_REJECTED_DISABLED);
            assert_int_equal(ins_update_depth(&a, 3.0f, 0.005f * (float)i),
                             INS_REJECTED_DISABLED);
            assert_int_equal(ins_update_heading(&a, 0.0f, 0.005f * (float)i),
                             INS_REJECTED_DISABLED);
        }
        ins_tick(&a, 0.005f * (float)i);
    }
    ins_output oa, ob;
    ins_get_output(&a, &oa);
    ins_get_output(&b, &ob);
    assert_memory_equal(oa.eta, ob.eta, sizeof oa.eta);
    assert_memory_equal(oa.vel_ned, ob.vel_ned, sizeof oa.vel_ned);
    assert_true(ins_healthy(&a)); /* sensors arrive: no time-out */
}

/* ---------------------------------------------------------------- consistency */

/* Wilson-Hilferty chi-square quantile for dof k at standard-normal quantile z. */
static double chi2_quantile(double k, double z)
{
    const double a = 2.0 / (9.0 * k);
    const double b = 1.0 - a + z * sqrt(a);
    return k * b * b * b;
}

static void test_ins_nees_within_chi2_band_over_monte_carlo(void **state)
{
    (void)state;
    ins_config c = default_cfg();
    /* Truth follows the filter's own noise model (white noise and bias random walks at the
     * configured densities, turn-on biases drawn from the initial sigmas). */
    nt_traj tr = {NT_HELIX, {0, 0, 5.0}, {0, 0, 0}, 2.0, 40.0, 0.05, 2.0 * DEG, 0, 0};
    enum { SEEDS = 12, NCHK = 10 };
    static nt_sim m;
    double sum_full = 0.0, sum_nav = 0.0;
    int nchk = 0;
    for (int sd = 0; sd < SEEDS; ++sd) {
        nt_sim_init(&m, &tr, &c, 100u + (uint64_t)sd, 1.0, 1.0, true);
        for (int k = 0; k < 3; ++k) {
            m.ss.bg[k] = (double)c.init_sigma_bg_rps * test_rng_normal(&m.ss.rng);
            m.ss.ba[k] = (double)c.init_sigma_ba_mps2 * test_rng_normal(&m.ss.rng);
        }
        for (int ck = 1; ck <= NCHK; ++ck) {
            settle(&m, 10.0 * ck);
            double e[INS_NX];
            float p[INS_NX * INS_NX];
            nt_sim_error(&m, e);
            ins_get_covariance(&m.ins, p);
            const double full = nt_nees(p, e, 0, INS_NX);
            const double nav = nt_nees(p, e, 0, 9);
            assert_true(full >= 0.0);
            sum_full += full;
            sum_nav += nav;
            ++nchk;
        }
    }
    /* Average NEES over seeds x checkpoints; band: chi2 of SEEDS * n dof / SEEDS (the seeds
     * are independent; checkpoints of one run are correlated, so the band of the seeds alone,
     * 99 %, is used). */
    const double anees = sum_full / nchk, anav = sum_nav / nchk;
    const double lo = chi2_quantile(SEEDS * 15.0, -2.576) / SEEDS;
    const double hi = chi2_quantile(SEEDS * 15.0, 2.576) / SEEDS;
    const double lo9 = chi2_quantile(SEEDS * 9.0, -2.576) / SEEDS;
    const double hi9 = chi2_quantile(SEEDS * 9.0, 2.576) / SEEDS;
    print_message("NEES: full %.2f (band %.2f..%.2f), att+vel+pos %.2f (band %.2f..%.2f)\n",
                  anees, lo, hi, anav, lo9, hi9);
    assert_true(anees > lo && anees < hi);
    assert_true(anav > lo9 && anav < hi9);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ins_default_config_validates_and_params_are_named),
        cmocka_unit_test(test_ins_init_rejects_bad_config_and_null),
        cmocka_unit_test(test_ins_strapdown_static_level_is_stationary),
        cmocka_unit_test(test_ins_transition_matrix_matches_finite_difference),
        cmocka_unit_test(test_ins_predict_covariance_is_f_p_ft_plus_q),
        cmocka_unit_test(test_ins_measurement_jacobians_match_finite_difference),
        cmocka_unit_test(test_ins_align_static_levels_and_takes_heading),
        cmocka_unit_test(test_ins_static_estimates_gyro_biases_and_vertical_accel_bias),
        cmocka_unit_test(test_ins_horizontal_accel_bias_needs_attitude_change),
        cmocka_unit_test(test_ins_aided_beats_dead_reckoning_on_helix),
        cmocka_unit_test(test_ins_dvl_outlier_and_nan_rejected_without_touching_state),
        cmocka_unit_test(test_ins_dvl_outage_30s_coasts_flags_and_recovers),
        cmocka_unit_test(test_ins_diverged_filter_recovers_after_reject_limit),
        cmocka_unit_test(test_ins_tick_flags_each_sensor_timeout_and_clears),
        cmocka_unit_test(test_ins_heading_innovation_wraps_at_pi),
        cmocka_unit_test(test_ins_aiding_off_is_pure_strapdown),
        cmocka_unit_test(test_ins_nees_within_chi2_band_over_monte_carlo),
        cmocka_unit_test(test_ins_one_hour_float32_covariance_stays_spd_and_bounded),
        cmocka_unit_test(test_ins_cov_ceiling_caps_a_partly_exceeded_block),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
