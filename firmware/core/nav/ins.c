/*
 * INS strapdown + 15-state error-state KF (paper Sec. 4, Eqs. 36-40). Derivation of F, Q and
 * every H, observability and float32 notes: docs/nav.md. Numerics after PX4 ekf2: float32,
 * one gated vector update per sample with sparse rows (nav/kf_update.c: Cholesky of S, the
 * optimal-gain covariance update P - U S^-1 U^T on one triangle, mirrored: symmetric by
 * construction), diagonal floors/ceilings, NIS gating, non-finite input rejected at the
 * boundary.
 */
#include "nav/ins.h"

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "math/angle.h"
#include "math/finite.h"
#include "math/matn.h"
#include "math/vec3.h"
#include "nav/kf_update.h"

#define NX INS_NX
#define IA INS_IX_ATT
#define IV INS_IX_VEL
#define IP INS_IX_POS
#define IG INS_IX_BG
#define IB INS_IX_BA

/* Alignment motion detector (documented in ins.h). */
#define INS_ALIGN_ACC_TOL 1.0f
#define INS_ALIGN_GYRO_TOL 0.2f
/* Heading is undefined at |pitch| -> 90 deg: cos^2(theta) below this rejects it (~84 deg). */
#define INS_HEADING_MIN_COS2 0.01f

#define CFG(field, name, unit, lo, hi) {name, unit, offsetof(ins_config, field), lo, hi}

static const param_desc ins_params[] = {
    CFG(aiding, "ins.aiding", "", 0.0f, 1.0f),
    CFG(gravity_mps2, "ins.gravity", "m/s^2", 9.0f, 10.5f),
    CFG(gyro_noise, "ins.gyro_noise", "rad/s/sqrt(Hz)", 1e-7f, 1e-1f),
    CFG(accel_noise, "ins.accel_noise", "m/s^2/sqrt(Hz)", 1e-6f, 1.0f),
    CFG(gyro_bias_rw, "ins.gyro_bias_rw", "rad/s^2/sqrt(Hz)", 1e-9f, 1e-2f),
    CFG(accel_bias_rw, "ins.accel_bias_rw", "m/s^3/sqrt(Hz)", 1e-8f, 1e-1f),
    CFG(init_sigma_tilt_rad, "ins.init_sigma.tilt", "rad", 1e-4f, 1.0f),
    CFG(init_sigma_yaw_rad, "ins.init_sigma.yaw", "rad", 1e-4f, 3.2f),
    CFG(init_sigma_vel_mps, "ins.init_sigma.vel", "m/s", 1e-4f, 10.0f),
    CFG(init_sigma_pos_m, "ins.init_sigma.pos", "m", 1e-4f, 100.0f),
    CFG(init_sigma_bg_rps, "ins.init_sigma.gyro_bias", "rad/s", 1e-6f, 0.1f),
    CFG(init_sigma_ba_mps2, "ins.init_sigma.accel_bias", "m/s^2", 1e-5f, 1.0f),
    CFG(dvl_sigma_mps, "ins.dvl_sigma_mps", "m/s", 1e-4f, 1.0f),
    CFG(depth_sigma_m, "ins.depth_sigma_m", "m", 1e-4f, 10.0f),
    CFG(heading_sigma_rad, "ins.heading_sigma_rad", "rad", 1e-4f, 1.0f),
    CFG(gate_chi2, "ins.gate_chi2", "", 1.0f, 1e6f),
    CFG(gate_chi2_dvl, "ins.gate_chi2_dvl", "", 1.0f, 1e6f),
    CFG(dvl_max_mps, "ins.dvl_max_mps", "m/s", 0.1f, 50.0f),
    CFG(dvl_timeout_s, "ins.dvl_timeout_s", "s", 0.01f, 3600.0f),
    CFG(depth_timeout_s, "ins.depth_timeout_s", "s", 0.01f, 3600.0f),
    CFG(heading_timeout_s, "ins.heading_timeout_s", "s", 0.01f, 3600.0f),
    CFG(reject_limit, "ins.reject_limit", "", 1.0f, 1e6f),
    CFG(dt_max_s, "ins.dt_max_s", "s", 1e-4f, 1.0f),
    CFG(align_samples, "ins.align_samples", "", 1.0f, 1e6f),
    CFG(var_min_att, "ins.var_min.att", "rad^2", 1e-14f, 1.0f),
    CFG(var_min_vel, "ins.var_min.vel", "m^2/s^2", 1e-14f, 1.0f),
    CFG(var_min_pos, "ins.var_min.pos", "m^2", 1e-14f, 1.0f),
    CFG(var_min_bg, "ins.var_min.gyro_bias", "rad^2/s^2", 1e-18f, 1e-2f),
    CFG(var_min_ba, "ins.var_min.accel_bias", "m^2/s^4", 1e-16f, 1.0f),
    CFG(var_max_att, "ins.var_max.att", "rad^2", 1e-6f, 10.0f),
    CFG(var_max_vel, "ins.var_max.vel", "m^2/s^2", 1e-6f, 1e4f),
    CFG(var_max_pos, "ins.var_max.pos", "m^2", 1e-6f, 1e8f),
    CFG(var_max_bg, "ins.var_max.gyro_bias", "rad^2/s^2", 1e-12f, 1.0f),
    CFG(var_max_ba, "ins.var_max.accel_bias", "m^2/s^4", 1e-10f, 100.0f),
    CFG(fdi_enable, "ins.fdi.enable", "", 0.0f, 1.0f),
    CFG(fdi_readmit_ratio, "ins.fdi.readmit_ratio", "", 1e-3f, 1.0f),
    CFG(fdi_dvl_freeze_n, "ins.fdi.dvl.freeze_n", "", 0.0f, 1e4f),
    CFG(fdi_dvl_freeze_tol, "ins.fdi.dvl.freeze_tol", "m/s", 0.0f, 1.0f),
    CFG(fdi_dvl_rate_max, "ins.fdi.dvl.rate_max", "m/s^2", 0.0f, 1e4f),
    CFG(fdi_dvl_fail_n, "ins.fdi.dvl.fail_n", "", 0.0f, 1e4f),
    CFG(fdi_dvl_readmit_n, "ins.fdi.dvl.readmit_n", "", 1.0f, 1e4f),
    CFG(fdi_depth_freeze_n, "ins.fdi.depth.freeze_n", "", 0.0f, 1e4f),
    CFG(fdi_depth_freeze_tol, "ins.fdi.depth.freeze_tol", "m", 0.0f, 10.0f),
    CFG(fdi_depth_rate_max, "ins.fdi.depth.rate_max", "m/s", 0.0f, 1e4f),
    CFG(fdi_depth_fail_n, "ins.fdi.depth.fail_n", "", 0.0f, 1e4f),
    CFG(fdi_depth_readmit_n, "ins.fdi.depth.readmit_n", "", 1.0f, 1e4f),
    CFG(fdi_depth_move_n, "ins.fdi.depth.move_n", "", 0.0f, 1e4f),
    CFG(fdi_depth_move_tol, "ins.fdi.depth.move_tol", "m", 1e-4f, 10.0f),
    CFG(fdi_depth_min_m, "ins.fdi.depth.min", "m", -1e4f, 1e5f),
    CFG(fdi_depth_max_m, "ins.fdi.depth.max", "m", -1e4f, 1e5f),
    CFG(fdi_heading_freeze_n, "ins.fdi.heading.freeze_n", "", 0.0f, 1e4f),
    CFG(fdi_heading_freeze_tol, "ins.fdi.heading.freeze_tol", "rad", 0.0f, 1.0f),
    CFG(fdi_heading_rate_max, "ins.fdi.heading.rate_max", "rad/s", 0.0f, 1e4f),
    CFG(fdi_heading_fail_n, "ins.fdi.heading.fail_n", "", 0.0f, 1e4f),
    CFG(fdi_heading_readmit_n, "ins.fdi.heading.readmit_n", "", 1.0f, 1e4f),
    CFG(fdi_imu_freeze_n, "ins.fdi.imu.freeze_n", "", 0.0f, 1e4f),
    CFG(fdi_imu_freeze_tol_gyro, "ins.fdi.imu.freeze_tol_gyro", "rad/s", 0.0f, 1.0f),
    CFG(fdi_imu_freeze_tol_accel, "ins.fdi.imu.freeze_tol_accel", "m/s^2", 0.0f, 10.0f),
    CFG(fdi_imu_rate_max_gyro, "ins.fdi.imu.rate_max_gyro", "rad/s^2", 0.0f, 1e6f),
    CFG(fdi_imu_rate_max_accel, "ins.fdi.imu.rate_max_accel", "m/s^3", 0.0f, 1e7f),
    CFG(fdi_imu_gyro_max, "ins.fdi.imu.gyro_max", "rad/s", 0.1f, 1e3f),
    CFG(fdi_imu_accel_max, "ins.fdi.imu.accel_max", "m/s^2", 1.0f, 1e4f),
    CFG(fdi_imu_fail_n, "ins.fdi.imu.fail_n", "", 0.0f, 1e5f),
    CFG(fdi_imu_readmit_n, "ins.fdi.imu.readmit_n", "", 1.0f, 1e5f),
    CFG(fdi_imu_timeout_s, "ins.fdi.imu.timeout_s", "s", 0.001f, 10.0f),
};

