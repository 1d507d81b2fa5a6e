/* The RK4 step's first stage taken from the IMU sample's derivative (plant_internal.h,
 * stage1): a plant whose IMU samples every fifth step (and so hands its derivative to the next
 * step) must follow, bit for bit, the same plant with the IMU off (every stage computed),
 * under voltages that change every step, across a change of nu and of a parameter between two
 * steps, for the dc_motor (kaxan) and the ESC (bluerov2) actuator. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "plant_test_util.h"

#define NSTEP 3000

/* A voltage pattern that changes every step (so a first stage reused with the previous
 * step's voltages would show in the actuator states). */
static void volts_at(long k, size_t n, double *v)
{
    for (size_t i = 0; i < n; ++i) {
        v[i] = 8.0 * sin(0.013 * (double)k + 0.7 * (double)i) + ((k % 7 == 0) ? 3.0 : -1.0);
    }
}

/* The whole observable state, compared byte for byte. */
static void assert_same_state(const rovplant *a, const rovplant *b, long k)
{
    double qa[4], qb[4], na[6], nb[6], ea[6], eb[6];
    double wa[ROVPLANT_MAX_THRUSTERS], wb[ROVPLANT_MAX_THRUSTERS];
    const size_t n = rovplant_thruster_count(a);
    rovplant_get_quat(a, qa);
    rovplant_get_quat(b, qb);
    rovplant_get_nu(a, na);
    rovplant_get_nu(b, nb);
    rovplant_get_eta(a, ea);
    rovplant_get_eta(b, eb);
    assert_int_equal(rovplant_get_thruster_speed(a, wa, ROVPLANT_MAX_THRUSTERS), n);
    assert_int_equal(rovplant_get_thruster_speed(b, wb, ROVPLANT_MAX_THRUSTERS), n);
    if (memcmp(qa, qb, sizeof qa) != 0 || memcmp(na, nb, sizeof na) != 0 ||
        memcmp(ea, eb, sizeof ea) != 0 || memcmp(wa, wb, n * sizeof wa[0]) != 0) {
        fail_msg("states differ after step %ld", k);
    }
}

/* Steps the pair; at step k_nu sets nu, at step k_par changes the added mass in surge (both
 * right after an IMU sample of plant a, i.e. with a first stage handed over). */
static void run_pair(const char *vehicle, long k_nu, long k_par)
{
    rovplant *a = pt_create(vehicle);
    rovplant *b = pt_create(vehicle);
    double v[ROVPLANT_MAX_THRUSTERS];
    const double eta0[6] = {1.0, -2.0, 3.0, 0.05, -0.03, 0.4};
    const double nu1[6] = {0.3, -0.1, 0.05, 0.02, -0.01, 0.1};
    long imu_samples = 0;
    assert_non_null(a);
    assert_non_null(b);
    assert_int_equal(pt_set(b, "sensor.imu.rate_hz", 0.0), 0);
    rovplant_reset(a, eta0, 5u);
    rovplant_reset(b, eta0, 5u);
    const size_t n = rovplant_thruster_count(a);
    for (long k = 0; k < NSTEP; ++k) {
        volts_at(k, n, v);
        assert_int_equal(rovplant_step_volts(a, v, n, 1e-3), 0);
        assert_int_equal(rovplant_step_volts(b, v, n, 1e-3), 0);
        if (rovplant_poll_sensors(a, NULL) & ROVPLANT_SENS_IMU) {
            ++imu_samples;
        }
        assert_int_equal(rovplant_poll_sensors(b, NULL) & ROVPLANT_SENS_IMU, 0u);
        if (k == k_nu) {
            assert_int_equal(rovplant_set_nu(a, nu1), 0);
            assert_int_equal(rovplant_set_nu(b, nu1), 0);
        }
        if (k == k_par) {
            assert_int_equal(pt_set(a, "vehicle.added_mass.x", 9.5), 0);
            assert_int_equal(pt_set(b, "vehicle.added_mass.x", 9.5), 0);
        }
        assert_same_state(a, b, k);
    }
    /* 200 Hz at 1 kHz steps: plant a handed a first stage over on every fifth step. */
    assert_int_equal(imu_samples, NSTEP / 5);
    rovplant_destroy(a);
    rovplant_destroy(b);
}

static void test_plant_stage_reuse_is_exact_dc_motor(void **state)
{
    (void)state;
    /* Step 1004 ends at t = 1.005 s, just after the IMU's 201st sample (t = 1.005 s). */
    run_pair("kaxan", 1004, 2004);
}

static void test_plant_stage_reuse_is_exact_esc(void **state)
{
    (void)state;
    run_pair("bluerov2", 1004, 2004);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_plant_stage_reuse_is_exact_dc_motor),
        cmocka_unit_test(test_plant_stage_reuse_is_exact_esc),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
