/*
 * Truth generator for the INS tests (double precision): analytic kinematic trajectories
 * (static, the paper's helix, a turn on the spot, a slow circle) with IMU, DVL, depth and
 * heading samples synthesised with seeded white noise, turn-on biases and bias random walks.
 * Written here because the plant library is developed concurrently; the model matches the
 * filter's assumptions (sensors at CO, no Earth rate, constant gravity).
 */
#ifndef ROV_TEST_NAV_TRUTH_H
#define ROV_TEST_NAV_TRUTH_H

#include <math.h>
#include <stdbool.h>
#include <string.h>

#include "nav/ins.h"
#include "test_util.h"

#define NT_G 9.81
#define NT_PI 3.14159265358979323846

typedef enum { NT_STATIC, NT_HELIX, NT_SPIN, NT_CIRCLE } nt_kind;

typedef struct {
    nt_kind kind;
    double p0[3];
    double eul0[3];
    double radius, period_s, vz;   /* helix / circle */
    double tilt_amp;               /* roll/pitch excitation amplitude (rad) */
    double spin_rate;              /* NT_SPIN: yaw oscillation frequency (rad/s) ... */
    double yaw_amp;                /* ... and amplitude (rad): psi = psi0 + amp sin(rate t) */
} nt_traj;

typedef struct {
    double p[3], v[3], a[3];
    double eul[3], deul[3];
} nt_point;

static inline void nt_eval(const nt_traj *tr, double t, nt_point *o)
{
    memset(o, 0, sizeof *o);
    for (int k = 0; k < 3; ++k) {
        o->p[k] = tr->p0[k];
        o->eul[k] = tr->eul0[k];
    }
    if (tr->kind == NT_HELIX || tr->kind == NT_CIRCLE) {
        const double w = 2.0 * NT_PI / tr->period_s, r = tr->radius;
        const double c = cos(w * t), s = sin(w * t);
        o->p[0] = tr->p0[0] + r * c;
        o->p[1] = tr->p0[1] + r * s;
        o->p[2] = tr->p0[2] + tr->vz * t;
        o->v[0] = -r * w * s;
        o->v[1] = r * w * c;
        o->v[2] = tr->vz;
        o->a[0] = -r * w * w * c;
        o->a[1] = -r * w * w * s;
        o->eul[2] = tr->eul0[2] + w * t + 0.5 * NT_PI;
        o->deul[2] = w;
    }
    if (tr->kind == NT_SPIN) {
        o->eul[2] = tr->eul0[2] + tr->yaw_amp * sin(tr->spin_rate * t);
        o->deul[2] = tr->yaw_amp * tr->spin_rate * cos(tr->spin_rate * t);
    }
    if (tr->tilt_amp > 0.0) {
        o->eul[0] += tr->tilt_amp * sin(0.5 * t);
        o->deul[0] = tr->tilt_amp * 0.5 * cos(0.5 * t);
        o->eul[1] += tr->tilt_amp * sin(0.3 * t + 1.0);
        o->deul[1] = tr->tilt_amp * 0.3 * cos(0.3 * t + 1.0);
    }
}

/* R = Rz(psi) Ry(theta) Rx(phi), body -> NED. */
static inline void nt_rot(const double e[3], double r[3][3])
{
    const double cf = cos(e[0]), sf = sin(e[0]), ct = cos(e[1]), st = sin(e[1]);
    const double cp = cos(e[2]), sp = sin(e[2]);
    r[0][0] = cp * ct;
    r[0][1] = cp * st * sf - sp * cf;
    r[0][2] = cp * st * cf + sp * sf;
    r[1][0] = sp * ct;
    r[1][1] = sp * st * sf + cp * cf;
    r[1][2] = sp * st * cf - cp * sf;
    r[2][0] = -st;
    r[2][1] = ct * sf;
    r[2][2] = ct * cf;
}

static inline void nt_rot_from_quat(quatf qf, double r[3][3])
{
    const double w = (double)qf.w, x = (double)qf.x, y = (double)qf.y, z = (double)qf.z;
    r[0][0] = 1 - 2 * (y * y + z * z);
    r[0][1] = 2 * (x * y - w * z);
    r[0][2] = 2 * (x * z + w * y);
    r[1][0] = 2 * (x * y + w * z);
    r[1][1] = 1 - 2 * (x * x + z * z);
    r[1][2] = 2 * (y * z - w * x);
    r[2][0] = 2 * (x * z - w * y);
    r[2][1] = 2 * (y * z + w * x);
    r[2][2] = 1 - 2 * (x * x + y * y);
}

static inline void nt_mul(double a[3][3], double b[3][3], double c[3][3])
{
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
}