static const param_table ins_table = {ins_params, sizeof ins_params / sizeof ins_params[0]};

const param_table *ins_param_table(void) { return &ins_table; }

/* The defaults as one constant copied (a table of values in flash is smaller than a store
 * instruction and a literal per field: the board image's flash is nearly full). */
static const ins_config k_ins_default = {
    .aiding = 1.0f,
    .gravity_mps2 = 9.81f,
    .gyro_noise = 3.39e-4f,    /* ADIS16448 */
    .accel_noise = 4e-3f,
    .gyro_bias_rw = 3.88e-5f,
    .accel_bias_rw = 6e-3f,
    .init_sigma_tilt_rad = 0.0175f, /* 1 deg */
    .init_sigma_yaw_rad = 0.035f,   /* 2 deg */
    .init_sigma_vel_mps = 0.05f,
    .init_sigma_pos_m = 0.1f,
    .init_sigma_bg_rps = 0.0087f,   /* turn-on bias up to 0.5 deg/s: 1 sigma covers it */
    .init_sigma_ba_mps2 = 0.2f,     /* turn-on bias up to 0.196 m/s^2 */
    .dvl_sigma_mps = 0.005f,        /* A50: +-1 mm/s long term, a few mm/s per ping */
    .depth_sigma_m = 0.01f,         /* MS5837: 2 mm resolution; waves, density: margin */
    .heading_sigma_rad = 0.0175f,   /* 1 deg RMS */
    .gate_chi2 = 10.83f,            /* chi2(1) 99.9 % */
    .gate_chi2_dvl = 16.27f,        /* chi2(3) 99.9 % */
    .dvl_max_mps = 4.0f,            /* A50 rated 2 m/s, margin */
    .dvl_timeout_s = 5.0f,
    .depth_timeout_s = 5.0f,
    .heading_timeout_s = 5.0f,
    .reject_limit = 25.0f,
    .dt_max_s = 0.1f,
    .align_samples = 400.0f,        /* 2 s at 200 Hz */
    .var_min_att = 1e-10f,
    .var_min_vel = 1e-8f,
    .var_min_pos = 1e-8f,
    .var_min_bg = 1e-14f,
    .var_min_ba = 1e-10f,
    .var_max_att = 1.0f,
    .var_max_vel = 100.0f,
    .var_max_pos = 1e6f,
    .var_max_bg = 1e-2f,
    .var_max_ba = 1.0f,
    /* Fault detection (docs/nav.md section 10: each figure against the sensor's noise). */
    .fdi_enable = 1.0f,
    .fdi_readmit_ratio = 0.05f,     /* DVL: NIS < 0.8, scalars: NIS < 0.54 */
    .fdi_dvl_freeze_n = 3.0f,       /* 0.3 s at 10 Hz (0.4 s with the 10 Hz heartbeat) */
    .fdi_dvl_freeze_tol = 3e-4f,    /* noise 3 mm/s per axis; CAN resolution 0.5 mm/s */
    .fdi_dvl_rate_max = 10.0f,      /* ~1 g; noise differences 0.04 m/s^2 at 10 Hz */
    .fdi_dvl_fail_n = 5.0f,        /* 0.5 s */
    .fdi_dvl_readmit_n = 10.0f,     /* 1 s */
    .fdi_depth_freeze_n = 20.0f,    /* 1 s at 20 Hz: quantisation (2 mm) = noise (2 mm) */
    .fdi_depth_freeze_tol = 1e-4f,  /* below the 1 mm CAN resolution: exact repeats */
    .fdi_depth_rate_max = 2.0f,     /* twice the vehicle's heave speed */
    .fdi_depth_fail_n = 10.0f,     /* 0.5 s */
    .fdi_depth_readmit_n = 20.0f,   /* 1 s */
    .fdi_depth_move_n = 4.0f,       /* 5 equal samples (0.2 s) while the INS moved ... */
    .fdi_depth_move_tol = 0.012f,   /* ... 12 mm = 6 quanta, 4 noise sigmas of a difference */
    .fdi_depth_min_m = -2.0f,       /* above the surface: a wave, not a vehicle */
    .fdi_depth_max_m = 300.0f,      /* MS5837-30BA: 30 bar */
    .fdi_heading_freeze_n = 4.0f,   /* 0.4 s at 10 Hz (0.5 s with the 10 Hz heartbeat) */
    .fdi_heading_freeze_tol = 1.5e-4f, /* noise 1 deg = 0.017 rad; CAN resolution 1e-4 */
    .fdi_heading_rate_max = 3.0f,   /* noise differences 0.25 rad/s at 10 Hz */
    .fdi_heading_fail_n = 5.0f,
    .fdi_heading_readmit_n = 10.0f,
    .fdi_imu_freeze_n = 20.0f,      /* 0.1 s at 200 Hz */
    .fdi_imu_freeze_tol_gyro = 5e-5f,  /* noise 4.8e-3 rad/s; CAN resolution 1e-4 */
    .fdi_imu_freeze_tol_accel = 5e-4f, /* noise 0.057 m/s^2; CAN resolution 2e-3 */
    .fdi_imu_rate_max_gyro = 100.0f,   /* noise differences 1.4 rad/s^2 at 200 Hz */
    .fdi_imu_rate_max_accel = 2000.0f, /* noise differences 16 m/s^3 at 200 Hz */
    .fdi_imu_gyro_max = 17.45f,     /* ADIS16448: +-1000 deg/s */
    .fdi_imu_accel_max = 176.0f,    /* ADIS16448: +-18 g */
    .fdi_imu_fail_n = 10.0f,        /* 0.05 s */
    .fdi_imu_readmit_n = 200.0f,    /* 1 s */
    .fdi_imu_timeout_s = 0.2f,      /* 40 samples; above the node's 0.1 s sensor time-out,
                                       which reports the more specific cause first */
};

void ins_config_default(ins_config *c)
{
    if (c == NULL) {
        return;
    }
    *c = k_ins_default;
}

