/* Plant rigid body + hydrodynamics: passivity, steady states, restoring, RK4 order, kinematics. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "plant_test_util.h"
#include "test_util.h"

static const double k_zero6[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};

static void random_nu(test_rng *r, double nu[6], double lin, double ang)
{
    for (int i = 0; i < 3; ++i) {
        nu[i] = (double)test_rng_uniform(r, -1.0f, 1.0f) * lin;
        nu[3 + i] = (double)test_rng_uniform(r, -1.0f, 1.0f) * ang;
    }
}

static void test_plant_coriolis_is_skew_symmetric_for_random_velocities(void **state)
{
    rovplant *p = pt_create("kaxan");
    test_rng r = {0x1234567ULL};
    (void)state;
    assert_non_null(p);
    /* CG offsets exercise the off-diagonal blocks of C_RB. */
    assert_int_equal(pt_set(p, "vehicle.rg.x", 0.02), 0);
    assert_int_equal(pt_set(p, "vehicle.rg.z", 0.03), 0);
    assert_int_equal(pt_set(p, "vehicle.inertia.xz", 0.1), 0);
    for (int trial = 0; trial < 200; ++trial) {
        double nu[6], nur[6], c[36], maxabs = 0.0, maxsum = 0.0;
        random_nu(&r, nu, 2.0, 1.0);
        random_nu(&r, nur, 2.0, 1.0);
        for (int k = 3; k < 6; ++k) {
            nur[k] = nu[k]; /* irrotational current */
        }
        rovplant_get_coriolis(p, nu, nur, c);
        for (int i = 0; i < 6; ++i) {
            for (int j = 0; j < 6; ++j) {
                maxabs = fmax(maxabs, fabs(c[i * 6 + j]));
                maxsum = fmax(maxsum, fabs(c[i * 6 + j] + c[j * 6 + i]));
            }
        }
        assert_true(maxabs > 1.0); /* not trivially zero */
        assert_true(maxsum < 1e-12 * maxabs);
    }
    rovplant_destroy(p);
}

static void test_plant_mass_matrix_symmetric_and_matches_kaxan(void **state)
{
    rovplant *p = pt_create("kaxan");
    double m[36];
    (void)state;
    assert_non_null(p);
    assert_int_equal(pt_set(p, "vehicle.rg.y", 0.01), 0);
    rovplant_get_mass_matrix(p, m);
    for (int i = 0; i < 6; ++i) {
        for (int j = 0; j < 6; ++j) {
            assert_true(fabs(m[i * 6 + j] - m[j * 6 + i]) < 1e-12);
        }
    }
    assert_true(fabs(m[0] - (98.5 + 29.0)) < 1e-12);
    assert_true(fabs(m[2 * 6 + 2] - (98.5 + 90.0)) < 1e-12);
    assert_true(fabs(m[5 * 6 + 5] - (2.32 + 3.3)) < 1e-12);
    /* -m S(r_G) block, (X, r) entry = -m y_G (Fossen 2011 Eq. 3.44). */
    assert_true(fabs(m[0 * 6 + 5] + 98.5 * 0.01) < 1e-12);
    rovplant_destroy(p);
}

