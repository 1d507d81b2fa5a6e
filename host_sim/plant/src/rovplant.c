/*
 * rovplant: 6-DOF Fossen truth model with thrusters, ocean current and sensors.
 * The contract is in rovplant.h; the equations and their sources in docs/plant.md.
 *
 * State vector x (17): [0..2] position NED, [3..6] attitude quaternion [w x y z] body -> NED,
 * [7..12] nu (body velocity over ground), [13..16] motor speeds (V_tach).
 * Attitude is integrated as a quaternion so that theta = +/-90 deg is not a singularity of the
 * integrator (ZYX Euler rates are); eta is derived from it on output.
 */
#include "rovplant.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define NTHR 4
#define NSEG 8
#define NWIN 4
#define NX 17
#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

/* ------------------------------------------------------------------------------------------ */
/* Configuration: every field is a named parameter (table below).                              */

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
    /* thrusters */
    double km, tau_s, kt, dz_pos, dz_neg, vmax;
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
/* Parameter table.                                                                            */

#define PF_LO_OPEN 1u /* value must be > lo (else >= lo) */
#define PF_INT 2u     /* value must be an integer */

typedef struct {
    const char *name;
    const char *unit;
    size_t off;
    double lo, hi;
    unsigned flags;
} param_desc;

#define CF(m) offsetof(plant_cfg, m)
#define BIG 1e9
#define P_ANY(n, u, m) {n, u, CF(m), -BIG, BIG, 0u}
#define P_NNEG(n, u, m) {n, u, CF(m), 0.0, BIG, 0u}
#define P_POS(n, u, m) {n, u, CF(m), 0.0, BIG, PF_LO_OPEN}
#define P_RNG(n, u, m, lo, hi) {n, u, CF(m), lo, hi, 0u}
#define P_INT(n, m, lo, hi) {n, "-", CF(m), lo, hi, PF_INT}

/* m is a member designator inside offsetof(): it cannot be parenthesised. */
#define P_DOF6(pre, u, m) \
    P_NNEG(pre ".x", u, m[0]), /* NOLINT(bugprone-macro-parentheses) */ \
    P_NNEG(pre ".y", u, m[1]), /* NOLINT(bugprone-macro-parentheses) */ \
    P_NNEG(pre ".z", u, m[2]), /* NOLINT(bugprone-macro-parentheses) */ \
    P_NNEG(pre ".phi", u, m[3]), /* NOLINT(bugprone-macro-parentheses) */ \
    P_NNEG(pre ".theta", u, m[4]), /* NOLINT(bugprone-macro-parentheses) */ \
    P_NNEG(pre ".psi", u, m[5]) /* NOLINT(bugprone-macro-parentheses) */