/* The detectors' limits from the configuration (counts rounded down). */
static void ins_fdi_limits(const ins_config *c, fdi_limits lim[INS_SENSOR_COUNT])
{
    memset(lim, 0, sizeof(fdi_limits) * INS_SENSOR_COUNT);
    fdi_limits *d = &lim[INS_SENSOR_DVL], *z = &lim[INS_SENSOR_DEPTH];
    fdi_limits *h = &lim[INS_SENSOR_HEADING], *m = &lim[INS_SENSOR_IMU];
    d->dim = 3u;
    d->freeze_n = (uint32_t)c->fdi_dvl_freeze_n;
    d->fail_n = (uint32_t)c->fdi_dvl_fail_n;
    d->readmit_n = (uint32_t)c->fdi_dvl_readmit_n;
    z->dim = 1u;
    z->freeze_n = (uint32_t)c->fdi_depth_freeze_n;
    z->fail_n = (uint32_t)c->fdi_depth_fail_n;
    z->readmit_n = (uint32_t)c->fdi_depth_readmit_n;
    z->freeze_tol[0] = c->fdi_depth_freeze_tol;
    z->rate_max[0] = c->fdi_depth_rate_max;
    z->move_n = (uint32_t)c->fdi_depth_move_n;
    z->move_tol = c->fdi_depth_move_tol;
    h->dim = 1u;
    h->wrap = true;
    h->freeze_n = (uint32_t)c->fdi_heading_freeze_n;
    h->fail_n = (uint32_t)c->fdi_heading_fail_n;
    h->readmit_n = (uint32_t)c->fdi_heading_readmit_n;
    h->freeze_tol[0] = c->fdi_heading_freeze_tol;
    h->rate_max[0] = c->fdi_heading_rate_max;
    m->dim = 6u;
    m->freeze_n = (uint32_t)c->fdi_imu_freeze_n;
    m->readmit_n = (uint32_t)c->fdi_imu_readmit_n;
    m->fail_n = (uint32_t)c->fdi_imu_fail_n;
    for (int i = 0; i < INS_SENSOR_COUNT; ++i) {
        lim[i].readmit_ratio = c->fdi_readmit_ratio;
    }
    for (int k = 0; k < 3; ++k) {
        d->freeze_tol[k] = c->fdi_dvl_freeze_tol;
        d->rate_max[k] = c->fdi_dvl_rate_max;
        m->freeze_tol[k] = c->fdi_imu_freeze_tol_gyro;
        m->freeze_tol[3 + k] = c->fdi_imu_freeze_tol_accel;
        m->rate_max[k] = c->fdi_imu_rate_max_gyro;
        m->rate_max[3 + k] = c->fdi_imu_rate_max_accel;
    }
}

/* isfinite() of newlib is a call to __fpclassifyf; one compare does it (NaN compares false,
 * +-inf is above FLT_MAX). The filter checks ~70 values a cycle. */
static bool ins_finite(float x) { return fabsf(x) <= FLT_MAX; }

static bool finite3(const float a[3])
{
    return ins_finite(a[0]) && ins_finite(a[1]) && ins_finite(a[2]);
}

static float sq(float x) { return x * x; }

/* The variance floors and ceilings (ins.var_min.*, ins.var_max.*) of the state blocks att,
 * vel, pos, bg, ba (INS_IX_* / 3): read from the configuration, not kept per state (RAM). */
static void ins_var_bounds(const ins_config *c, float lo[5], float hi[5])
{
    lo[0] = c->var_min_att;
    lo[1] = c->var_min_vel;
    lo[2] = c->var_min_pos;
    lo[3] = c->var_min_bg;
    lo[4] = c->var_min_ba;
    hi[0] = c->var_max_att;
    hi[1] = c->var_max_vel;
    hi[2] = c->var_max_pos;
    hi[3] = c->var_max_bg;
    hi[4] = c->var_max_ba;
}

int ins_init(ins_t *s, const ins_config *c)
{
    if (s == NULL || c == NULL) {
        return INS_EARG;
    }
    memset(s, 0, sizeof *s);
    if (param_validate(&ins_table, c, NULL) != PARAM_OK) {
        return INS_ECONFIG;
    }
    float lo[5], hi[5];
    ins_var_bounds(c, lo, hi);
    for (int b = 0; b < 5; ++b) {
        if (!(lo[b] < hi[b])) {
            return INS_ECONFIG;
        }
    }
    if (!(c->fdi_depth_min_m < c->fdi_depth_max_m)) {
        return INS_ECONFIG;
    }
    s->cfg = *c;
    s->aiding = c->aiding >= 0.5f;
    s->fdi_on = c->fdi_enable >= 0.5f;
    ins_fdi_limits(c, s->fdi_lim);
    s->q = quat_identity();
    s->health = INS_HEALTH_NOT_INIT;
    return 0;
}

static void ins_reset_cov(ins_t *s)
{
    const ins_config *c = &s->cfg;
    memset(s->P, 0, sizeof s->P);
    const float d[NX] = {sq(c->init_sigma_tilt_rad), sq(c->init_sigma_tilt_rad),
                         sq(c->init_sigma_yaw_rad),  sq(c->init_sigma_vel_mps),
                         sq(c->init_sigma_vel_mps),  sq(c->init_sigma_vel_mps),
                         sq(c->init_sigma_pos_m),    sq(c->init_sigma_pos_m),
                         sq(c->init_sigma_pos_m),    sq(c->init_sigma_bg_rps),
                         sq(c->init_sigma_bg_rps),   sq(c->init_sigma_bg_rps),
                         sq(c->init_sigma_ba_mps2),  sq(c->init_sigma_ba_mps2),
                         sq(c->init_sigma_ba_mps2)};
    float lo[5], hi[5];
    ins_var_bounds(c, lo, hi);
    for (int i = 0; i < NX; ++i) {
        const int b = i / 3;
        s->P[i][i] = fminf(fmaxf(d[i], lo[b]), hi[b]);
    }
}

void ins_set_state(ins_t *s, const float eta[6], const float vel_ned[3])
{
    if (s == NULL || eta == NULL || vel_ned == NULL) {
        return;
    }
    if (!finite3(eta) || !finite3(eta + 3) || !finite3(vel_ned)) {
        return;
    }
    const euler3f e = {eta[3], eta[4], eta[5]};
    s->q = quat_normalized(quat_from_euler(e));
    for (int k = 0; k < 3; ++k) {
        s->p[k] = eta[k];
        s->p_comp[k] = 0.0f;
        s->v[k] = vel_ned[k];
        s->bg[k] = 0.0f;
        s->ba[k] = 0.0f;
        s->rate[k] = 0.0f;
        s->seen[k] = false;
    }
    s->odo_z = 0.0f;
    ins_reset_cov(s);
    s->ready = true;
    s->reject_run = 0u;
    s->health = 0u;
    for (int i = 0; i < INS_SENSOR_COUNT; ++i) {
        fdi_reset(&s->fdi[i]);
    }
    memset(s->stats, 0, sizeof s->stats);
    s->imu_seen = false;
    s->imu_tick_seen = false;
    s->t_imu = 0.0f;
}

int ins_align_static(ins_t *s, const ins_imu_sample *imu, float heading_rad, float depth_m)
{
    if (s == NULL || imu == NULL) {
        return INS_EARG;
    }
    if (s->ready) {
        return 1;
    }
    if (!finite3(imu->gyro_rps) || !finite3(imu->accel_mps2) || !ins_finite(heading_rad) ||
        !ins_finite(depth_m)) {
        return 0;
    }
    const vec3f f = v3(imu->accel_mps2[0], imu->accel_mps2[1], imu->accel_mps2[2]);
    const vec3f w = v3(imu->gyro_rps[0], imu->gyro_rps[1], imu->gyro_rps[2]);
    if (fabsf(v3_norm(f) - s->cfg.gravity_mps2) > INS_ALIGN_ACC_TOL ||
        v3_norm(w) > INS_ALIGN_GYRO_TOL) {
        s->al_n = 0u; /* moving: start again */
        memset(s->al_f, 0, sizeof s->al_f);
        memset(s->al_w, 0, sizeof s->al_w);
        s->al_c = 0.0f;
        s->al_s = 0.0f;
        return 0;
    }
    for (int k = 0; k < 3; ++k) {
        s->al_f[k] += imu->accel_mps2[k];
        s->al_w[k] += imu->gyro_rps[k];
    }
    s->al_c += cosf(heading_rad);
    s->al_s += sinf(heading_rad);
    s->al_n++;
    if ((float)s->al_n < s->cfg.align_samples) {
        return 0;
    }
    const float inv = 1.0f / (float)s->al_n;
    const float fx = s->al_f[0] * inv, fy = s->al_f[1] * inv, fz = s->al_f[2] * inv;
    /* Static: f = -R^T [0, 0, g] = g [sin(theta), -sin(phi) cos(theta), -cos(phi) cos(theta)]. */
    const float eta[6] = {0.0f, 0.0f, depth_m, atan2f(-fy, -fz),
                          atan2f(fx, sqrtf(fy * fy + fz * fz)), atan2f(s->al_s, s->al_c)};
    const float v0[3] = {0.0f, 0.0f, 0.0f};
    float bg[3];
    for (int k = 0; k < 3; ++k) {
        bg[k] = s->al_w[k] * inv;
    }
    ins_set_state(s, eta, v0);
    memcpy(s->bg, bg, sizeof bg);
    return 1;
}

