/*
 * rovplant sensors: IMU, DVL, depth and heading sampled from the state at their own rates,
 * with seeded deterministic noise, biases and dropouts (rovplant_poll_sensors() of
 * rovplant.h). The noise model and its figures are in docs/plant.md.
 */
#include "plant_internal.h"

#include <math.h>
#include <string.h>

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
/* Sensors.                                                                                    */

static void sample_imu(rovplant *p)
{
    const plant_cfg *c = &p->cfg;
    double dx[NX], r[9], a[3], tmp[3], tmp2[3];
    const double *v = &p->x[7];
    const double *w = &p->x[10];
    const double *wd = &dx[10];
    plant_deriv(p, p->t, p->x, &p->last_in, dx);
    if (p->last_in.mode == IN_VOLTS) {
        memcpy(p->stage1, dx, sizeof p->stage1); /* the next step's first stage (rk4) */
        p->stage1_ok = 1;
    }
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

void plant_sample_due(rovplant *p)
{
    for (int s = 0; s < S_COUNT; ++s) {
        const double rate = p->d.rate[s];
        /* Due when t * rate reaches the next sample index. The same tolerance (in samples)
         * decides "due" and the next index, so a time a hair below a sample instant can never
         * re-arm the index it just sampled (which once doubled the IMU rate from t = 41 s). */
        const double tol = 1e-6;
        if (!(rate > 0.0) || p->t * rate + tol < p->next_d[s]) {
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
        p->next_d[s] = (double)p->next_n[s];
    }
}

void plant_sensors_reset(rovplant *p, uint64_t seed)
{
    const plant_cfg *c = &p->cfg;
    for (int s = 0; s < S_COUNT; ++s) {
        prng_seed(&p->rng[s], seed, (uint64_t)s + 1u);
        p->next_n[s] = 1u;
        p->next_d[s] = 1.0;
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
