/*
 * Internal to librovplant: the configuration, the instance and the helpers shared by its
 * translation units (rovplant.c: lifecycle; plant_params.c: the parameter table and the
 * vehicles' defaults; plant_dynamics.c: the model, the integrator and the state getters;
 * plant_sensors.c: the sensors and their noise). Not installed; the contract is rovplant.h.
 *
 * State vector x (13 + ROVPLANT_MAX_THRUSTERS): [0..2] position NED, [3..6] attitude quaternion
 * [w x y z] body -> NED, [7..12] nu (body velocity over ground), [13 + i] the actuator state of
 * thruster i (motor speed in V_tach for dc_motor, lagged thrust in N for esc); the slots past the
 * vehicle's thruster count stay zero.
 */
#ifndef ROVPLANT_INTERNAL_H
#define ROVPLANT_INTERNAL_H

#include "rovplant.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#define NTHR ROVPLANT_MAX_THRUSTERS /* slots; the vehicle uses cfg.n_thr of them */
#define NSEG 8
#define NWIN 4
#define NESC 16 /* points per branch of the ESC's tabulated curve */
#define NX (13 + NTHR)
#define KIND_DC_MOTOR 0
#define KIND_ESC 1
#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

/* The model's hot functions (plant_deriv() and the RK4 step) are built twice by GCC on x86-64
 * Linux, for the baseline (SSE2) and for AVX2, and the loader runs the one the CPU supports
 * (target_clones on the definitions: an ifunc resolved once at start-up; a declaration without
 * it, as callers in other files see it, calls that ifunc). Both do the same IEEE 754 double
 * operations in the same order, so they give the same bits: AVX2 brings three-operand and
 * wider vector forms of the same adds, multiplies, divides and square roots, but no fused
 * multiply-add (FMA is a separate extension, not enabled, so nothing can be contracted). The
 * AVX2 build takes about a quarter fewer instructions (docs/performance.md). Elsewhere, or
 * with -DROVPLANT_NO_CLONES, there is one baseline build. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__) &&     \
    !defined(ROVPLANT_NO_CLONES)
#define PLANT_HOT __attribute__((target_clones("avx2", "default")))
#else
#define PLANT_HOT
#endif

/* ------------------------------------------------------------------------------------------ */
/* Configuration: every field is a named parameter (the table is in plant_params.c).          */

typedef struct {
    double eff;
    double pos[3];
    double dir[3];
} thr_cfg;

typedef struct {
    double t_s;
    double v[3];
} seg_cfg;

typedef struct {
    double t0, t1;
} win_cfg;

typedef struct {
    /* vehicle */
    double mass, g, buoy;
    double inertia[6]; /* xx yy zz xy xz yz (products with Fossen's sign convention) */
    double rg[3], rb[3];
    double added[6], dlin[6], dquad[6];
    /* thrusters: n_thr of the vehicle (fixed at creation, not a parameter), the actuator kind */
    unsigned n_thr;
    double kind;
    double km, tau_s, kt, dz_pos, dz_neg, vmax; /* dead zone [-dz_neg, dz_pos], both >= 0 */
    /* esc: esc_n points of command (normalised, increasing from the dead-band edge) and thrust
     * magnitude (N) forward and reverse; below esc_cmd[0] the thrust is zero (dead band). */
    double esc_n, esc_cmd[NESC], esc_fwd[NESC], esc_rev[NESC];
    thr_cfg thr[NTHR];
    /* current */
    double profile, va, alpha_deg, beta_deg, seg_count, t0;
    seg_cfg seg[NSEG];
    /* sensors */
    double imu_rate, imu_ideal, gyro_nd, gyro_rw, gyro_b0, acc_nd, acc_rw, acc_b0, imu_pos[3];
    double dvl_rate, dvl_ideal, dvl_noise, dvl_bias, dvl_vmax, dvl_pdrop, dvl_droplen;
    win_cfg dvl_win[NWIN];
    double depth_rate, depth_ideal, depth_noise, depth_quant;
    double hdg_rate, hdg_ideal, hdg_noise_deg;
    /* sim */
    double dt;
} plant_cfg;

/* ------------------------------------------------------------------------------------------ */
/* Instance.                                                                                   */

typedef enum { IN_VOLTS, IN_SPEEDS, IN_FORCE } input_mode;

typedef struct {
    input_mode mode;
    double u[NTHR > 6 ? NTHR : 6]; /* effective motor voltages (ve) / ESC thrust, speeds, or tau */
} plant_input;

typedef struct {
    uint64_t s[4];
} prng;

enum { S_IMU, S_DVL, S_DEPTH, S_HDG, S_COUNT };

/* Constants of plant_deriv() made from the configuration by plant_update_derived(), so that a
 * derivative evaluation (four per RK4 step) does not redo them. Each is the very double the
 * model's expression gives: C evaluates a * b * c as (a * b) * c, so a precomputed a * b leaves
 * the product unchanged, and the transposed tables hold the same numbers in another order. */
typedef struct {
    double minv_t[36];     /* M^-1 column-major: column j of M^-1 at [6 j .. 6 j + 5] */
    double bcol[NTHR][6];  /* B column-major: thruster i's column [d_i; r_i x d_i] */
    double thr_coef[NTHR]; /* thrust per actuator state: eff (esc), eff * KT (dc_motor, Eq. 15) */
    double act_gain;       /* actuator target per effective input: 1 (esc), Km (dc_motor) */
    double mg;             /* mass * g */
    double vc_eq41[3];     /* Eq. 41's current from 50 to 100 s (cos/sin of constant angles) */
    double rate[S_COUNT];  /* the sensors' rates, Hz */
    int esc;               /* cfg.kind > 0.5 */
    int profile;           /* the current: 0 none, 1 Eq. 41, 2 segments (cfg.profile) */
} plant_derived;