/* Rodrigues: Exp([rv x]). */
static inline void nt_exp(const double rv[3], double r[3][3])
{
    const double th = sqrt(rv[0] * rv[0] + rv[1] * rv[1] + rv[2] * rv[2]);
    const double a = (th < 1e-9) ? 1.0 : sin(th) / th;
    const double b = (th < 1e-9) ? 0.5 : (1.0 - cos(th)) / (th * th);
    double k[3][3] = {{0, -rv[2], rv[1]}, {rv[2], 0, -rv[0]}, {-rv[1], rv[0], 0}};
    double k2[3][3];
    nt_mul(k, k, k2);
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            r[i][j] = (i == j ? 1.0 : 0.0) + a * k[i][j] + b * k2[i][j];
        }
    }
}

/* NED-frame attitude error dtheta with R_true = Exp(dtheta) R_hat (small-angle log). */
static inline void nt_att_err(double rt[3][3], double rh[3][3], double d[3])
{
    double e[3][3];
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            e[i][j] = rt[i][0] * rh[j][0] + rt[i][1] * rh[j][1] + rt[i][2] * rh[j][2];
        }
    }
    d[0] = 0.5 * (e[2][1] - e[1][2]);
    d[1] = 0.5 * (e[0][2] - e[2][0]);
    d[2] = 0.5 * (e[1][0] - e[0][1]);
}

/* Body rates from Euler rates: w = T^-1(phi, theta) [phi', theta', psi']. */
static inline void nt_body_rate(const nt_point *o, double w[3])
{
    const double cf = cos(o->eul[0]), sf = sin(o->eul[0]), ct = cos(o->eul[1]),
                 st = sin(o->eul[1]);
    w[0] = o->deul[0] - st * o->deul[2];
    w[1] = cf * o->deul[1] + ct * sf * o->deul[2];
    w[2] = -sf * o->deul[1] + ct * cf * o->deul[2];
}

/* Sensor models. Densities as in ins_config; bias_rw_scale scales the truth's random walks
 * (0: constant biases, 1: the filter's model). */
typedef struct {
    test_rng rng;
    double bg[3], ba[3];
    double gyro_noise, accel_noise, gyro_rw, accel_rw;
    double dvl_sigma, depth_sigma, head_sigma;
} nt_sensors;

static inline void nt_sensors_default(nt_sensors *s, uint64_t seed, double noise_scale, double rw_scale)
{
    memset(s, 0, sizeof *s);
    s->rng.s = seed * 0x9E3779B97F4A7C15ULL + 1u;
    s->gyro_noise = 3.39e-4 * noise_scale;
    s->accel_noise = 4e-3 * noise_scale;
    s->gyro_rw = 3.88e-5 * rw_scale;
    s->accel_rw = 6e-3 * rw_scale;
    s->dvl_sigma = 0.005 * noise_scale;
    s->depth_sigma = 0.01 * noise_scale;
    s->head_sigma = 0.0175 * noise_scale;
}

/* IMU sample for the interval [t, t + dt]: the truth at the mid-point, then the biases walk. */
static inline void nt_imu(nt_sensors *s, const nt_traj *tr, double t, double dt, ins_imu_sample *imu)
{
    nt_point o;
    nt_eval(tr, t + 0.5 * dt, &o);
    double w[3], r[3][3];
    nt_body_rate(&o, w);
    nt_rot(o.eul, r);
    const double an[3] = {o.a[0], o.a[1], o.a[2] - NT_G};
    const double sg = s->gyro_noise / sqrt(dt), sa = s->accel_noise / sqrt(dt);
    for (int k = 0; k < 3; ++k) {
        const double fb = r[0][k] * an[0] + r[1][k] * an[1] + r[2][k] * an[2];
        imu->gyro_rps[k] = (float)(w[k] + s->bg[k] + sg * test_rng_normal(&s->rng));
        imu->accel_mps2[k] = (float)(fb + s->ba[k] + sa * test_rng_normal(&s->rng));
    }
    for (int k = 0; k < 3; ++k) {
        s->bg[k] += s->gyro_rw * sqrt(dt) * test_rng_normal(&s->rng);
        s->ba[k] += s->accel_rw * sqrt(dt) * test_rng_normal(&s->rng);
    }
}

static inline void nt_dvl(nt_sensors *s, const nt_traj *tr, double t, float vb[3])
{
    nt_point o;
    double r[3][3];
    nt_eval(tr, t, &o);
    nt_rot(o.eul, r);
    for (int k = 0; k < 3; ++k) {
        vb[k] = (float)(r[0][k] * o.v[0] + r[1][k] * o.v[1] + r[2][k] * o.v[2] +
                        s->dvl_sigma * test_rng_normal(&s->rng));
    }
}

static inline float nt_depth(nt_sensors *s, const nt_traj *tr, double t)
{
    nt_point o;
    nt_eval(tr, t, &o);
    return (float)(o.p[2] + s->depth_sigma * test_rng_normal(&s->rng));
}

static inline float nt_heading(nt_sensors *s, const nt_traj *tr, double t)
{
    nt_point o;
    nt_eval(tr, t, &o);
    const double psi = o.eul[2] + s->head_sigma * test_rng_normal(&s->rng);
    return (float)atan2(sin(psi), cos(psi));
}