/* The derivative of the model equals M^-1 (tau - C nu - D nu - g) with C from the matrix form. */
static void test_plant_dynamics_match_matrix_form(void **state)
{
    rovplant *p = pt_create("kaxan");
    test_rng r = {99u};
    double nu[6], nudot[6], m[36], c[36];
    static const double eta0[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    (void)state;
    assert_non_null(p);
    assert_int_equal(pt_set(p, "vehicle.rg.x", 0.02), 0);
    assert_int_equal(pt_set(p, "vehicle.rb.z", 0.0), 0); /* g(eta) = 0 with rb = rg... */
    assert_int_equal(pt_set(p, "vehicle.rb.x", 0.02), 0);
    assert_int_equal(pt_set(p, "vehicle.damping_quad.y", 50.0), 0);
    rovplant_reset(p, eta0, 1u);
    random_nu(&r, nu, 1.0, 0.5);
    assert_int_equal(rovplant_set_nu(p, nu), 0);
    rovplant_get_nu_dot(p, nudot);
    rovplant_get_mass_matrix(p, m);
    rovplant_get_coriolis(p, nu, nu, c);
    {
        static const double dl[6] = {72.0, 77.0, 95.0, 40.0, 30.0, 30.0};
        for (int i = 0; i < 6; ++i) {
            double s = 0.0, cn = 0.0;
            for (int j = 0; j < 6; ++j) {
                s += m[i * 6 + j] * nudot[j];
                cn += c[i * 6 + j] * nu[j];
            }
            const double lhs = s + cn + dl[i] * nu[i] + ((i == 1) ? 50.0 * fabs(nu[1]) * nu[1] : 0.0);
            assert_true(fabs(lhs) < 1e-9);
        }
    }
    rovplant_destroy(p);
}

static void test_plant_passive_kinetic_energy_never_increases(void **state)
{
    rovplant *p = pt_create("kaxan");
    test_rng r = {4242u};
    double nu[6];
    (void)state;
    assert_non_null(p);
    /* No restoring moment: r_B = r_G and W = B, so kinetic energy alone is the storage. */
    assert_int_equal(pt_set(p, "vehicle.rb.z", 0.0), 0);
    for (int trial = 0; trial < 3; ++trial) {
        rovplant_reset(p, NULL, 0u);
        random_nu(&r, nu, 1.0, 1.0);
        assert_int_equal(rovplant_set_nu(p, nu), 0);
        const double e0 = pt_kinetic_energy(p);
        double prev = e0;
        assert_true(e0 > 1.0);
        for (int k = 0; k < 60000; ++k) {
            double e;
            rovplant_step_force(p, k_zero6, 1e-3);
            e = pt_kinetic_energy(p);
            assert_true(e <= prev * (1.0 + 1e-12) + 1e-300);
            prev = e;
        }
        assert_true(prev < 1e-8 * e0);
    }
    rovplant_destroy(p);
}

/* Without damping (and without restoring) kinetic energy is conserved: C does no work. */
static void test_plant_undamped_kinetic_energy_is_conserved(void **state)
{
    static const char *const names[12] = {
        "vehicle.damping_lin.x",      "vehicle.damping_lin.y",     "vehicle.damping_lin.z",
        "vehicle.damping_lin.phi",    "vehicle.damping_lin.theta", "vehicle.damping_lin.psi",
        "vehicle.damping_quad.x",     "vehicle.damping_quad.y",    "vehicle.damping_quad.z",
        "vehicle.damping_quad.phi",   "vehicle.damping_quad.theta", "vehicle.damping_quad.psi"};
    rovplant *p = pt_create("kaxan");
    test_rng r = {31337u};
    double nu[6];
    (void)state;
    assert_non_null(p);
    for (int i = 0; i < 12; ++i) {
        assert_int_equal(pt_set(p, names[i], 0.0), 0);
    }
    assert_int_equal(pt_set(p, "vehicle.rb.z", 0.0), 0);
    assert_int_equal(pt_set(p, "vehicle.rg.x", 0.02), 0);
    assert_int_equal(pt_set(p, "vehicle.rb.x", 0.02), 0);
    random_nu(&r, nu, 1.0, 1.0);
    assert_int_equal(rovplant_set_nu(p, nu), 0);
    {
        const double e0 = pt_kinetic_energy(p);
        double nu1[6], change = 0.0;
        pt_step_force_n(p, k_zero6, 1e-3, 10000);
        rovplant_get_nu(p, nu1);
        for (int i = 0; i < 6; ++i) {
            change += fabs(nu1[i] - nu[i]);
        }
        assert_true(change > 0.1); /* the motion did change (C acts) */
        assert_true(fabs(pt_kinetic_energy(p) - e0) < 1e-8 * e0);
    }
    rovplant_destroy(p);
}

/* With restoring, kinetic + potential energy never increases. */
static void test_plant_passive_total_energy_with_restoring(void **state)
{
    rovplant *p = pt_create("kaxan");
    test_rng r = {777u};
    static const double eta0[6] = {0.0, 0.0, 0.0, 0.3, -0.2, 1.0};
    const double w = 98.5 * 9.81;
    double nu[6], prev = 1e300;
    (void)state;
    assert_non_null(p);
    rovplant_reset(p, eta0, 0u);
    random_nu(&r, nu, 0.5, 0.5);
    assert_int_equal(rovplant_set_nu(p, nu), 0);
    for (int k = 0; k < 30000; ++k) {
        double eta[6], e;
        rovplant_get_eta(p, eta);
        /* U = W (R (r_B - r_G))_z with W = B, r_B - r_G = [0 0 -0.1]. */
        e = pt_kinetic_energy(p) + w * (-0.1) * cos(eta[3]) * cos(eta[4]);
        assert_true(e <= prev + 1e-9);
        prev = e;
        rovplant_step_force(p, k_zero6, 1e-3);
    }
    {
        double eta[6];
        rovplant_get_eta(p, eta);
        assert_true(fabs(eta[3]) < 1e-6 && fabs(eta[4]) < 1e-6);
        assert_true(pt_kinetic_energy(p) < 1e-10);
    }
    rovplant_destroy(p);
}

static void test_plant_constant_force_gives_linear_damping_velocity(void **state)
{
    /* One DOF at a time from rest: X, Z, N; the damping balance tau_i = d_i nu_i. */
    static const int dof[3] = {0, 2, 5};
    static const double force[3] = {50.0, 40.0, 6.0};
    static const double dl[3] = {72.0, 95.0, 30.0};
    (void)state;
    for (int c = 0; c < 3; ++c) {
        rovplant *p = pt_create("kaxan");
        double tau[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0}, nu[6];
        assert_non_null(p);
        tau[dof[c]] = force[c];
        pt_step_force_n(p, tau, 1e-3, 60000);
        rovplant_get_nu(p, nu);
        for (int k = 0; k < 6; ++k) {
            const double expect = (k == dof[c]) ? force[c] / dl[c] : 0.0;
            assert_true(fabs(nu[k] - expect) < 1e-7);
        }
        rovplant_destroy(p);
    }
}

static void test_plant_constant_force_gives_quadratic_damping_velocity(void **state)
{
    rovplant *p = pt_create("kaxan");
    static const double tau[6] = {80.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    const double dl = 72.0, dq = 120.0;
    const double u = (-dl + sqrt(dl * dl + 4.0 * dq * 80.0)) / (2.0 * dq);
    double nu[6];
    (void)state;
    assert_non_null(p);
    assert_int_equal(pt_set(p, "vehicle.damping_quad.x", dq), 0);
    pt_step_force_n(p, tau, 1e-3, 40000);
    rovplant_get_nu(p, nu);
    assert_true(fabs(nu[0] - u) < 1e-7);
    /* Reverse direction: |u| u is odd. */
    {
        static const double neg[6] = {-80.0, 0.0, 0.0, 0.0, 0.0, 0.0};
        pt_step_force_n(p, neg, 1e-3, 40000);
        rovplant_get_nu(p, nu);
        assert_true(fabs(nu[0] + u) < 1e-7);
    }
    rovplant_destroy(p);
}

static void test_plant_free_surge_decay_time_constant(void **state)
{
    rovplant *p = pt_create("kaxan");
    static const double nu0[6] = {1.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    const double tau_expect = (98.5 + 29.0) / 72.0;
    double prev_u = 1.0, t_cross = -1.0;
    (void)state;
    assert_non_null(p);
    assert_int_equal(rovplant_set_nu(p, nu0), 0);
    for (int k = 0; k < 5000 && t_cross < 0.0; ++k) {
        double nu[6];
        rovplant_step_force(p, k_zero6, 1e-3);
        rovplant_get_nu(p, nu);
        if (nu[0] <= exp(-1.0)) {
            /* linear interpolation of the crossing */
            const double t1 = rovplant_time(p);
            t_cross = t1 - 1e-3 * (exp(-1.0) - nu[0]) / (prev_u - nu[0]);
        }
        prev_u = nu[0];
    }
    assert_true(t_cross > 0.0);
    assert_true(fabs(t_cross - tau_expect) < 1e-4 * tau_expect);
    rovplant_destroy(p);
}

/* Period of the first n upward zero crossings of eta[idx]. */
static double oscillation_period(rovplant *p, int idx, double dt, long steps, double *first_rate)
{
    double prev, t_first = -1.0, t_last = -1.0;
    int crossings = 0;
    double eta[6], nu[6];
    rovplant_get_eta(p, eta);
    prev = eta[idx];
    for (long k = 0; k < steps; ++k) {
        rovplant_step_force(p, k_zero6, dt);
        rovplant_get_eta(p, eta);
        if (k == 0) {
            rovplant_get_nu(p, nu);
            *first_rate = nu[idx];
        }
        if (prev < 0.0 && eta[idx] >= 0.0) {
            const double t = rovplant_time(p) - dt * eta[idx] / (eta[idx] - prev);
            if (t_first < 0.0) {
                t_first = t;
            } else {
                t_last = t;
                ++crossings;
            }
        }
        prev = eta[idx];
    }
    return (crossings > 0) ? (t_last - t_first) / crossings : -1.0;
}

static void test_plant_tilted_vehicle_oscillates_with_small_angle_period(void **state)
{
    static const char *const dofs[6] = {"vehicle.damping_lin.x",     "vehicle.damping_lin.y",
                                        "vehicle.damping_lin.z",     "vehicle.damping_lin.phi",
                                        "vehicle.damping_lin.theta", "vehicle.damping_lin.psi"};
    const double wbg = 98.5 * 9.81 * 0.10;
    (void)state;
    for (int axis = 0; axis < 2; ++axis) {
        rovplant *p = pt_create("kaxan");
        double eta0[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
        double rate0 = 0.0, period, expect;
        assert_non_null(p);
        for (int i = 0; i < 6; ++i) {
            assert_int_equal(pt_set(p, dofs[i], 0.0), 0);
        }
        eta0[3 + axis] = 3.0 * PT_PI / 180.0;
        rovplant_reset(p, eta0, 0u);
        period = oscillation_period(p, 3 + axis, 1e-3, 20000, &rate0);
        expect = (axis == 0) ? 2.0 * PT_PI * sqrt((1.32 + 5.2) / wbg)
                             : 2.0 * PT_PI * sqrt((2.08 + 7.2) / wbg);
        assert_true(rate0 < 0.0); /* restoring: positive tilt accelerates back */
        assert_true(fabs(period - expect) < 2e-3 * expect);
        rovplant_destroy(p);
    }
}

static void test_plant_tilted_vehicle_returns_upright(void **state)
{
    rovplant *p = pt_create("kaxan");
    static const double eta0[6] = {0.0, 0.0, 0.0, -0.4, 0.3, 0.0};
    double eta[6];
    (void)state;
    assert_non_null(p);
    rovplant_reset(p, eta0, 0u);
    pt_step_force_n(p, k_zero6, 1e-3, 20000);
    rovplant_get_eta(p, eta);
    assert_true(fabs(eta[3]) < 1e-5);
    assert_true(fabs(eta[4]) < 1e-5);
    rovplant_destroy(p);
}

static void run_manoeuvre(double dt, double out[12])
{
    rovplant *p = pt_create("kaxan");
    static const double eta0[6] = {1.0, -2.0, 3.0, 0.1, -0.05, 0.3};
    static const double nu0[6] = {0.5, 0.2, -0.1, 0.3, -0.2, 0.4};
    static const double tau[6] = {30.0, -10.0, 15.0, 2.0, 1.0, 5.0};
    const long n = (long)floor(4.0 / dt + 0.5);
    assert_non_null(p);
    assert_int_equal(pt_set(p, "vehicle.damping_quad.x", 40.0), 0); /* u stays > 0 */
    assert_int_equal(pt_set(p, "current.profile", 2.0), 0);
    assert_int_equal(pt_set(p, "current.seg_count", 1.0), 0);
    assert_int_equal(pt_set(p, "current.seg.1.vn_mps", 0.2), 0);
    assert_int_equal(pt_set(p, "current.seg.1.ve_mps", 0.1), 0);
    rovplant_reset(p, eta0, 0u);
    assert_int_equal(rovplant_set_nu(p, nu0), 0);
    pt_step_force_n(p, tau, dt, n);
    rovplant_get_eta(p, out);
    rovplant_get_nu(p, &out[6]);
    rovplant_destroy(p);
}

static double err12(const double a[12], const double b[12])
{
    double s = 0.0;
    for (int i = 0; i < 12; ++i) {
        s += (a[i] - b[i]) * (a[i] - b[i]);
    }
    return sqrt(s);
}

static void test_plant_rk4_halving_dt_cuts_error_16x(void **state)
{
    double ref[12], e1[12], e2[12], ratio;
    (void)state;
    run_manoeuvre(0.00125, ref);
    run_manoeuvre(0.04, e1);
    run_manoeuvre(0.02, e2);
    ratio = err12(e1, ref) / err12(e2, ref);
    print_message("RK4 error %.3e -> %.3e, ratio %.2f\n", err12(e1, ref), err12(e2, ref), ratio);
    assert_true(err12(e2, ref) > 1e-12); /* above round-off */
    assert_true(ratio > 13.0 && ratio < 19.5);
}

static void test_plant_pure_yaw_rate_turns_velocity_in_ned(void **state)
{
    rovplant *p = pt_create("kaxan");
    static const double nu0[6] = {0.5, 0.0, 0.0, 0.0, 0.0, 0.2};
    double c[36], tau[6], eta[6], nu[6];
    const double u = 0.5, r = 0.2;
    static const double dl[6] = {72.0, 77.0, 95.0, 40.0, 30.0, 30.0};
    (void)state;
    assert_non_null(p);
    assert_int_equal(rovplant_set_nu(p, nu0), 0);
    /* The force that holds a steady turn: tau = C(nu) nu + D nu (upright, g = 0). */
    rovplant_get_coriolis(p, nu0, nu0, c);
    for (int i = 0; i < 6; ++i) {
        tau[i] = dl[i] * nu0[i];
        for (int j = 0; j < 6; ++j) {
            tau[i] += c[i * 6 + j] * nu0[j];
        }
    }
    assert_true(fabs(tau[1] - (98.5 + 29.0) * u * r) < 1e-9); /* centripetal sway force */
    for (int k = 0; k < 10000; ++k) {
        const double t_prev = rovplant_time(p);
        double e0[6];
        rovplant_get_eta(p, e0);
        rovplant_step_force(p, tau, 1e-3);
        if (k % 1000 == 999) {
            /* NED velocity by finite difference equals R(psi) [u 0 0]. */
            const double t = rovplant_time(p);
            const double psi = r * 0.5 * (t + t_prev);
            rovplant_get_eta(p, eta);
            assert_true(fabs((eta[0] - e0[0]) / 1e-3 - u * cos(psi)) < 1e-6);
            assert_true(fabs((eta[1] - e0[1]) / 1e-3 - u * sin(psi)) < 1e-6);
        }
    }
    rovplant_get_eta(p, eta);
    rovplant_get_nu(p, nu);
    {
        const double t = rovplant_time(p), psi = r * t;
        assert_true(fabs(eta[5] - psi) < 1e-9);
        assert_true(fabs(eta[0] - (u / r) * sin(psi)) < 1e-8);
        assert_true(fabs(eta[1] - (u / r) * (1.0 - cos(psi))) < 1e-8);
        assert_true(fabs(eta[2]) < 1e-12);
        for (int i = 0; i < 6; ++i) {
            assert_true(fabs(nu[i] - nu0[i]) < 1e-9);
        }
    }
    rovplant_destroy(p);
}

static void test_plant_pitch_through_90_deg_stays_finite(void **state)
{
    rovplant *p = pt_create("kaxan");
    static const double nu0[6] = {0.0, 0.0, 0.0, 0.0, 0.5, 0.0};
    const double qr = 0.5;
    (void)state;
    assert_non_null(p);
    /* Free rotation about y: no restoring, no damping, no torque (principal axis). */
    assert_int_equal(pt_set(p, "vehicle.rb.z", 0.0), 0);
    assert_int_equal(pt_set(p, "vehicle.damping_lin.theta", 0.0), 0);
    assert_int_equal(rovplant_set_nu(p, nu0), 0);
    for (int k = 0; k < 5000; ++k) {
        double eta[6], q[4];
        rovplant_step_force(p, k_zero6, 1e-3);
        rovplant_get_eta(p, eta);
        rovplant_get_quat(p, q);
        const double a = qr * rovplant_time(p);
        for (int i = 0; i < 6; ++i) {
            assert_true(isfinite(eta[i]));
        }
        assert_true(fabs(q[0] - cos(0.5 * a)) < 1e-9 && fabs(q[2] - sin(0.5 * a)) < 1e-9);
        if (a < 0.5 * PT_PI - 0.01) {
            assert_true(fabs(eta[4] - a) < 1e-8);
        } else if (a > 0.5 * PT_PI + 0.01) {
            /* Past the vertical: the same attitude reads theta = pi - a, phi = psi = pi. */
            assert_true(fabs(eta[4] - (PT_PI - a)) < 1e-8);
            assert_true(fabs(fabs(eta[3]) - PT_PI) < 1e-8);
            assert_true(fabs(fabs(eta[5]) - PT_PI) < 1e-8);
        }
    }
    {
        static const double vertical[6] = {0.0, 0.0, 0.0, 0.2, 0.5 * PT_PI, 0.7};
        double eta[6];
        rovplant_reset(p, vertical, 0u);
        rovplant_get_eta(p, eta);
        assert_true(fabs(eta[4] - 0.5 * PT_PI) < 1e-6);
        /* At gimbal lock only psi - phi is defined (theta = +90 deg). */
        assert_true(fabs((eta[5] - eta[3]) - 0.5) < 1e-6);
    }
    rovplant_destroy(p);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_plant_coriolis_is_skew_symmetric_for_random_velocities),
        cmocka_unit_test(test_plant_mass_matrix_symmetric_and_matches_kaxan),
        cmocka_unit_test(test_plant_dynamics_match_matrix_form),
        cmocka_unit_test(test_plant_passive_kinetic_energy_never_increases),
        cmocka_unit_test(test_plant_undamped_kinetic_energy_is_conserved),
        cmocka_unit_test(test_plant_passive_total_energy_with_restoring),
        cmocka_unit_test(test_plant_constant_force_gives_linear_damping_velocity),
        cmocka_unit_test(test_plant_constant_force_gives_quadratic_damping_velocity),
        cmocka_unit_test(test_plant_free_surge_decay_time_constant),
        cmocka_unit_test(test_plant_tilted_vehicle_oscillates_with_small_angle_period),
        cmocka_unit_test(test_plant_tilted_vehicle_returns_upright),
        cmocka_unit_test(test_plant_rk4_halving_dt_cuts_error_16x),
        cmocka_unit_test(test_plant_pure_yaw_rate_turns_velocity_in_ned),
        cmocka_unit_test(test_plant_pitch_through_90_deg_stays_finite),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