/* Position sums with Kahan compensation: a float32 position of ~1 km has an ulp of 6e-5 m,
 * the same order as a 200 Hz increment's low digits; compensation keeps the sum exact to
 * about 1e-7 relative over an hour (docs/nav.md, float32 numerics). */
static void ins_pos_add(ins_t *s, int k, float d)
{
    const float y = d - s->p_comp[k];
    const float t = s->p[k] + y;
    s->p_comp[k] = (t - s->p[k]) - y;
    s->p[k] = t;
}

/* Twice a cycle: the sum form of math/finite.h (16 values). */
static bool ins_state_finite(const ins_t *s)
{
    const float zq = s->q.w * 0.0f + s->q.x * 0.0f + s->q.y * 0.0f + s->q.z * 0.0f;
    return finite_z_ok(zq + finite_z(s->v, 3) + finite_z(s->p, 3) + finite_z(s->bg, 3) +
                       finite_z(s->ba, 3));
}

/* Symmetry is exact by construction (one triangle computed, mirrored). Diagonal: floors by
 * adding to the diagonal (keeps P PD); ceilings by scaling row and column i by
 * sqrt(max / P_ii), a congruence D P D that keeps P PD and the correlations unchanged. */
static void ins_cov_condition(ins_t *s)
{
    float lo[5], hi[5];
    ins_var_bounds(&s->cfg, lo, hi);
    for (int b = 0; b < 5; ++b) {
        const float vmin = lo[b], vmax = hi[b];
        const int i0 = 3 * b;
        const float p0 = s->P[i0][i0], p1 = s->P[i0 + 1][i0 + 1], p2 = s->P[i0 + 2][i0 + 2];
        /* The usual case (this runs twice a cycle): the block's three variances within the
         * bounds, six compares; NaN fails them, so the finite test is needed only outside. */
        if (p0 >= vmin && p0 <= vmax && p1 >= vmin && p1 <= vmax && p2 >= vmin && p2 <= vmax) {
            continue;
        }
        for (int i = i0; i < i0 + 3; ++i) {
            const float pii = s->P[i][i];
            if (!ins_finite(pii)) {
                s->health |= INS_HEALTH_NUMERIC;
                return;
            }
            if (pii < vmin) {
                s->P[i][i] = vmin;
            } else if (pii > vmax) {
                const float k = sqrtf(vmax / pii);
                for (int j = 0; j < NX; ++j) {
                    s->P[i][j] *= k;
                    s->P[j][i] *= k;
                }
                s->P[i][i] = vmax;
            } else {
                /* within bounds (a block's other variance was not) */
            }
        }
    }
}

/* The F of docs/nav.md, first order F = I + A dt, only its non-identity blocks:
 *   F[att][bg] = -R dt,  F[vel][att] = -[f_n x] dt,  F[vel][ba] = -R dt,  F[pos][vel] = I dt. */
typedef struct {
    float rd[3][3]; /* R dt */
    vec3f fd;       /* f_n dt: [f_n x] dt is its skew matrix, m3_skew(fd) */
    float dt;
} ins_fblk;

static void ins_make_fblk(const mat3f *r, vec3f fn, float dt, ins_fblk *b)
{
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            b->rd[i][j] = r->m[i][j] * dt;
        }
    }
    b->fd = v3_scale(fn, dt);
    b->dt = dt;
}

/* P <- F P F^T + Q with the block structure of F. With T(x) the att/vel/pos part of F x for a
 * 15-vector x (F's other rows are identity):
 *   T_att = x_att - R dt x_bg,  T_vel = x_vel - [f_n dt x] x_att - R dt x_ba,
 *   T_pos = x_pos + dt x_vel  (27 multiply-adds: the skew matrix has 6 non-zeros, not 9),
 * M = F P has rows 0..8 T(column c of P) = T(row c: P is symmetric) and rows 9..14 those of P,
 * and P' = M F^T has P'[i][0..8] = T(row i of M). P' is symmetric, so row i needs only the
 * blocks at or right of its own (att rows: att, vel, pos; vel rows: vel, pos; pos rows: pos):
 * 15 x 27 + 3 x (27 + 18 + 3) = 549 multiply-adds, the 3 x 3 blocks' entries kept in
 * registers (loaded once). Bit for bit the products and sums of the dense 3 x 3 block form
 * (the skew's zero products dropped: x + 0 = x). The bias-bias block is untouched. */
static void ins_cov_predict(ins_t *s, const ins_fblk *b)
{
    float (*P)[NX] = s->P;
    float (*M)[NX] = s->fp_scratch; /* rows 0..8 of F P; rows 9..14 equal those of P */
    const float r00 = b->rd[0][0], r01 = b->rd[0][1], r02 = b->rd[0][2];
    const float r10 = b->rd[1][0], r11 = b->rd[1][1], r12 = b->rd[1][2];
    const float r20 = b->rd[2][0], r21 = b->rd[2][1], r22 = b->rd[2][2];
    /* [f_n dt x] = [[0, -sz, sy], [sz, 0, -sx], [-sy, sx, 0]] (m3_skew) */
    const float sx = b->fd.x, sy = b->fd.y, sz = b->fd.z;
    const float dt = b->dt;
    for (int c = 0; c < NX; ++c) {
        const float *x = P[c];
        const float t0 = x[IA], t1 = x[IA + 1], t2 = x[IA + 2];
        const float v0 = x[IV], v1 = x[IV + 1], v2 = x[IV + 2];
        const float g0 = x[IG], g1 = x[IG + 1], g2 = x[IG + 2];
        const float a0 = x[IB], a1 = x[IB + 1], a2 = x[IB + 2];
        M[IA][c] = t0 - (r00 * g0 + r01 * g1 + r02 * g2);
        M[IA + 1][c] = t1 - (r10 * g0 + r11 * g1 + r12 * g2);
        M[IA + 2][c] = t2 - (r20 * g0 + r21 * g1 + r22 * g2);
        M[IV][c] = v0 - (sy * t2 - sz * t1) - (r00 * a0 + r01 * a1 + r02 * a2);
        M[IV + 1][c] = v1 - (sz * t0 - sx * t2) - (r10 * a0 + r11 * a1 + r12 * a2);
        M[IV + 2][c] = v2 - (sx * t1 - sy * t0) - (r20 * a0 + r21 * a1 + r22 * a2);
        M[IP][c] = x[IP] + dt * v0;
        M[IP + 1][c] = x[IP + 1] + dt * v1;
        M[IP + 2][c] = x[IP + 2] + dt * v2;
    }
    /* Rows from the last up: a pair (i, j) inside one block is written by both rows, and the
     * last write, row min(i, j)'s, is the upper triangle's value as in a row-by-row sweep. */
    for (int i = 8; i >= 0; --i) {
        const float *m = M[i];
        float *pr = P[i]; /* row i of P', and P[.][i] its mirror, column i */
        const float t0 = m[IA], t1 = m[IA + 1], t2 = m[IA + 2];
        const float v0 = m[IV], v1 = m[IV + 1], v2 = m[IV + 2];
        if (i < IV) {
            const float g0 = m[IG], g1 = m[IG + 1], g2 = m[IG + 2];
            pr[IA] = P[IA][i] = t0 - (r00 * g0 + r01 * g1 + r02 * g2);
            pr[IA + 1] = P[IA + 1][i] = t1 - (r10 * g0 + r11 * g1 + r12 * g2);
            pr[IA + 2] = P[IA + 2][i] = t2 - (r20 * g0 + r21 * g1 + r22 * g2);
        }
        if (i < IP) {
            const float a0 = m[IB], a1 = m[IB + 1], a2 = m[IB + 2];
            pr[IV] = P[IV][i] =
                v0 - (sy * t2 - sz * t1) - (r00 * a0 + r01 * a1 + r02 * a2);
            pr[IV + 1] = P[IV + 1][i] =
                v1 - (sz * t0 - sx * t2) - (r10 * a0 + r11 * a1 + r12 * a2);
            pr[IV + 2] = P[IV + 2][i] =
                v2 - (sx * t1 - sy * t0) - (r20 * a0 + r21 * a1 + r22 * a2);
        }
        pr[IP] = P[IP][i] = m[IP] + dt * v0;
        pr[IP + 1] = P[IP + 1][i] = m[IP + 1] + dt * v1;
        pr[IP + 2] = P[IP + 2][i] = m[IP + 2] + dt * v2;
        /* The bias columns: M's (F leaves them), mirrored. */
        pr[IG] = P[IG][i] = m[IG];
        pr[IG + 1] = P[IG + 1][i] = m[IG + 1];
        pr[IG + 2] = P[IG + 2][i] = m[IG + 2];
        pr[IB] = P[IB][i] = m[IB];
        pr[IB + 1] = P[IB + 1][i] = m[IB + 1];
        pr[IB + 2] = P[IB + 2][i] = m[IB + 2];
    }
}