/* One simulation: truth, sensors and the filter, stepped at the IMU rate with the aiding
 * sensors at integer divisors of it. */
typedef struct {
    nt_traj tr;
    nt_sensors ss;
    ins_t ins;
    double t, dt;
    long k;
    int dvl_div, depth_div, head_div;
    bool dvl_on;
    int last_dvl;
} nt_sim;

/* Filter initialised at the truth plus errors drawn from the initial sigmas (init_err) or at
 * the truth exactly. */
static inline void nt_sim_init(nt_sim *m, const nt_traj *tr, const ins_config *cfg, uint64_t seed,
                        double noise_scale, double rw_scale, bool init_err)
{
    memset(m, 0, sizeof *m);
    m->tr = *tr;
    nt_sensors_default(&m->ss, seed, noise_scale, rw_scale);
    m->dt = 0.005;
    m->dvl_div = 20;  /* 10 Hz */
    m->depth_div = 20;
    m->head_div = 20;
    m->dvl_on = true;
    (void)ins_init(&m->ins, cfg);
    nt_point o;
    nt_eval(tr, 0.0, &o);
    float eta[6], vel[3];
    for (int k = 0; k < 3; ++k) {
        const double ep = init_err ? (double)cfg->init_sigma_pos_m * test_rng_normal(&m->ss.rng) : 0.0;
        const double ev = init_err ? (double)cfg->init_sigma_vel_mps * test_rng_normal(&m->ss.rng) : 0.0;
        const double sa = (k < 2) ? (double)cfg->init_sigma_tilt_rad : (double)cfg->init_sigma_yaw_rad;
        const double ea = init_err ? sa * test_rng_normal(&m->ss.rng) : 0.0;
        eta[k] = (float)(o.p[k] - ep);
        vel[k] = (float)(o.v[k] - ev);
        eta[3 + k] = (float)(o.eul[k] - ea);
    }
    ins_set_state(&m->ins, eta, vel);
}

static inline void nt_sim_step(nt_sim *m)
{
    ins_imu_sample imu;
    nt_imu(&m->ss, &m->tr, m->t, m->dt, &imu);
    ins_predict(&m->ins, &imu, (float)m->dt);
    m->k++;
    m->t = (double)m->k * m->dt;
    const float tf = (float)m->t;
    if (m->dvl_on && m->k % m->dvl_div == 0) {
        float vb[3];
        nt_dvl(&m->ss, &m->tr, m->t, vb);
        m->last_dvl = ins_update_dvl(&m->ins, vb, tf);
    }
    if (m->k % m->depth_div == 0) {
        (void)ins_update_depth(&m->ins, nt_depth(&m->ss, &m->tr, m->t), tf);
    }
    if (m->k % m->head_div == 0) {
        (void)ins_update_heading(&m->ins, nt_heading(&m->ss, &m->tr, m->t), tf);
    }
    ins_tick(&m->ins, tf);
}

/* Estimation error truth - estimate in the dx layout of ins.h. */
static inline void nt_sim_error(const nt_sim *m, double e[INS_NX])
{
    nt_point o;
    nt_eval(&m->tr, m->t, &o);
    double rt[3][3], rh[3][3];
    nt_rot(o.eul, rt);
    nt_rot_from_quat(ins_get_quat(&m->ins), rh);
    nt_att_err(rt, rh, e);
    ins_output out;
    ins_get_output(&m->ins, &out);
    for (int k = 0; k < 3; ++k) {
        e[INS_IX_VEL + k] = o.v[k] - (double)out.vel_ned[k];
        e[INS_IX_POS + k] = o.p[k] - (double)out.eta[k];
        e[INS_IX_BG + k] = m->ss.bg[k] - (double)out.gyro_bias[k];
        e[INS_IX_BA + k] = m->ss.ba[k] - (double)out.accel_bias[k];
    }
}

/* e^T P^-1 e in double (Cholesky); -1 if P is not PD. */
static inline double nt_nees(const float pf[INS_NX * INS_NX], const double *e, int n0, int n)
{
    double l[INS_NX][INS_NX], y[INS_NX];
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j <= i; ++j) {
            double s = (double)pf[(n0 + i) * INS_NX + n0 + j];
            for (int k = 0; k < j; ++k) {
                s -= l[i][k] * l[j][k];
            }
            if (i == j) {
                if (!(s > 0.0)) {
                    return -1.0;
                }
                l[i][i] = sqrt(s);
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    double q = 0.0;
    for (int i = 0; i < n; ++i) {
        double s = e[n0 + i];
        for (int k = 0; k < i; ++k) {
            s -= l[i][k] * y[k];
        }
        y[i] = s / l[i][i];
        q += y[i] * y[i];
    }
    return q;
}

#endif /* ROV_TEST_NAV_TRUTH_H */