struct rovplant {
    plant_cfg cfg;
    plant_derived d; /* derived from cfg (plant_update_derived) */
    /* state */
    double x[NX];
    double t;
    double thrust[NTHR];
    plant_input last_in;
    /* The first 13 derivatives at (t, x) under a voltage input, as the IMU sample computed them
     * (sample_imu): they do not depend on the voltages (the thrust is the actuator state's),
     * so the next RK4 step starts from them. Valid while stage1_ok, which every change of the
     * state, the time or the configuration clears. */
    double stage1[13];
    int stage1_ok;
    /* sensors */
    prng rng[S_COUNT];
    uint64_t next_n[S_COUNT];
    double next_d[S_COUNT]; /* (double)next_n: the due test without a conversion */
    double gyro_bias[3], acc_bias[3], dvl_bias[3];
    double dvl_drop_until;
    unsigned pending;
    rovplant_sensors latest;
};

/* ------------------------------------------------------------------------------------------ */
/* Small vector helpers.                                                                       */

static inline void cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* Rotation body -> NED from a (not necessarily unit) quaternion. */
static inline void quat_to_r(const double q[4], double r[9])
{
    const double n = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    const double s = (n > 0.0) ? 2.0 / n : 0.0;
    const double w = q[0], x = q[1], y = q[2], z = q[3];
    r[0] = 1.0 - s * (y * y + z * z);
    r[1] = s * (x * y - w * z);
    r[2] = s * (x * z + w * y);
    r[3] = s * (x * y + w * z);
    r[4] = 1.0 - s * (x * x + z * z);
    r[5] = s * (y * z - w * x);
    r[6] = s * (x * z - w * y);
    r[7] = s * (y * z + w * x);
    r[8] = 1.0 - s * (x * x + y * y);
}

static inline void euler_to_quat(double phi, double theta, double psi, double q[4])
{
    const double cf = cos(0.5 * phi), sf = sin(0.5 * phi);
    const double ct = cos(0.5 * theta), st = sin(0.5 * theta);
    const double cp = cos(0.5 * psi), sp = sin(0.5 * psi);
    q[0] = cf * ct * cp + sf * st * sp;
    q[1] = sf * ct * cp - cf * st * sp;
    q[2] = cf * st * cp + sf * ct * sp;
    q[3] = cf * ct * sp - sf * st * cp;
}

static inline double wrap_pi(double a)
{
    a = fmod(a + PI, 2.0 * PI);
    if (a <= 0.0) {
        a += 2.0 * PI;
    }
    return a - PI;
}

/* ZYX Euler angles from R; at gimbal lock phi is set to 0 and psi takes the whole rotation. */
static inline void r_to_euler(const double r[9], double e[3])
{
    const double s = r[6];
    if (fabs(s) > 1.0 - 1e-12) {
        e[0] = 0.0;
        e[1] = (s < 0.0) ? 0.5 * PI : -0.5 * PI;
        e[2] = atan2(-r[1], r[4]);
    } else {
        e[0] = atan2(r[7], r[8]);
        e[1] = -asin(s);
        e[2] = atan2(r[3], r[0]);
    }
}

/* ------------------------------------------------------------------------------------------ */
/* Shared between the translation units.                                                       */

/* The vehicles of firmware/vehicles/NAME.ini as plant parameters, generated by the build
 * (tools/gen_vehicle.py -> plant_vehicle_table.c): name, thruster count, "name = value" pairs
 * (two parallel arrays) applied over the common defaults. */
typedef struct {
    const char *name;
    unsigned n_thrusters;
    const char *const *names;
    const double *values;
    size_t n_kv;
} plant_vehicle;

/* plant_vehicle_table.c: the vehicle called name, NULL if none. */
const plant_vehicle *plant_vehicle_find(const char *name);

/* plant_params.c: c = the common defaults + n_thr thrusters + the n assignments names[i] =
 * values[i] (c is cleared first). 0, ROVPLANT_ERR_NAME (a count out of 1..NTHR, an unknown
 * name), ROVPLANT_ERR_VALUE (a value the parameter table refuses). */
int plant_cfg_from_params(plant_cfg *c, unsigned n_thr, const char *const *names,
                          const double *values, size_t n);

/* plant_dynamics.c: the steady-state thrust of the ESC curve at command u (saturated to
 * +/-1), N, signed; 0 in the dead band. */
double plant_esc_thrust(const plant_cfg *c, double u);

/* plant_dynamics.c: M^-1 and B from the configuration; ROVPLANT_ERR_VALUE if M is not
 * positive definite (p is then unchanged). */
int plant_update_derived(rovplant *p);

/* plant_dynamics.c: dx = f(t, x, input), the model's derivative. x holds (at least) the first
 * 13 + n states, n the vehicle's thruster count; dx gets 13 + n rates (its slots past them are
 * left alone). */
void plant_deriv(const rovplant *p, double t, const double *x, const plant_input *in,
                 double dx[NX]);

/* plant_sensors.c: re-seeds the noise streams, draws the turn-on biases, clears the samples. */
void plant_sensors_reset(rovplant *p, uint64_t seed);

/* plant_sensors.c: samples the sensors that came due at the state's time p->t. */
void plant_sample_due(rovplant *p);

#endif /* ROVPLANT_INTERNAL_H */