static void ins_add_q(ins_t *s, float dt)
{
    const ins_config *c = &s->cfg;
    /* Q = G Qc G^T dt; R qc R^T = qc I for isotropic densities, so Q is diagonal. */
    const float qa = sq(c->gyro_noise) * dt;
    const float qv = sq(c->accel_noise) * dt;
    const float qg = sq(c->gyro_bias_rw) * dt;
    const float qb = sq(c->accel_bias_rw) * dt;
    for (int k = 0; k < 3; ++k) {
        s->P[IA + k][IA + k] += qa;
        s->P[IV + k][IV + k] += qv;
        s->P[IG + k][IG + k] += qg;
        s->P[IB + k][IB + k] += qb;
    }
}

static bool ins_imu_valid(const ins_t *s, const ins_imu_sample *imu, float dt_s)
{
    return finite3(imu->gyro_rps) && finite3(imu->accel_mps2) && ins_finite(dt_s) && dt_s > 0.0f &&
           dt_s <= s->cfg.dt_max_s;
}

/* ---- fault detection glue (nav/fdi.h; docs/nav.md section 10) ---- */

static const uint32_t k_fault_bit[INS_SENSOR_COUNT] = {
    INS_HEALTH_DVL_FAULT, INS_HEALTH_DEPTH_FAULT, INS_HEALTH_HEADING_FAULT, INS_HEALTH_IMU_FAULT};

static void ins_fdi_health(ins_t *s, int sensor)
{
    const bool bad = s->fdi[sensor].isolated || (sensor == INS_SENSOR_IMU && s->imu_silent);
    if (bad) {
        s->health |= k_fault_bit[sensor];
    } else {
        s->health &= ~k_fault_bit[sensor];
    }
}

/* motion: the INS's prediction of the sample's component 0 from the other sensors (used by the
 * depth's frozen-against-motion test: the vertical odometer). */
static uint32_t ins_fdi_sample(ins_t *s, int sensor, const float *z, float motion, float t_s,
                               bool in_range)
{
    return s->fdi_on
               ? fdi_sample(&s->fdi[sensor], &s->fdi_lim[sensor], z, motion, t_s, in_range)
               : FDI_OK;
}

static void ins_fdi_decide(ins_t *s, int sensor, uint32_t cause, bool tested, float ratio,
                           bool fused, float t_s)
{
    if (s->fdi_on) {
        (void)fdi_decide(&s->fdi[sensor], &s->fdi_lim[sensor], cause, tested, ratio, fused, t_s);
        ins_fdi_health(s, sensor);
    }
}

/* The sample must not be fused: the sensor is isolated, or this sample completes a frozen
 * run (it isolates the sensor). Its innovation is still computed (KFU_MODE_TEST):
 * re-admission needs it. A single out-of-rate sample still meets the gate like any other (the
 * one after a spike steps back and is good); it only counts towards fail_n. */
static bool ins_fdi_hold(const ins_t *s, int sensor, uint32_t cause)
{
    return s->fdi_on && (s->fdi[sensor].isolated || cause == FDI_FROZEN);
}

/* IMU checks before a strapdown step; false: skip the sample (out of range, implausible). */
static bool ins_fdi_imu(ins_t *s, const ins_imu_sample *imu, float dt_s)
{
    s->imu_seen = true;
    if (!s->fdi_on) {
        return true;
    }
    s->t_imu += dt_s;
    const float z[6] = {imu->gyro_rps[0],   imu->gyro_rps[1],   imu->gyro_rps[2],
                        imu->accel_mps2[0], imu->accel_mps2[1], imu->accel_mps2[2]};
    bool in_range = true;
    for (int k = 0; k < 3; ++k) {
        in_range = in_range && fabsf(z[k]) <= s->cfg.fdi_imu_gyro_max &&
                   fabsf(z[3 + k]) <= s->cfg.fdi_imu_accel_max;
    }
    const uint32_t cause = fdi_sample(&s->fdi[INS_SENSOR_IMU], &s->fdi_lim[INS_SENSOR_IMU], z, 0.0f,
                                      s->t_imu, in_range);
    ins_fdi_decide(s, INS_SENSOR_IMU, cause, false, 0.0f, cause == FDI_OK, s->t_imu);
    if (cause == FDI_RANGE || cause == FDI_RATE) {
        s->imu_bad++;
        return false;
    }
    return true; /* a frozen IMU is still integrated: there is nothing else; flagged */
}

void ins_predict(ins_t *s, const ins_imu_sample *imu, float dt_s)
{
    if (s == NULL || imu == NULL || !s->ready || (s->health & INS_HEALTH_NUMERIC) != 0u) {
        return;
    }
    if (!ins_imu_valid(s, imu, dt_s)) {
        s->imu_bad++;
        s->health |= INS_HEALTH_IMU_BAD;
        return;
    }
    s->health &= ~INS_HEALTH_IMU_BAD;
    if (!ins_fdi_imu(s, imu, dt_s)) {
        return;
    }
    const vec3f w = v3(imu->gyro_rps[0] - s->bg[0], imu->gyro_rps[1] - s->bg[1],
                       imu->gyro_rps[2] - s->bg[2]);
    const vec3f f = v3(imu->accel_mps2[0] - s->ba[0], imu->accel_mps2[1] - s->ba[1],
                       imu->accel_mps2[2] - s->ba[2]);
    s->rate[0] = w.x;
    s->rate[1] = w.y;
    s->rate[2] = w.z;
    const mat3f r = rot_from_quat(s->q);
    const vec3f fn = m3_mul_v(&r, f);
    /* Specific force rotated with the mid-step attitude, R(q_mid) f ~ R (f + dt/2 w x f):
     * removes the first-order sculling of a rotating vehicle. */
    const vec3f fm = v3_add(f, v3_scale(v3_cross(w, f), 0.5f * dt_s));
    const vec3f an = v3_add(m3_mul_v(&r, fm), v3(0.0f, 0.0f, s->cfg.gravity_mps2));
    const float v1[3] = {s->v[0] + an.x * dt_s, s->v[1] + an.y * dt_s, s->v[2] + an.z * dt_s};
    /* The vertical odometer (the depth's frozen test): the integrated velocity only, so a
     * frozen depth being fused does not drag it along as it drags p_z. Its value is the net
     * vertical travel (bounded by the depth range and the velocity error), so float32 keeps
     * it to < 1e-4 m. */
    s->odo_z += 0.5f * (s->v[2] + v1[2]) * dt_s;
    for (int k = 0; k < 3; ++k) {
        ins_pos_add(s, k, 0.5f * (s->v[k] + v1[k]) * dt_s); /* trapezoid */
        s->v[k] = v1[k];
    }
    s->q = quat_normalized(quat_mul(s->q, quat_from_rotvec(v3_scale(w, dt_s))));

    ins_fblk b;
    ins_make_fblk(&r, fn, dt_s, &b);
    ins_cov_predict(s, &b);
    ins_add_q(s, dt_s);
    ins_cov_condition(s);
    if (!ins_state_finite(s)) {
        s->health |= INS_HEALTH_NUMERIC;
    }
}