#define P_THR(n, i)                                                                            \
    P_RNG("thruster." #n ".efficiency", "-", thr[i].eff, 0.0, 2.0),                           \
        P_RNG("thruster." #n ".x", "m", thr[i].pos[0], -10.0, 10.0),                          \
        P_RNG("thruster." #n ".y", "m", thr[i].pos[1], -10.0, 10.0),                          \
        P_RNG("thruster." #n ".z", "m", thr[i].pos[2], -10.0, 10.0),                          \
        P_RNG("thruster." #n ".dx", "-", thr[i].dir[0], -1.0, 1.0),                           \
        P_RNG("thruster." #n ".dy", "-", thr[i].dir[1], -1.0, 1.0),                           \
        P_RNG("thruster." #n ".dz", "-", thr[i].dir[2], -1.0, 1.0)

#define P_SEG(n, i)                                                                            \
    P_NNEG("current.seg." #n ".t_s", "s", seg[i].t_s),                                        \
        P_RNG("current.seg." #n ".vn_mps", "m/s", seg[i].v[0], -10.0, 10.0),                  \
        P_RNG("current.seg." #n ".ve_mps", "m/s", seg[i].v[1], -10.0, 10.0),                  \
        P_RNG("current.seg." #n ".vd_mps", "m/s", seg[i].v[2], -10.0, 10.0)

#define P_WIN(n, i)                                                                            \
    P_NNEG("sensor.dvl.dropout." #n ".t0_s", "s", dvl_win[i].t0),                             \
        P_NNEG("sensor.dvl.dropout." #n ".t1_s", "s", dvl_win[i].t1)

static const param_desc k_params[] = {
    P_POS("vehicle.mass", "kg", mass),
    P_POS("vehicle.g_mps2", "m/s^2", g),
    P_NNEG("vehicle.buoyancy_n", "N", buoy),
    P_POS("vehicle.inertia.xx", "kg m^2", inertia[0]),
    P_POS("vehicle.inertia.yy", "kg m^2", inertia[1]),
    P_POS("vehicle.inertia.zz", "kg m^2", inertia[2]),
    P_ANY("vehicle.inertia.xy", "kg m^2", inertia[3]),
    P_ANY("vehicle.inertia.xz", "kg m^2", inertia[4]),
    P_ANY("vehicle.inertia.yz", "kg m^2", inertia[5]),
    P_RNG("vehicle.rg.x", "m", rg[0], -10.0, 10.0),
    P_RNG("vehicle.rg.y", "m", rg[1], -10.0, 10.0),
    P_RNG("vehicle.rg.z", "m", rg[2], -10.0, 10.0),
    P_RNG("vehicle.rb.x", "m", rb[0], -10.0, 10.0),
    P_RNG("vehicle.rb.y", "m", rb[1], -10.0, 10.0),
    P_RNG("vehicle.rb.z", "m", rb[2], -10.0, 10.0),
    P_DOF6("vehicle.added_mass", "kg; kg m^2", added),
    P_DOF6("vehicle.damping_lin", "N s/m; N m s/rad", dlin),
    P_DOF6("vehicle.damping_quad", "N s^2/m^2; N m s^2/rad^2", dquad),
    P_POS("thruster.km", "V_tach/V", km),
    P_POS("thruster.tau_s", "s", tau_s),
    P_NNEG("thruster.kt", "N/V_tach^2", kt),
    P_RNG("thruster.deadzone_pos_v", "V", dz_pos, 0.0, 100.0),
    P_RNG("thruster.deadzone_neg_v", "V", dz_neg, -100.0, 0.0),
    P_POS("thruster.vmax", "V", vmax),
    P_THR(1, 0),
    P_THR(2, 1),
    P_THR(3, 2),
    P_THR(4, 3),
    P_INT("current.profile", profile, 0.0, 2.0),
    P_RNG("current.va_mps", "m/s", va, 0.0, 10.0),
    P_RNG("current.alpha_deg", "deg", alpha_deg, -180.0, 180.0),
    P_RNG("current.beta_deg", "deg", beta_deg, -180.0, 180.0),
    P_INT("current.seg_count", seg_count, 0.0, (double)NSEG),
    P_RNG("current.t0_s", "s", t0, 0.0, 1e6),
    P_SEG(1, 0),
    P_SEG(2, 1),
    P_SEG(3, 2),
    P_SEG(4, 3),
    P_SEG(5, 4),
    P_SEG(6, 5),
    P_SEG(7, 6),
    P_SEG(8, 7),
    P_RNG("sensor.imu.rate_hz", "Hz", imu_rate, 0.0, 1e5),
    P_INT("sensor.imu.ideal", imu_ideal, 0.0, 1.0),
    P_NNEG("sensor.imu.gyro_noise_density", "rad/s/sqrt(Hz)", gyro_nd),
    P_NNEG("sensor.imu.gyro_bias_rw", "rad/s^2/sqrt(Hz)", gyro_rw),
    P_NNEG("sensor.imu.gyro_bias0_rps", "rad/s", gyro_b0),
    P_NNEG("sensor.imu.accel_noise_density", "m/s^2/sqrt(Hz)", acc_nd),
    P_NNEG("sensor.imu.accel_bias_rw", "m/s^3/sqrt(Hz)", acc_rw),
    P_NNEG("sensor.imu.accel_bias0_mps2", "m/s^2", acc_b0),
    P_RNG("sensor.imu.x", "m", imu_pos[0], -10.0, 10.0),
    P_RNG("sensor.imu.y", "m", imu_pos[1], -10.0, 10.0),
    P_RNG("sensor.imu.z", "m", imu_pos[2], -10.0, 10.0),
    P_RNG("sensor.dvl.rate_hz", "Hz", dvl_rate, 0.0, 1e5),
    P_INT("sensor.dvl.ideal", dvl_ideal, 0.0, 1.0),
    P_NNEG("sensor.dvl.noise_mps", "m/s", dvl_noise),
    P_NNEG("sensor.dvl.bias_mps", "m/s", dvl_bias),
    P_POS("sensor.dvl.vmax_mps", "m/s", dvl_vmax),
    P_RNG("sensor.dvl.dropout_prob", "-", dvl_pdrop, 0.0, 1.0),
    P_NNEG("sensor.dvl.dropout_len_s", "s", dvl_droplen),
    P_WIN(1, 0),
    P_WIN(2, 1),
    P_WIN(3, 2),
    P_WIN(4, 3),
    P_RNG("sensor.depth.rate_hz", "Hz", depth_rate, 0.0, 1e5),
    P_INT("sensor.depth.ideal", depth_ideal, 0.0, 1.0),
    P_NNEG("sensor.depth.noise_m", "m", depth_noise),
    P_NNEG("sensor.depth.quant_m", "m", depth_quant),
    P_RNG("sensor.heading.rate_hz", "Hz", hdg_rate, 0.0, 1e5),
    P_INT("sensor.heading.ideal", hdg_ideal, 0.0, 1.0),
    P_NNEG("sensor.heading.noise_deg", "deg", hdg_noise_deg),
    P_RNG("sim.dt_s", "s", dt, 1e-7, 1.0),
};
#define NPARAMS (sizeof k_params / sizeof k_params[0])

/* Names accepted as aliases (not listed by param_info): the brief's singular dropout window. */
static const struct {
    const char *alias;
    const char *name;
} k_alias[] = {
    {"sensor.dvl.dropout.t0_s", "sensor.dvl.dropout.1.t0_s"},
    {"sensor.dvl.dropout.t1_s", "sensor.dvl.dropout.1.t1_s"},
};

/* ------------------------------------------------------------------------------------------ */
/* Instance.                                                                                   */

typedef enum { IN_VOLTS, IN_SPEEDS, IN_FORCE } input_mode;

typedef struct {
    input_mode mode;
    double u[6]; /* effective motor voltages (ve), speeds, or tau */
} plant_input;

typedef struct {
    uint64_t s[4];
} prng;

enum { S_IMU, S_DVL, S_DEPTH, S_HDG, S_COUNT };

struct rovplant {
    plant_cfg cfg;
    /* derived */
    double minv[36];
    double bmat[24];
    /* state */
    double x[NX];
    double t;
    double thrust[NTHR];
    plant_input last_in;
    /* sensors */
    prng rng[S_COUNT];
    uint64_t next_n[S_COUNT];
    double gyro_bias[3], acc_bias[3], dvl_bias[3];
    double dvl_drop_until;
    unsigned pending;
    rovplant_sensors latest;
};

/* ------------------------------------------------------------------------------------------ */
/* Small vector helpers.                                                                       */

static void cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* Rotation body -> NED from a (not necessarily unit) quaternion. */
static void quat_to_r(const double q[4], double r[9])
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

static void euler_to_quat(double phi, double theta, double psi, double q[4])
{
    const double cf = cos(0.5 * phi), sf = sin(0.5 * phi);
    const double ct = cos(0.5 * theta), st = sin(0.5 * theta);
    const double cp = cos(0.5 * psi), sp = sin(0.5 * psi);
    q[0] = cf * ct * cp + sf * st * sp;
    q[1] = sf * ct * cp - cf * st * sp;
    q[2] = cf * st * cp + sf * ct * sp;
    q[3] = cf * ct * sp - sf * st * cp;
}

static double wrap_pi(double a)
{
    a = fmod(a + PI, 2.0 * PI);
    if (a <= 0.0) {
        a += 2.0 * PI;
    }
    return a - PI;
}

/* ZYX Euler angles from R; at gimbal lock phi is set to 0 and psi takes the whole rotation. */
static void r_to_euler(const double r[9], double e[3])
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
/* PRNG: xoshiro256** seeded by splitmix64; normals by Box-Muller.                             */

static uint64_t splitmix64(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

static uint64_t rotl64(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

static uint64_t prng_next(prng *r)
{
    const uint64_t res = rotl64(r->s[1] * 5u, 7) * 9u;
    const uint64_t t = r->s[1] << 17;
    r->s[2] ^= r->s[0];
    r->s[3] ^= r->s[1];
    r->s[1] ^= r->s[2];
    r->s[0] ^= r->s[3];
    r->s[2] ^= t;
    r->s[3] = rotl64(r->s[3], 45);
    return res;
}

static void prng_seed(prng *r, uint64_t seed, uint64_t stream)
{
    uint64_t sm = seed ^ (stream * 0xD1B54A32D192ED03ULL);
    for (int i = 0; i < 4; ++i) {
        r->s[i] = splitmix64(&sm);
    }
}

/* Uniform in [0, 1). */
static double prng_uniform(prng *r)
{
    return (double)(prng_next(r) >> 11) * (1.0 / 9007199254740992.0);
}

static double prng_normal(prng *r)
{
    const double u1 = ((double)(prng_next(r) >> 11) + 1.0) * (1.0 / 9007199254740992.0);
    const double u2 = prng_uniform(r);
    return sqrt(-2.0 * log(u1)) * cos(2.0 * PI * u2);
}

/* ------------------------------------------------------------------------------------------ */
/* Defaults.                                                                                   */

static void cfg_common(plant_cfg *c)
{
    for (int i = 0; i < NTHR; ++i) {
        c->thr[i].eff = 1.0;
    }
    /* Eq. 9 layout: T1, T2 surge, T3 sway, T4 heave. */
    c->thr[0].dir[0] = 1.0;
    c->thr[1].dir[0] = 1.0;
    c->thr[2].dir[1] = 1.0;
    c->thr[3].dir[2] = 1.0;
    /* Thrusters, docs/architecture.md. */
    c->km = 0.964;
    c->tau_s = 0.25;
    c->dz_pos = 4.7;
    c->dz_neg = -4.0;
    c->vmax = 10.0;
    /* KT so that +10 V gives 100 N at steady state: w = 0.964 * (10 - 4.7) V_tach. */
    c->kt = 100.0 / ((0.964 * 5.3) * (0.964 * 5.3));
    /* Current: none; the paper's Eq. 41 parameters ready for profile 1. */
    c->profile = 0.0;
    c->va = 0.5;
    c->alpha_deg = 15.0;
    c->beta_deg = 30.0;
    c->seg_count = 0.0;
    /* Sensors, REFERENCE.md section 3. */
    c->imu_rate = 200.0;
    c->gyro_nd = 3.39e-4;
    c->gyro_rw = 3.88e-5;
    c->gyro_b0 = 0.5 * DEG;
    c->acc_nd = 4e-3;
    c->acc_rw = 6e-3;
    c->acc_b0 = 0.196;
    c->dvl_rate = 10.0;
    c->dvl_noise = 0.003;
    c->dvl_bias = 0.001;
    c->dvl_vmax = 2.0;
    c->dvl_pdrop = 0.0;
    c->dvl_droplen = 0.0;
    c->depth_rate = 20.0;
    c->depth_noise = 0.002;
    c->depth_quant = 0.002;
    c->hdg_rate = 10.0;
    c->hdg_noise_deg = 1.0;
    c->dt = 1e-3;
}

static void cfg_kaxan(plant_cfg *c)
{
    static const double added[6] = {29.0, 30.0, 90.0, 5.2, 7.2, 3.3};
    static const double dlin[6] = {72.0, 77.0, 95.0, 40.0, 30.0, 30.0};
    static const double pos[NTHR][3] = {
        {0.0, -0.175, -0.10}, {0.0, 0.215, -0.10}, {0.135, 0.0, 0.07}, {-0.022, 0.0, 0.0}};
    memset(c, 0, sizeof *c);
    cfg_common(c);
    c->mass = 98.5;
    c->g = 9.81;
    c->buoy = c->mass * c->g;
    c->inertia[0] = 1.32;
    c->inertia[1] = 2.08;
    c->inertia[2] = 2.32;
    c->rb[2] = -0.10;
    memcpy(c->added, added, sizeof added);
    memcpy(c->dlin, dlin, sizeof dlin);
    /* Quadratic damping: not published for Kaxan; zero, as in the published model. */
    for (int i = 0; i < NTHR; ++i) {
        memcpy(c->thr[i].pos, pos[i], sizeof pos[i]);
    }
}

static void cfg_bluerov2(plant_cfg *c)
{
    static const double added[6] = {6.36, 7.12, 18.68, 0.189, 0.135, 0.222};
    static const double dlin[6] = {13.7, 0.0, 33.0, 0.0, 0.8, 0.0};
    static const double dquad[6] = {141.0, 217.0, 190.0, 1.19, 0.47, 1.5};
    static const double pos[NTHR][3] = {
        {0.0, -0.0875, -0.05}, {0.0, 0.1075, -0.05}, {0.0675, 0.0, 0.035}, {-0.011, 0.0, 0.0}};
    memset(c, 0, sizeof *c);
    cfg_common(c);
    c->mass = 13.5;
    c->g = 9.82;
    /* Trimmed neutral; rho g V = 131.6 N would make it 1 N heavy (docs/plant.md). */
    c->buoy = c->mass * c->g;
    c->inertia[0] = 0.26;
    c->inertia[1] = 0.23;
    c->inertia[2] = 0.37;
    c->rb[2] = -0.01;
    memcpy(c->added, added, sizeof added);
    memcpy(c->dlin, dlin, sizeof dlin);
    memcpy(c->dquad, dquad, sizeof dquad);
    /* The real vehicle has 8 vectored T200s; here the Eq. 9 layout of Kaxan with positions
     * scaled by 0.5 (about the cube root of the mass ratio) and 50 N at +10 V. */
    for (int i = 0; i < NTHR; ++i) {
        memcpy(c->thr[i].pos, pos[i], sizeof pos[i]);
    }
    c->kt = 50.0 / ((0.964 * 5.3) * (0.964 * 5.3));
}

/* ------------------------------------------------------------------------------------------ */
/* Derived quantities.                                                                         */

static void mass_matrix(const plant_cfg *c, double m[36])
{
    const double mm = c->mass;
    const double *rg = c->rg;
    const double *in = c->inertia;
    /* S(r_G) */
    const double s[9] = {0.0, -rg[2], rg[1], rg[2], 0.0, -rg[0], -rg[1], rg[0], 0.0};
    const double io[9] = {in[0], -in[3], -in[4], -in[3], in[1], -in[5], -in[4], -in[5], in[2]};
    memset(m, 0, 36 * sizeof m[0]);
    /* Fossen 2011 Eq. 3.44: M_RB = [m I, -m S(r_G); m S(r_G), I_o]. */
    for (int i = 0; i < 3; ++i) {
        m[i * 6 + i] = mm;
        for (int j = 0; j < 3; ++j) {
            m[i * 6 + 3 + j] = -mm * s[i * 3 + j];
            m[(3 + i) * 6 + j] = mm * s[i * 3 + j];
            m[(3 + i) * 6 + 3 + j] = io[i * 3 + j];
        }
    }
    for (int i = 0; i < 6; ++i) {
        m[i * 6 + i] += c->added[i];
    }
}

/* Inverse of a symmetric positive definite 6x6 by Cholesky; -1 if not positive definite. */
static int spd_inverse6(const double a[36], double inv[36])
{
    double l[36] = {0};
    for (int j = 0; j < 6; ++j) {
        double d = a[j * 6 + j];
        for (int k = 0; k < j; ++k) {
            d -= l[j * 6 + k] * l[j * 6 + k];
        }
        if (!(d > 1e-12 * (1.0 + fabs(a[j * 6 + j])))) {
            return -1;
        }
        l[j * 6 + j] = sqrt(d);
        for (int i = j + 1; i < 6; ++i) {
            double v = a[i * 6 + j];
            for (int k = 0; k < j; ++k) {
                v -= l[i * 6 + k] * l[j * 6 + k];
            }
            l[i * 6 + j] = v / l[j * 6 + j];
        }
    }
    for (int col = 0; col < 6; ++col) {
        double y[6] = {0}, z[6] = {0};
        for (int i = 0; i < 6; ++i) {
            double v = (i == col) ? 1.0 : 0.0;
            for (int k = 0; k < i; ++k) {
                v -= l[i * 6 + k] * y[k];
            }
            y[i] = v / l[i * 6 + i];
        }
        for (int i = 5; i >= 0; --i) {
            double v = y[i];
            for (int k = i + 1; k < 6; ++k) {
                v -= l[k * 6 + i] * z[k];
            }
            z[i] = v / l[i * 6 + i];
        }
        for (int i = 0; i < 6; ++i) {
            inv[i * 6 + col] = z[i];
        }
    }
    return 0;
}

/* B of Eq. 9 in its general form: column i = [d_i; r_i x d_i], d_i the unit thrust direction. */
static void b_matrix(const plant_cfg *c, double b[24])
{
    for (int i = 0; i < NTHR; ++i) {
        double d[3] = {c->thr[i].dir[0], c->thr[i].dir[1], c->thr[i].dir[2]};
        double m[3];
        const double n = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        for (int k = 0; k < 3; ++k) {
            d[k] = (n > 0.0) ? d[k] / n : 0.0;
        }
        cross3(c->thr[i].pos, d, m);
        for (int k = 0; k < 3; ++k) {
            b[k * NTHR + i] = d[k];
            b[(3 + k) * NTHR + i] = m[k];
        }
    }
}

static int update_derived(rovplant *p)
{
    double m[36];
    double inv[36];
    mass_matrix(&p->cfg, m);
    if (spd_inverse6(m, inv) != 0) {
        return ROVPLANT_ERR_VALUE;
    }
    memcpy(p->minv, inv, sizeof inv);
    b_matrix(&p->cfg, p->bmat);
    return 0;
}

/* ------------------------------------------------------------------------------------------ */
/* Model.                                                                                      */

/* Earth-frame current at plant time t_plant (Eq. 41 or the piecewise profile). Both schedules
 * count from current.t0_s: Eq. 41 is written in the paper's trajectory time, so a harness that
 * tracks after an alignment phase sets t0 to the start of tracking. */
static void current_ned(const plant_cfg *c, double t_plant, double vc[3])
{
    const double t = t_plant - c->t0;
    vc[0] = vc[1] = vc[2] = 0.0;
    if (c->profile > 1.5) {
        const int n = (int)c->seg_count;
        int best = -1;
        for (int i = 0; i < n; ++i) {
            if (c->seg[i].t_s <= t && (best < 0 || c->seg[i].t_s >= c->seg[best].t_s)) {
                best = i;
            }
        }
        if (best >= 0) {
            vc[0] = c->seg[best].v[0];
            vc[1] = c->seg[best].v[1];
            vc[2] = c->seg[best].v[2];
        }
    } else if (c->profile > 0.5) {
        /* Eq. 41, with the standard decomposition of the second segment (docs/plant.md). */
        if (t >= 20.0 && t < 50.0) {
            vc[0] = 0.5;
        } else if (t >= 50.0 && t < 100.0) {
            const double a = c->alpha_deg * DEG, b = c->beta_deg * DEG;
            vc[0] = c->va * cos(a) * cos(b);
            vc[1] = c->va * sin(b);
            vc[2] = c->va * sin(a) * cos(b);
        }
    }
}

static double thrust_of(const plant_cfg *c, int i, double w)
{
    return c->thr[i].eff * c->kt * fabs(w) * w;
}

/*
 * dx = f(t, x, input). The dynamics (Fossen 2011 Eqs. 6.1, 10.x with current):
 *   M_RB nu' + C_RB(nu) nu + M_A nu_r' + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta) = tau
 * with nu_r = nu - [v_c^b; 0], v_c^b = R^T v_c^n and, for an irrotational current constant in
 * NED, v_c^b' = -S(omega) v_c^b. Hence
 *   (M_RB + M_A) nu' = tau - C_RB(nu) nu - C_A(nu_r) nu_r - D(nu_r) nu_r - g(eta) + M_A nu_c'.
 */
static void deriv(const rovplant *p, double t, const double x[NX], const plant_input *in,
                  double dx[NX])
{
    const plant_cfg *c = &p->cfg;
    double r[9];
    double tau[6] = {0};
    double rhs[6];
    double vcn[3], vcb[3], nur[6], tmp[3], tmp2[3], a1[3], a2[3];
    const double *v = &x[7];
    const double *w = &x[10];
    quat_to_r(&x[3], r);

    if (in->mode == IN_FORCE) {
        memcpy(tau, in->u, sizeof tau);
        for (int i = 0; i < NTHR; ++i) {
            dx[13 + i] = 0.0;
        }
    } else {
        double f[NTHR];
        for (int i = 0; i < NTHR; ++i) {
            const double s = (in->mode == IN_SPEEDS) ? in->u[i] : x[13 + i];
            f[i] = thrust_of(c, i, s);
            dx[13 + i] = (in->mode == IN_VOLTS) ? (c->km * in->u[i] - x[13 + i]) / c->tau_s : 0.0;
        }
        for (int k = 0; k < 6; ++k) {
            const double *b = &p->bmat[(size_t)k * NTHR];
            tau[k] = b[0] * f[0] + b[1] * f[1] + b[2] * f[2] + b[3] * f[3];
        }
    }

    /* Current in body axes and relative velocity. */
    current_ned(c, t, vcn);
    for (int k = 0; k < 3; ++k) {
        vcb[k] = r[k] * vcn[0] + r[3 + k] * vcn[1] + r[6 + k] * vcn[2];
        nur[k] = v[k] - vcb[k];
        nur[3 + k] = w[k];
    }

    memcpy(rhs, tau, sizeof rhs);

    /* C_RB(nu) nu (Fossen 2011 Eq. 3.57 form, independent of linear velocity):
     * [m w x v + m w x (w x r_G); m r_G x (w x v) + w x (I_o w)]. */
    {
        const double mm = c->mass;
        const double *in6 = c->inertia;
        double wxv[3], wxrg[3], iw[3];
        cross3(w, v, wxv);
        cross3(w, c->rg, wxrg);
        cross3(w, wxrg, tmp);
        for (int k = 0; k < 3; ++k) {
            rhs[k] -= mm * (wxv[k] + tmp[k]);
        }
        cross3(c->rg, wxv, tmp);
        iw[0] = in6[0] * w[0] - in6[3] * w[1] - in6[4] * w[2];
        iw[1] = -in6[3] * w[0] + in6[1] * w[1] - in6[5] * w[2];
        iw[2] = -in6[4] * w[0] - in6[5] * w[1] + in6[2] * w[2];
        cross3(w, iw, tmp2);
        for (int k = 0; k < 3; ++k) {
            rhs[3 + k] -= mm * tmp[k] + tmp2[k];
        }
    }

    /* C_A(nu_r) nu_r (Fossen 2011 Eq. 6.43, diagonal M_A): a = M_A nu_r,
     * [w x a1; nu1_r x a1 + w x a2]. */
    for (int k = 0; k < 3; ++k) {
        a1[k] = c->added[k] * nur[k];
        a2[k] = c->added[3 + k] * nur[3 + k];
    }
    cross3(w, a1, tmp);
    for (int k = 0; k < 3; ++k) {
        rhs[k] -= tmp[k];
    }
    cross3(nur, a1, tmp);
    cross3(w, a2, tmp2);
    for (int k = 0; k < 3; ++k) {
        rhs[3 + k] -= tmp[k] + tmp2[k];
    }

    /* D(nu_r) nu_r, linear + quadratic (Eq. 6 of the paper, diagonal). */
    for (int k = 0; k < 6; ++k) {
        rhs[k] -= (c->dlin[k] + c->dquad[k] * fabs(nur[k])) * nur[k];
    }

    /* -g(eta) (Fossen 2011 Eq. 4.6): gravity at r_G, buoyancy at r_B, NED z down. */
    {
        const double e3b[3] = {r[6], r[7], r[8]}; /* R^T [0 0 1] */
        double fg[3], fb[3];
        for (int k = 0; k < 3; ++k) {
            fg[k] = c->mass * c->g * e3b[k];
            fb[k] = -c->buoy * e3b[k];
            rhs[k] += fg[k] + fb[k];
        }
        cross3(c->rg, fg, tmp);
        cross3(c->rb, fb, tmp2);
        for (int k = 0; k < 3; ++k) {
            rhs[3 + k] += tmp[k] + tmp2[k];
        }
    }

    /* + M_A nu_c', nu_c' = [-w x v_c^b; 0]. */
    cross3(w, vcb, tmp);
    for (int k = 0; k < 3; ++k) {
        rhs[k] -= c->added[k] * tmp[k];
    }

    for (int i = 0; i < 6; ++i) {
        const double *mi = &p->minv[(size_t)i * 6u];
        dx[7 + i] = mi[0] * rhs[0] + mi[1] * rhs[1] + mi[2] * rhs[2] + mi[3] * rhs[3] +
                    mi[4] * rhs[4] + mi[5] * rhs[5];
    }

    /* Kinematics (Eq. 7): p' = R v, q' = 0.5 q (x) [0, w]. */
    for (int k = 0; k < 3; ++k) {
        dx[k] = r[3 * k + 0] * v[0] + r[3 * k + 1] * v[1] + r[3 * k + 2] * v[2];
    }
    {
        const double *q = &x[3];
        dx[3] = -0.5 * (q[1] * w[0] + q[2] * w[1] + q[3] * w[2]);
        dx[4] = 0.5 * (q[0] * w[0] + q[2] * w[2] - q[3] * w[1]);
        dx[5] = 0.5 * (q[0] * w[1] + q[3] * w[0] - q[1] * w[2]);
        dx[6] = 0.5 * (q[0] * w[2] + q[1] * w[1] - q[2] * w[0]);
    }
}

/* ------------------------------------------------------------------------------------------ */
/* Sensors.                                                                                    */

static double sensor_rate(const plant_cfg *c, int s)
{
    switch (s) {
    case S_IMU:
        return c->imu_rate;
    case S_DVL:
        return c->dvl_rate;
    case S_DEPTH:
        return c->depth_rate;
    default:
        return c->hdg_rate;
    }
}

static void sample_imu(rovplant *p)
{
    const plant_cfg *c = &p->cfg;
    double dx[NX], r[9], a[3], tmp[3], tmp2[3];
    const double *v = &p->x[7];
    const double *w = &p->x[10];
    const double *wd = &dx[10];
    deriv(p, p->t, p->x, &p->last_in, dx);
    quat_to_r(&p->x[3], r);
    /* Acceleration of CO over ground in body axes: v' + w x v; lever arm to the IMU. */
    cross3(w, v, a);
    cross3(wd, c->imu_pos, tmp);
    cross3(w, c->imu_pos, tmp2);
    for (int k = 0; k < 3; ++k) {
        a[k] += dx[7 + k] + tmp[k];
    }
    cross3(w, tmp2, tmp);
    for (int k = 0; k < 3; ++k) {
        /* Specific force: a - g, g = R^T [0 0 g]. */
        p->latest.accel_mps2[k] = a[k] + tmp[k] - c->g * r[6 + k];
        p->latest.gyro_rps[k] = w[k];
    }
    if (c->imu_ideal < 0.5) {
        const double sq = sqrt(c->imu_rate);
        const double sqp = 1.0 / sq; /* sqrt(sample period) */
        prng *g = &p->rng[S_IMU];
        for (int k = 0; k < 3; ++k) {
            p->latest.gyro_rps[k] += p->gyro_bias[k] + c->gyro_nd * sq * prng_normal(g);
            p->latest.accel_mps2[k] += p->acc_bias[k] + c->acc_nd * sq * prng_normal(g);
            p->gyro_bias[k] += c->gyro_rw * sqp * prng_normal(g);
            p->acc_bias[k] += c->acc_rw * sqp * prng_normal(g);
        }
    }
}

static void sample_dvl(rovplant *p)
{
    const plant_cfg *c = &p->cfg;
    prng *g = &p->rng[S_DVL];
    const double *v = &p->x[7];
    const double speed = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    int valid = speed <= c->dvl_vmax;
    for (int i = 0; i < NWIN; ++i) {
        if (p->t >= c->dvl_win[i].t0 - 1e-9 && p->t < c->dvl_win[i].t1 - 1e-9) {
            valid = 0;
        }
    }
    if (c->dvl_ideal < 0.5) {
        /* Drawn on every sample so the stream does not depend on the trajectory. */
        const double u = prng_uniform(g);
        double n[3];
        for (int k = 0; k < 3; ++k) {
            n[k] = prng_normal(g);
        }
        if (p->t < p->dvl_drop_until) {
            valid = 0;
        } else if (u < c->dvl_pdrop) {
            valid = 0;
            p->dvl_drop_until = p->t + c->dvl_droplen;
        }
        for (int k = 0; k < 3; ++k) {
            p->latest.dvl_mps[k] = v[k] + p->dvl_bias[k] + c->dvl_noise * n[k];
        }
    } else {
        for (int k = 0; k < 3; ++k) {
            p->latest.dvl_mps[k] = v[k];
        }
    }
    p->latest.dvl_valid = valid;
    if (!valid) {
        p->latest.dvl_mps[0] = p->latest.dvl_mps[1] = p->latest.dvl_mps[2] = 0.0;
    }
}

static void sample_depth(rovplant *p)
{
    const plant_cfg *c = &p->cfg;
    double z = p->x[2];
    if (c->depth_ideal < 0.5) {
        z += c->depth_noise * prng_normal(&p->rng[S_DEPTH]);
        if (c->depth_quant > 0.0) {
            z = c->depth_quant * floor(z / c->depth_quant + 0.5);
        }
    }
    p->latest.depth_m = z;
}

static void sample_heading(rovplant *p)
{
    double r[9], e[3];
    quat_to_r(&p->x[3], r);
    r_to_euler(r, e);
    if (p->cfg.hdg_ideal < 0.5) {
        e[2] += p->cfg.hdg_noise_deg * DEG * prng_normal(&p->rng[S_HDG]);
    }
    p->latest.heading_rad = wrap_pi(e[2]);
}

static void sample_due(rovplant *p)
{
    for (int s = 0; s < S_COUNT; ++s) {
        const double rate = sensor_rate(&p->cfg, s);
        /* Due when t * rate reaches the next sample index. The same tolerance (in samples)
         * decides "due" and the next index, so a time a hair below a sample instant can never
         * re-arm the index it just sampled (which once doubled the IMU rate from t = 41 s). */
        const double tol = 1e-6;
        if (!(rate > 0.0) || p->t * rate + tol < (double)p->next_n[s]) {
            continue;
        }
        switch (s) {
        case S_IMU:
            sample_imu(p);
            break;
        case S_DVL:
            sample_dvl(p);
            break;
        case S_DEPTH:
            sample_depth(p);
            break;
        default:
            sample_heading(p);
            break;
        }
        p->pending |= 1u << s;
        p->latest.t_s = p->t;
        p->next_n[s] = (uint64_t)floor(p->t * rate + tol) + 1u;
    }
}

/* ------------------------------------------------------------------------------------------ */
/* Stepping.                                                                                   */

static void rk4(rovplant *p, const plant_input *in, double dt)
{
    double k1[NX], k2[NX], k3[NX], k4[NX], xs[NX];
    double h;
    if (!(dt > 0.0) || !isfinite(dt)) {
        dt = p->cfg.dt;
    }
    h = 0.5 * dt;
    deriv(p, p->t, p->x, in, k1);
    for (int i = 0; i < NX; ++i) {
        xs[i] = p->x[i] + h * k1[i];
    }
    deriv(p, p->t + h, xs, in, k2);
    for (int i = 0; i < NX; ++i) {
        xs[i] = p->x[i] + h * k2[i];
    }
    deriv(p, p->t + h, xs, in, k3);
    for (int i = 0; i < NX; ++i) {
        xs[i] = p->x[i] + dt * k3[i];
    }
    deriv(p, p->t + dt, xs, in, k4);
    for (int i = 0; i < NX; ++i) {
        p->x[i] += (dt / 6.0) * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
    }
    {
        double *q = &p->x[3];
        const double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        for (int i = 0; i < 4; ++i) {
            q[i] /= n;
        }
    }
    p->t += dt;
    p->last_in = *in;
    for (int i = 0; i < NTHR; ++i) {
        p->thrust[i] = (in->mode == IN_FORCE) ? 0.0 : thrust_of(&p->cfg, i, p->x[13 + i]);
    }
    sample_due(p);
}

/* ------------------------------------------------------------------------------------------ */
/* Public API.                                                                                 */

rovplant *rovplant_create(const char *vehicle)
{
    rovplant *p;
    plant_cfg c;
    if (vehicle == NULL) {
        return NULL;
    }
    if (strcmp(vehicle, "kaxan") == 0) {
        cfg_kaxan(&c);
    } else if (strcmp(vehicle, "bluerov2_heavy") == 0) {
        cfg_bluerov2(&c);
    } else {
        return NULL;
    }
    p = calloc(1, sizeof *p);
    if (p == NULL) {
        return NULL;
    }
    p->cfg = c;
    if (update_derived(p) != 0) {
        free(p);
        return NULL;
    }
    rovplant_reset(p, NULL, 0u);
    return p;
}

void rovplant_destroy(rovplant *p)
{
    free(p);
}

static const param_desc *find_param(const char *name)
{
    for (size_t i = 0; i < sizeof k_alias / sizeof k_alias[0]; ++i) {
        if (strcmp(name, k_alias[i].alias) == 0) {
            name = k_alias[i].name;
            break;
        }
    }
    for (size_t i = 0; i < NPARAMS; ++i) {
        if (strcmp(name, k_params[i].name) == 0) {
            return &k_params[i];
        }
    }
    return NULL;
}

static double *param_ptr(rovplant *p, const param_desc *d)
{
    return (double *)(void *)((unsigned char *)&p->cfg + d->off);
}

static double param_val(const rovplant *p, const param_desc *d)
{
    double v;
    memcpy(&v, (const unsigned char *)&p->cfg + d->off, sizeof v);
    return v;
}

int rovplant_set_param(rovplant *p, const char *name, double value)
{
    const param_desc *d;
    double *dst, old;
    if (p == NULL || name == NULL) {
        return ROVPLANT_ERR_ARG;
    }
    d = find_param(name);
    if (d == NULL) {
        return ROVPLANT_ERR_NAME;
    }
    if (!isfinite(value) || value > d->hi ||
        ((d->flags & PF_LO_OPEN) ? !(value > d->lo) : (value < d->lo))) {
        return ROVPLANT_ERR_VALUE;
    }
    if ((d->flags & PF_INT) && (value - floor(value)) > 0.0) {
        return ROVPLANT_ERR_VALUE;
    }
    dst = param_ptr(p, d);
    old = *dst;
    *dst = value;
    if (update_derived(p) != 0) {
        /* M no longer positive definite (e.g. products of inertia too large). */
        *dst = old;
        (void)update_derived(p);
        return ROVPLANT_ERR_VALUE;
    }
    return 0;
}

int rovplant_get_param(const rovplant *p, const char *name, double *value)
{
    const param_desc *d;
    if (p == NULL || name == NULL || value == NULL) {
        return ROVPLANT_ERR_ARG;
    }
    d = find_param(name);
    if (d == NULL) {
        return ROVPLANT_ERR_NAME;
    }
    *value = param_val(p, d);
    return 0;
}

size_t rovplant_param_count(const rovplant *p)
{
    return (p == NULL) ? 0u : NPARAMS;
}

int rovplant_param_info(const rovplant *p, size_t i, const char **name, const char **unit,
                        double *value)
{
    if (p == NULL || i >= NPARAMS) {
        return ROVPLANT_ERR_ARG;
    }
    if (name != NULL) {
        *name = k_params[i].name;
    }
    if (unit != NULL) {
        *unit = k_params[i].unit;
    }
    if (value != NULL) {
        *value = param_val(p, &k_params[i]);
    }
    return 0;
}

void rovplant_reset(rovplant *p, const double eta0[6], uint64_t seed)
{
    const plant_cfg *c;
    if (p == NULL) {
        return;
    }
    c = &p->cfg;
    memset(p->x, 0, sizeof p->x);
    if (eta0 != NULL) {
        for (int k = 0; k < 3; ++k) {
            p->x[k] = isfinite(eta0[k]) ? eta0[k] : 0.0;
        }
        euler_to_quat(isfinite(eta0[3]) ? eta0[3] : 0.0, isfinite(eta0[4]) ? eta0[4] : 0.0,
                      isfinite(eta0[5]) ? eta0[5] : 0.0, &p->x[3]);
    } else {
        p->x[3] = 1.0;
    }
    p->t = 0.0;
    memset(p->thrust, 0, sizeof p->thrust);
    memset(&p->last_in, 0, sizeof p->last_in);
    p->last_in.mode = IN_FORCE;
    for (int s = 0; s < S_COUNT; ++s) {
        prng_seed(&p->rng[s], seed, (uint64_t)s + 1u);
        p->next_n[s] = 1u;
    }
    /* Turn-on biases, uniform within the stated figures. */
    for (int k = 0; k < 3; ++k) {
        p->gyro_bias[k] = c->gyro_b0 * (2.0 * prng_uniform(&p->rng[S_IMU]) - 1.0);
        p->acc_bias[k] = c->acc_b0 * (2.0 * prng_uniform(&p->rng[S_IMU]) - 1.0);
        p->dvl_bias[k] = c->dvl_bias * (2.0 * prng_uniform(&p->rng[S_DVL]) - 1.0);
    }
    p->dvl_drop_until = -1.0;
    p->pending = 0u;
    memset(&p->latest, 0, sizeof p->latest);
}

static void sanitize(const double *in, double *out, int n)
{
    for (int i = 0; i < n; ++i) {
        out[i] = isfinite(in[i]) ? in[i] : 0.0;
    }
}

void rovplant_step_volts(rovplant *p, const double volts[4], double dt_s)
{
    plant_input in;
    if (p == NULL || volts == NULL) {
        return;
    }
    memset(&in, 0, sizeof in);
    in.mode = IN_VOLTS;
    for (int i = 0; i < NTHR; ++i) {
        /* Saturation, then the asymmetric dead zone (docs/architecture.md). */
        double va = isfinite(volts[i]) ? volts[i] : 0.0;
        va = fmin(fmax(va, -p->cfg.vmax), p->cfg.vmax);
        if (va > p->cfg.dz_pos) {
            in.u[i] = va - p->cfg.dz_pos;
        } else if (va < p->cfg.dz_neg) {
            in.u[i] = va - p->cfg.dz_neg;
        } else {
            in.u[i] = 0.0;
        }
    }
    rk4(p, &in, dt_s);
}

void rovplant_step_speeds(rovplant *p, const double speed[4], double dt_s)
{
    plant_input in;
    if (p == NULL || speed == NULL) {
        return;
    }
    memset(&in, 0, sizeof in);
    in.mode = IN_SPEEDS;
    sanitize(speed, in.u, NTHR);
    for (int i = 0; i < NTHR; ++i) {
        p->x[13 + i] = in.u[i];
    }
    rk4(p, &in, dt_s);
}

void rovplant_step_force(rovplant *p, const double tau_body[6], double dt_s)
{
    plant_input in;
    if (p == NULL || tau_body == NULL) {
        return;
    }
    in.mode = IN_FORCE;
    sanitize(tau_body, in.u, 6);
    rk4(p, &in, dt_s);
}

double rovplant_time(const rovplant *p)
{
    return (p == NULL) ? 0.0 : p->t;
}

void rovplant_get_eta(const rovplant *p, double eta[6])
{
    double r[9];
    if (p == NULL || eta == NULL) {
        return;
    }
    quat_to_r(&p->x[3], r);
    eta[0] = p->x[0];
    eta[1] = p->x[1];
    eta[2] = p->x[2];
    r_to_euler(r, &eta[3]);
}

void rovplant_get_nu(const rovplant *p, double nu[6])
{
    if (p == NULL || nu == NULL) {
        return;
    }
    memcpy(nu, &p->x[7], 6 * sizeof nu[0]);
}

void rovplant_get_thruster_speed(const rovplant *p, double w[4])
{
    if (p == NULL || w == NULL) {
        return;
    }
    memcpy(w, &p->x[13], NTHR * sizeof w[0]);
}

void rovplant_get_thrust(const rovplant *p, double f[4])
{
    if (p == NULL || f == NULL) {
        return;
    }
    memcpy(f, p->thrust, sizeof p->thrust);
}

void rovplant_get_current_ned(const rovplant *p, double vc[3])
{
    if (p == NULL || vc == NULL) {
        return;
    }
    current_ned(&p->cfg, p->t, vc);
}

unsigned rovplant_poll_sensors(rovplant *p, rovplant_sensors *out)
{
    unsigned m;
    if (p == NULL) {
        return 0u;
    }
    m = p->pending;
    p->pending = 0u;
    if (out != NULL && m != 0u) {
        out->t_s = p->latest.t_s;
        if (m & ROVPLANT_SENS_IMU) {
            memcpy(out->gyro_rps, p->latest.gyro_rps, sizeof out->gyro_rps);
            memcpy(out->accel_mps2, p->latest.accel_mps2, sizeof out->accel_mps2);
        }
        if (m & ROVPLANT_SENS_DVL) {
            memcpy(out->dvl_mps, p->latest.dvl_mps, sizeof out->dvl_mps);
            out->dvl_valid = p->latest.dvl_valid;
        }
        if (m & ROVPLANT_SENS_DEPTH) {
            out->depth_m = p->latest.depth_m;
        }
        if (m & ROVPLANT_SENS_HEADING) {
            out->heading_rad = p->latest.heading_rad;
        }
    }
    return m;
}

void rovplant_get_quat(const rovplant *p, double q[4])
{
    if (p == NULL || q == NULL) {
        return;
    }
    memcpy(q, &p->x[3], 4 * sizeof q[0]);
}

int rovplant_set_nu(rovplant *p, const double nu[6])
{
    if (p == NULL || nu == NULL) {
        return ROVPLANT_ERR_ARG;
    }
    for (int i = 0; i < 6; ++i) {
        if (!isfinite(nu[i])) {
            return ROVPLANT_ERR_VALUE;
        }
    }
    memcpy(&p->x[7], nu, 6 * sizeof nu[0]);
    return 0;
}

void rovplant_get_mass_matrix(const rovplant *p, double m[36])
{
    if (p == NULL || m == NULL) {
        return;
    }
    mass_matrix(&p->cfg, m);
}

static void skew_into(double *c, int row, int col, double k, const double a[3])
{
    /* c[row.., col..] += k * S(a) */
    c[(row + 0) * 6 + col + 1] += -k * a[2];
    c[(row + 0) * 6 + col + 2] += k * a[1];
    c[(row + 1) * 6 + col + 0] += k * a[2];
    c[(row + 1) * 6 + col + 2] += -k * a[0];
    c[(row + 2) * 6 + col + 0] += -k * a[1];
    c[(row + 2) * 6 + col + 1] += k * a[0];
}

void rovplant_get_coriolis(const rovplant *p, const double nu[6], const double nu_r[6],
                           double c[36])
{
    const plant_cfg *cf;
    const double *w;
    double iw[3], a1[3], a2[3];
    if (p == NULL || nu == NULL || nu_r == NULL || c == NULL) {
        return;
    }
    cf = &p->cfg;
    w = &nu[3];
    memset(c, 0, 36 * sizeof c[0]);
    /* C_RB = [m S(w), -m S(w) S(r_G); m S(r_G) S(w), -S(I_o w)]. */
    skew_into(c, 0, 0, cf->mass, w);
    {
        double sw[9] = {0}, sr[9] = {0}, swsr[9], srsw[9];
        sw[1] = -w[2];
        sw[2] = w[1];
        sw[3] = w[2];
        sw[5] = -w[0];
        sw[6] = -w[1];
        sw[7] = w[0];
        sr[1] = -cf->rg[2];
        sr[2] = cf->rg[1];
        sr[3] = cf->rg[2];
        sr[5] = -cf->rg[0];
        sr[6] = -cf->rg[1];
        sr[7] = cf->rg[0];
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) {
                swsr[i * 3 + j] = 0.0;
                srsw[i * 3 + j] = 0.0;
                for (int k = 0; k < 3; ++k) {
                    swsr[i * 3 + j] += sw[i * 3 + k] * sr[k * 3 + j];
                    srsw[i * 3 + j] += sr[i * 3 + k] * sw[k * 3 + j];
                }
                c[i * 6 + 3 + j] += -cf->mass * swsr[i * 3 + j];
                c[(3 + i) * 6 + j] += cf->mass * srsw[i * 3 + j];
            }
        }
    }
    iw[0] = cf->inertia[0] * w[0] - cf->inertia[3] * w[1] - cf->inertia[4] * w[2];
    iw[1] = -cf->inertia[3] * w[0] + cf->inertia[1] * w[1] - cf->inertia[5] * w[2];
    iw[2] = -cf->inertia[4] * w[0] - cf->inertia[5] * w[1] + cf->inertia[2] * w[2];
    skew_into(c, 3, 3, -1.0, iw);
    /* C_A = [0, -S(a1); -S(a1), -S(a2)], a = M_A nu_r. */
    for (int k = 0; k < 3; ++k) {
        a1[k] = cf->added[k] * nu_r[k];
        a2[k] = cf->added[3 + k] * nu_r[3 + k];
    }
    skew_into(c, 0, 3, -1.0, a1);
    skew_into(c, 3, 0, -1.0, a1);
    skew_into(c, 3, 3, -1.0, a2);
}

void rovplant_get_b_matrix(const rovplant *p, double b[24])
{
    if (p == NULL || b == NULL) {
        return;
    }
    memcpy(b, p->bmat, sizeof p->bmat);
}

void rovplant_get_nu_dot(const rovplant *p, double nu_dot[6])
{
    double dx[NX];
    if (p == NULL || nu_dot == NULL) {
        return;
    }
    deriv(p, p->t, p->x, &p->last_in, dx);
    memcpy(nu_dot, &dx[7], 6 * sizeof nu_dot[0]);
}