/* ---- measurement updates ---- */

/* Feedback of dx into the nominal state (Fig. 2), then dx is discarded (reset). The reset
 * Jacobian I - [dtheta/2 x] of the attitude block is neglected (dtheta ~ 1e-3 rad per update). */
static void ins_inject(ins_t *s, const float dx[NX])
{
    const quatf dq = quat_from_rotvec(v3(dx[IA], dx[IA + 1], dx[IA + 2]));
    s->q = quat_normalized(quat_mul(dq, s->q)); /* NED-frame error: left multiplication */
    for (int k = 0; k < 3; ++k) {
        s->v[k] += dx[IV + k];
        ins_pos_add(s, k, dx[IP + k]);
        s->bg[k] += dx[IG + k];
        s->ba[k] += dx[IB + k];
    }
}

/* Common entry checks; returns -1 when the update may proceed, else the outcome. */
static int ins_pre_update(ins_t *s, int sensor, bool finite, float t_s)
{
    if (!s->ready || (s->health & INS_HEALTH_NUMERIC) != 0u) {
        return INS_REJECTED_NOT_READY;
    }
    if (!finite || !ins_finite(t_s)) {
        s->rejected[sensor]++;
        return INS_REJECTED_NONFINITE;
    }
    return -1;
}

static void ins_arrived(ins_t *s, int sensor, float t_s)
{
    s->last_t[sensor] = t_s;
    s->seen[sensor] = true;
}

typedef char ins_scratch_holds_the_update[(KFU_MAX_STACK < 9) ? 1 : -1]; /* rows 0..4, 8 */

/* One aiding sample on its way through the cycle's stacked update; its rows and innovations
 * (h, y) point into the cycle's pool (KFU_MAX_STACK rows: the board's stack is small). */
typedef struct {
    int sensor;
    uint32_t cause; /* fdi_sample's verdict */
    bool hold;      /* statistics only: isolated, or the sample completes a frozen run */
    kfu_row *h;
    float *y;
} ins_sample;

static void ins_block(kfu_block *b, ins_sample *q, int m, float r, float gate, kfu_mode mode,
                      kfu_stats *st)
{
    b->h = q->h;
    b->m = m;
    b->y = q->y;
    b->r = r;
    b->gate = gate;
    b->mode = mode;
    b->st = st;
    b->rc = KFU_EARG;
}

/* Rows are filled element by element (n is 1 to 3: cheaper than two library calls). */
static void ins_set_row(kfu_row *h, int n, const uint8_t *idx, const float *val)
{
    h->n = (uint8_t)n;
    for (int k = 0; k < n; ++k) {
        h->idx[k] = idx[k];
        h->val[k] = val[k];
    }
}

/* DVL rows in NED axes. The sensor measures z = R_t^T v_t + n (body axes), with
 * H = [R^T [v x], R^T, 0, 0, 0] (docs/nav.md section 5): two 3x3 blocks, 6 non-zeros a row.
 * Rotating the sample to NED, R z = v + [v x] dtheta + dv + R n, gives H_n = [[v x], I, 0, 0, 0]
 * with 3 non-zeros a row (two attitude, one velocity), and the same noise: R (sigma^2 I) R^T =
 * sigma^2 I (ins.dvl_sigma_mps is per axis, so isotropic). The NIS is frame-invariant
 * (y_n^T S_n^-1 y_n = y^T S^-1 y), so the gate is the same; only rounding differs. */
static void ins_dvl_rows(const float v[3], kfu_row h[3])
{
    static const uint8_t idx[3][3] = {{IA + 1, IA + 2, IV},
                                      {IA, IA + 2, IV + 1},
                                      {IA, IA + 1, IV + 2}};
    const float val[3][3] = {{-v[2], v[1], 1.0f}, {v[2], -v[0], 1.0f}, {-v[1], v[0], 1.0f}};
    for (int i = 0; i < 3; ++i) {
        ins_set_row(&h[i], 3, idx[i], val[i]);
    }
}

/* A sample that stops before the update (range, aiding off): the fault detection still sees
 * it, without a test ratio. */
static int ins_stop(ins_t *s, int sensor, uint32_t cause, float t_s, int outcome)
{
    if (outcome != INS_REJECTED_DISABLED) {
        s->rejected[sensor]++;
    }
    ins_fdi_decide(s, sensor, cause, false, 0.0f, false, t_s);
    return outcome;
}

/* The checks every aiding sample passes first: finite, the fault detection's sample checks,
 * range, arrival (time-outs), aiding on. Returns -1 when the sample goes on to the update
 * (*cause: fdi_sample's verdict), else its outcome. */
static int ins_admit(ins_t *s, int sensor, bool finite, const float *z, float motion,
                     bool in_range, float t_s, uint32_t *cause)
{
    const int pre = ins_pre_update(s, sensor, finite, t_s);
    if (pre >= 0) {
        return pre;
    }
    *cause = ins_fdi_sample(s, sensor, z, motion, t_s, in_range);
    if (!in_range) {
        return ins_stop(s, sensor, *cause, t_s, INS_REJECTED_RANGE);
    }
    ins_arrived(s, sensor, t_s);
    return s->aiding ? -1 : ins_stop(s, sensor, *cause, t_s, INS_REJECTED_DISABLED);
}

/* DVL: boundary checks, fault detection, the NED rows and innovation. Returns the outcome when
 * the sample stops here, -1 when it goes to the update (q, b filled). */
static int ins_prep_dvl(ins_t *s, const float v_body_mps[3], const mat3f *r, float t_s,
                        ins_sample *q, kfu_block *b)
{
    const float *z = v_body_mps;
    const bool in_range = sq(z[0]) + sq(z[1]) + sq(z[2]) <= sq(s->cfg.dvl_max_mps);
    uint32_t cause = FDI_OK;
    const int pre =
        ins_admit(s, INS_SENSOR_DVL, finite3(z), z, 0.0f, in_range, t_s, &cause);
    if (pre >= 0) {
        return pre;
    }
    const vec3f zn = m3_mul_v(r, v3(z[0], z[1], z[2])); /* the sample in NED axes */
    q->sensor = INS_SENSOR_DVL;
    q->cause = cause;
    q->y[0] = zn.x - s->v[0];
    q->y[1] = zn.y - s->v[1];
    q->y[2] = zn.z - s->v[2];
    ins_dvl_rows(s->v, q->h);
    /* 3-dof gate on the whole vector, then the vector update (equal to three sequential scalar
     * updates: R is diagonal). After ins.reject_limit rejections in a row the sample is applied
     * ungated: a consistent DVL disagreeing for that long means the INS has diverged (e.g. a
     * coast with biases beyond the prior), not the DVL; without this a diverged filter rejects
     * every sample and never recovers. The fault detection tells the two apart by whether the
     * DVL had been fused before (nav/fdi.h). */
    q->hold = ins_fdi_hold(s, INS_SENSOR_DVL, cause);
    const bool force = s->reject_run >= (uint32_t)s->cfg.reject_limit;
    const kfu_mode mode = q->hold ? KFU_MODE_TEST : (force ? KFU_MODE_FORCE : KFU_MODE_GATED);
    ins_block(b, q, 3, sq(s->cfg.dvl_sigma_mps), s->cfg.gate_chi2_dvl, mode,
              &s->stats[INS_SENSOR_DVL]);
    return -1;
}

/* The DVL after the update: fault decision, the reject-limit bookkeeping, the outcome. */
static int ins_done_dvl(ins_t *s, const ins_sample *q, int rc, float t_s)
{
    const float ratio = s->stats[INS_SENSOR_DVL].test_ratio;
    ins_fdi_decide(s, INS_SENSOR_DVL, q->cause, rc != KFU_SINGULAR, ratio, rc == KFU_APPLIED,
                   t_s);
    if (rc == KFU_SINGULAR) {
        s->rejected[INS_SENSOR_DVL]++;
        return INS_REJECTED_GEOMETRY;
    }
    if (q->hold) {
        s->rejected[INS_SENSOR_DVL]++;
        return INS_REJECTED_FAULT;
    }
    if (ratio <= 1.0f) {
        s->reject_run = 0u;
        s->health &= ~INS_HEALTH_DVL_REJECTING;
    } else if (rc == KFU_APPLIED) {
        s->health |= INS_HEALTH_DVL_REJECTING; /* forced */
    } else {
        s->rejected[INS_SENSOR_DVL]++;
        if (++s->reject_run >= (uint32_t)s->cfg.reject_limit) {
            s->health |= INS_HEALTH_DVL_REJECTING;
        }
        return INS_REJECTED_GATE;
    }
    return INS_ACCEPTED;
}

/* Scalar sensor: the 1-dof gate of ins.gate_chi2 (statistics only while the fault detection
 * holds it back). */
static void ins_scalar_block(ins_t *s, int sensor, uint32_t cause, float r, ins_sample *q,
                             kfu_block *b)
{
    q->sensor = sensor;
    q->cause = cause;
    q->hold = ins_fdi_hold(s, sensor, cause);
    ins_block(b, q, 1, r, s->cfg.gate_chi2, q->hold ? KFU_MODE_TEST : KFU_MODE_GATED,
              &s->stats[sensor]);
}

static int ins_done_scalar(ins_t *s, const ins_sample *q, int rc, float t_s)
{
    const int sensor = q->sensor;
    ins_fdi_decide(s, sensor, q->cause, rc != KFU_SINGULAR, s->stats[sensor].test_ratio,
                   rc == KFU_APPLIED, t_s);
    if (rc == KFU_APPLIED) {
        return INS_ACCEPTED;
    }
    s->rejected[sensor]++;
    if (rc == KFU_SINGULAR) {
        return INS_REJECTED_GEOMETRY;
    }
    return q->hold ? INS_REJECTED_FAULT : INS_REJECTED_GATE;
}

static int ins_prep_depth(ins_t *s, float depth_m, float t_s, ins_sample *q, kfu_block *b)
{
    const bool in_range = !s->fdi_on ||
                          (depth_m >= s->cfg.fdi_depth_min_m && depth_m <= s->cfg.fdi_depth_max_m);
    uint32_t cause = FDI_OK;
    const int pre = ins_admit(s, INS_SENSOR_DEPTH, ins_finite(depth_m), &depth_m, s->odo_z,
                              in_range, t_s, &cause);
    if (pre >= 0) {
        return pre;
    }
    static const uint8_t idx[1] = {IP + 2}; /* z = p_z: one non-zero */
    static const float one[1] = {1.0f};
    ins_set_row(&q->h[0], 1, idx, one);
    q->y[0] = depth_m - s->p[2];
    ins_scalar_block(s, INS_SENSOR_DEPTH, cause, sq(s->cfg.depth_sigma_m), q, b);
    return -1;
}

/* psi = atan2(R10, R00); with R_true = (I + [dtheta x]) R:
 *   dpsi = [-R00 R20, -R10 R20, R00^2 + R10^2] dtheta / (R00^2 + R10^2). Three non-zeros. */
static bool ins_heading_row(const mat3f *r, kfu_row *h)
{
    const float d = sq(r->m[0][0]) + sq(r->m[1][0]);
    if (!(d > INS_HEADING_MIN_COS2)) {
        return false;
    }
    static const uint8_t idx[3] = {IA, IA + 1, IA + 2};
    const float val[3] = {-r->m[0][0] * r->m[2][0] / d, -r->m[1][0] * r->m[2][0] / d, 1.0f};
    ins_set_row(h, 3, idx, val);
    return true;
}

static int ins_prep_heading(ins_t *s, float psi_rad, const mat3f *r, float t_s, ins_sample *q,
                            kfu_block *b)
{
    /* Every finite angle is in range once wrapped: no range test for heading. */
    uint32_t cause = FDI_OK;
    const int pre = ins_admit(s, INS_SENSOR_HEADING, ins_finite(psi_rad), &psi_rad, 0.0f, true,
                              t_s, &cause);
    if (pre >= 0) {
        return pre;
    }
    if (!ins_heading_row(r, &q->h[0])) {
        return ins_stop(s, INS_SENSOR_HEADING, cause, t_s, INS_REJECTED_GEOMETRY);
    }
    const float psi_hat = atan2f(r->m[1][0], r->m[0][0]);
    q->y[0] = angle_wrap_pi(angle_wrap_pi(psi_rad) - psi_hat);
    ins_scalar_block(s, INS_SENSOR_HEADING, cause, sq(s->cfg.heading_sigma_rad), q, b);
    return -1;
}

int ins_update_aiding(ins_t *s, const ins_aiding *a, float t_s, int out[3])
{
    if (s == NULL || a == NULL || out == NULL) {
        return INS_EARG;
    }
    for (int i = 0; i < 3; ++i) {
        out[i] = INS_NO_SAMPLE;
    }
    const mat3f r = rot_from_quat(s->q); /* DVL and heading rows */
    ins_sample q[3];
    kfu_block b[3];
    kfu_row rows[KFU_MAX_STACK];
    float y[KFU_MAX_STACK];
    const int first[3] = {0, 3, 4}; /* DVL rows 0..2, depth 3, heading 4 */
    for (int i = 0; i < 3; ++i) {
        q[i].h = &rows[first[i]];
        q[i].y = &y[first[i]];
    }
    int nb = 0;
    if (a->dvl != NULL) {
        out[INS_SENSOR_DVL] = ins_prep_dvl(s, a->dvl, &r, t_s, &q[nb], &b[nb]);
        nb += (out[INS_SENSOR_DVL] < 0) ? 1 : 0;
    }
    if (a->depth != NULL) {
        out[INS_SENSOR_DEPTH] = ins_prep_depth(s, *a->depth, t_s, &q[nb], &b[nb]);
        nb += (out[INS_SENSOR_DEPTH] < 0) ? 1 : 0;
    }
    if (a->heading != NULL) {
        out[INS_SENSOR_HEADING] = ins_prep_heading(s, *a->heading, &r, t_s, &q[nb], &b[nb]);
        nb += (out[INS_SENSOR_HEADING] < 0) ? 1 : 0;
    }
    if (nb == 0) {
        return 0;
    }
    /* One update for the cycle (nav/kf_update.h): each sample gated after the ones before it,
     * one downdate of P, one feedback and conditioning. */
    /* dx in the scratch's last row (the update uses rows 0..KFU_MAX_STACK-1): off the stack. */
    float *dx = s->fp_scratch[8];
    if (kfu_update_stacked(s->P, b, nb, dx, s->fp_scratch) > 0) {
        ins_inject(s, dx);
        ins_cov_condition(s);
        if (!ins_state_finite(s)) {
            s->health |= INS_HEALTH_NUMERIC;
        }
    }
    for (int k = 0; k < nb; ++k) {
        const int sensor = q[k].sensor;
        if (b[k].rc == KFU_APPLIED) {
            s->accepted[sensor]++;
        }
        out[sensor] = (sensor == INS_SENSOR_DVL) ? ins_done_dvl(s, &q[k], b[k].rc, t_s)
                                                 : ins_done_scalar(s, &q[k], b[k].rc, t_s);
    }
    return 0;
}

int ins_update_dvl(ins_t *s, const float v_body_mps[3], float t_s)
{
    const ins_aiding a = {v_body_mps, NULL, NULL};
    int out[3];
    return (v_body_mps == NULL || ins_update_aiding(s, &a, t_s, out) < 0) ? INS_EARG
                                                                          : out[INS_SENSOR_DVL];
}

int ins_update_depth(ins_t *s, float depth_m, float t_s)
{
    const ins_aiding a = {NULL, &depth_m, NULL};
    int out[3];
    return (ins_update_aiding(s, &a, t_s, out) < 0) ? INS_EARG : out[INS_SENSOR_DEPTH];
}

int ins_update_heading(ins_t *s, float psi_rad, float t_s)
{
    const ins_aiding a = {NULL, NULL, &psi_rad};
    int out[3];
    return (ins_update_aiding(s, &a, t_s, out) < 0) ? INS_EARG : out[INS_SENSOR_HEADING];
}

void ins_tick(ins_t *s, float t_s)
{
    if (s == NULL || !s->ready || !ins_finite(t_s)) {
        return;
    }
    const float tmo[3] = {s->cfg.dvl_timeout_s, s->cfg.depth_timeout_s,
                          s->cfg.heading_timeout_s};
    const uint32_t bit[3] = {INS_HEALTH_DVL_TIMEOUT, INS_HEALTH_DEPTH_TIMEOUT,
                             INS_HEALTH_HEADING_TIMEOUT};
    for (int i = 0; i < 3; ++i) {
        if (!s->seen[i]) {
            ins_arrived(s, i, t_s); /* the clock starts at the first tick */
        }
        if (t_s - s->last_t[i] > tmo[i]) {
            s->health |= bit[i];
            /* After silence the filter may have drifted from the sensor: a disagreement is
             * no longer evidence against the sensor until it has been fused again. */
            s->fdi[i].armed = false;
        } else {
            s->health &= ~bit[i];
        }
    }
    if (s->fdi_on) {
        /* IMU silence: no ins_predict between ticks for ins.fdi.imu.timeout_s. */
        if (s->imu_seen || !s->imu_tick_seen) {
            s->t_imu_tick = t_s;
            s->imu_tick_seen = true;
            s->imu_seen = false;
        }
        s->imu_silent = t_s - s->t_imu_tick > s->cfg.fdi_imu_timeout_s;
        ins_fdi_health(s, INS_SENSOR_IMU);
    }
}

int ins_get_sensor_status(const ins_t *s, int sensor, ins_sensor_status *out)
{
    if (s == NULL || out == NULL || sensor < 0 || sensor >= INS_SENSOR_COUNT) {
        return INS_EARG;
    }
    memset(out, 0, sizeof *out);
    const fdi_state *f = &s->fdi[sensor];
    bool silent;
    if (sensor == INS_SENSOR_IMU) {
        silent = s->imu_silent;
    } else {
        const uint32_t tmo[3] = {INS_HEALTH_DVL_TIMEOUT, INS_HEALTH_DEPTH_TIMEOUT,
                                 INS_HEALTH_HEADING_TIMEOUT};
        silent = (s->health & tmo[sensor]) != 0u;
        const kfu_stats *st = &s->stats[sensor];
        for (int k = 0; k < 3; ++k) {
            out->innov[k] = st->innov[k];
            out->innov_var[k] = st->innov_var[k];
        }
        out->test_ratio = st->test_ratio;
        out->isolated = f->isolated;
    }
    out->cause = f->isolated ? f->cause : (silent ? INS_FAULT_SILENCE : INS_FAULT_NONE);
    out->healthy = out->cause == INS_FAULT_NONE;
    out->isolations = f->isolations;
    out->t_fault_s = f->t_fault;
    return 0;
}

void ins_get_output(const ins_t *s, ins_output *out)
{
    if (s == NULL || out == NULL) {
        return;
    }
    const mat3f r = rot_from_quat(s->q);
    const euler3f e = euler_from_rot(&r); /* = euler_from_quat(q), R formed once */
    const vec3f vb = m3_mul_tv(&r, v3(s->v[0], s->v[1], s->v[2]));
    out->eta[0] = s->p[0];
    out->eta[1] = s->p[1];
    out->eta[2] = s->p[2];
    out->eta[3] = e.phi;
    out->eta[4] = e.theta;
    out->eta[5] = e.psi;
    out->nu[0] = vb.x;
    out->nu[1] = vb.y;
    out->nu[2] = vb.z;
    for (int k = 0; k < 3; ++k) {
        out->nu[3 + k] = s->rate[k];
        out->vel_ned[k] = s->v[k];
        out->gyro_bias[k] = s->bg[k];
        out->accel_bias[k] = s->ba[k];
        out->accepted[k] = s->accepted[k];
        out->rejected[k] = s->rejected[k];
    }
    for (int i = 0; i < NX; ++i) {
        out->var_diag[i] = s->P[i][i];
    }
    out->health = s->health;
}

bool ins_healthy(const ins_t *s) { return s != NULL && s->health == 0u; }

void ins_transition_matrix(const ins_t *s, const ins_imu_sample *imu, float dt_s,
                           float f_out[INS_NX * INS_NX])
{
    if (s == NULL || imu == NULL || f_out == NULL) {
        return;
    }
    const vec3f f = v3(imu->accel_mps2[0] - s->ba[0], imu->accel_mps2[1] - s->ba[1],
                       imu->accel_mps2[2] - s->ba[2]);
    const mat3f r = rot_from_quat(s->q);
    ins_fblk b;
    ins_make_fblk(&r, m3_mul_v(&r, f), dt_s, &b);
    const mat3f sd = m3_skew(b.fd); /* [f_n x] dt */
    matn_identity(f_out, NX);
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            f_out[(IA + i) * NX + IG + j] = -b.rd[i][j];
            f_out[(IV + i) * NX + IA + j] = -sd.m[i][j];
            f_out[(IV + i) * NX + IB + j] = -b.rd[i][j];
        }
        f_out[(IP + i) * NX + IV + i] = dt_s;
    }
}

int ins_measurement_jacobians(const ins_t *s, float h_dvl[3 * INS_NX], float h_depth[INS_NX],
                              float h_heading[INS_NX])
{
    if (s == NULL || h_dvl == NULL || h_depth == NULL || h_heading == NULL) {
        return INS_EARG;
    }
    memset(h_dvl, 0, sizeof h_dvl[0] * 3u * NX);
    memset(h_depth, 0, NX * sizeof h_depth[0]);
    memset(h_heading, 0, NX * sizeof h_heading[0]);
    const mat3f r = rot_from_quat(s->q);
    /* Body-axis rows H = [R^T [v x], R^T, 0, 0, 0]: row i of R^T [v x] is (c_i x v)^T, c_i
     * the i-th column of R (the update uses the rotated form, ins_dvl_rows). */
    const vec3f vn = v3(s->v[0], s->v[1], s->v[2]);
    for (int i = 0; i < 3; ++i) {
        const vec3f ci = v3(r.m[0][i], r.m[1][i], r.m[2][i]);
        const vec3f a = v3_cross(ci, vn);
        const float row[6] = {a.x, a.y, a.z, ci.x, ci.y, ci.z};
        for (int k = 0; k < 3; ++k) {
            h_dvl[i * NX + IA + k] = row[k];
            h_dvl[i * NX + IV + k] = row[3 + k];
        }
    }
    h_depth[IP + 2] = 1.0f;
    kfu_row hh;
    if (ins_heading_row(&r, &hh)) {
        for (unsigned k = 0; k < hh.n; ++k) {
            h_heading[hh.idx[k]] = hh.val[k];
        }
    }
    return 0;
}

void ins_get_covariance(const ins_t *s, float p_out[INS_NX * INS_NX])
{
    if (s == NULL || p_out == NULL) {
        return;
    }
    memcpy(p_out, s->P, sizeof s->P);
}

quatf ins_get_quat(const ins_t *s) { return (s == NULL) ? quat_identity() : s->q; }
