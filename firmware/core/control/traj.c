#include "control/traj.h"

#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <string.h>

#include "math/angle.h"

#define TRAJ_OFF(m) offsetof(traj_config, m)
#define TRAJ_WPOFF(i, j) (offsetof(traj_config, wp) + sizeof(float) * (size_t)(4 * (i) + (j)))
#define TRAJ_WP(i)                                                                  \
    {"traj.wp." #i ".x", "m", TRAJ_WPOFF(i, 0), -1e4f, 1e4f},                       \
        {"traj.wp." #i ".y", "m", TRAJ_WPOFF(i, 1), -1e4f, 1e4f},                   \
        {"traj.wp." #i ".z", "m", TRAJ_WPOFF(i, 2), -1e4f, 1e4f},                   \
        {"traj.wp." #i ".psi", "rad", TRAJ_WPOFF(i, 3), -2.0f * ROV_PI_F, 2.0f * ROV_PI_F}

static const param_desc k_traj_desc[] = {
    {"traj.kind", "", TRAJ_OFF(kind), 0.0f, 3.0f},
    {"traj.ramp_s", "s", TRAJ_OFF(ramp_s), 0.1f, 120.0f},
    {"traj.blend_s", "s", TRAJ_OFF(blend_s), 0.0f, 120.0f},
    {"traj.helix.radius", "m", TRAJ_OFF(helix_radius_m), 0.0f, 100.0f},
    {"traj.helix.period", "s", TRAJ_OFF(helix_period_s), 1.0f, 3600.0f},
    {"traj.helix.vz", "m/s", TRAJ_OFF(helix_vz_mps), -2.0f, 2.0f},
    {"traj.helix.dir", "", TRAJ_OFF(helix_dir), -1.0f, 1.0f},
    {"traj.helix.heading_mode", "", TRAJ_OFF(helix_heading_mode), 0.0f, 1.0f},
    {"traj.square.side", "m", TRAJ_OFF(square_side_m), 0.01f, 1000.0f},
    {"traj.square.speed", "m/s", TRAJ_OFF(square_speed_mps), 0.01f, 2.0f},
    {"traj.square.dir", "", TRAJ_OFF(square_dir), -1.0f, 1.0f},
    {"traj.square.laps", "", TRAJ_OFF(square_laps), 1.0f, (float)TRAJ_MAX_LAPS},
    {"traj.square.heading_mode", "", TRAJ_OFF(square_heading_mode), 0.0f, 1.0f},
    {"traj.hold.dx", "m", TRAJ_OFF(hold_dx_m), -1000.0f, 1000.0f},
    {"traj.hold.dy", "m", TRAJ_OFF(hold_dy_m), -1000.0f, 1000.0f},
    {"traj.hold.dz", "m", TRAJ_OFF(hold_dz_m), -1000.0f, 1000.0f},
    {"traj.hold.dpsi", "rad", TRAJ_OFF(hold_dpsi_rad), -ROV_PI_F, ROV_PI_F},
    {"traj.hold.ramp_s", "s", TRAJ_OFF(hold_ramp_s), 0.0f, 600.0f},
    {"traj.wp_count", "", TRAJ_OFF(wp_count), 1.0f, (float)TRAJ_MAX_WP},
    {"traj.wp_speed", "m/s", TRAJ_OFF(wp_speed_mps), 0.01f, 2.0f},
    {"traj.wp_yaw_rate", "rad/s", TRAJ_OFF(wp_yaw_rate_rps), 0.01f, 2.0f},
    {"traj.wp_relative", "", TRAJ_OFF(wp_relative), 0.0f, 1.0f},
    {"traj.wp_heading_mode", "", TRAJ_OFF(wp_heading_mode), 0.0f, 2.0f},
    TRAJ_WP(0), TRAJ_WP(1), TRAJ_WP(2), TRAJ_WP(3), TRAJ_WP(4), TRAJ_WP(5), TRAJ_WP(6),
    TRAJ_WP(7), TRAJ_WP(8), TRAJ_WP(9), TRAJ_WP(10), TRAJ_WP(11), TRAJ_WP(12), TRAJ_WP(13),
    TRAJ_WP(14), TRAJ_WP(15),
};
static const param_table k_traj_table = {k_traj_desc, sizeof k_traj_desc / sizeof k_traj_desc[0]};

const param_table *traj_param_table(void) { return &k_traj_table; }

void traj_config_default(traj_config *c)
{
    if (c == NULL) {
        return;
    }
    memset(c, 0, sizeof *c);
    c->kind = (float)TRAJ_HELIX;
    c->ramp_s = 5.0f;
    c->blend_s = 4.0f;
    c->helix_radius_m = 2.0f;
    c->helix_period_s = 40.0f;
    c->helix_vz_mps = 0.05f;
    c->helix_dir = 1.0f;
    c->helix_heading_mode = 0.0f;
    c->square_side_m = 4.0f;
    c->square_speed_mps = 0.2f;
    c->square_dir = 1.0f;
    c->square_laps = 1.0f;
    c->square_heading_mode = 1.0f;
    c->hold_ramp_s = 5.0f;
    c->wp_count = 1.0f;
    c->wp_speed_mps = 0.2f;
    c->wp_yaw_rate_rps = 0.2f;
    c->wp_relative = 1.0f;
    c->wp_heading_mode = 1.0f;
    c->wp[0][0] = 2.0f;
}

/* An integer-valued option: the table checked the range; this checks integrality. */
static int traj_is_int(float v) { return floorf(v) >= v && floorf(v) <= v; }

int traj_init(traj_t *t, const traj_config *c)
{
    if (t == NULL || c == NULL) {
        return TRAJ_EARG;
    }
    if (param_validate(&k_traj_table, c, NULL) != PARAM_OK) {
        return TRAJ_ERANGE;
    }
    if (!traj_is_int(c->kind) || !traj_is_int(c->helix_heading_mode) ||
        !traj_is_int(c->square_laps) || !traj_is_int(c->square_heading_mode) ||
        !traj_is_int(c->wp_count) || !traj_is_int(c->wp_relative) ||
        !traj_is_int(c->wp_heading_mode) || fabsf(c->helix_dir) < 1.0f ||
        fabsf(c->square_dir) < 1.0f) {
        return TRAJ_ERANGE;
    }
    if ((int)c->kind == (int)TRAJ_WAYPOINTS) {
        const int n = (int)c->wp_count;
        for (int i = 1; i < n; ++i) {
            const float dx = c->wp[i][0] - c->wp[i - 1][0];
            const float dy = c->wp[i][1] - c->wp[i - 1][1];
            const float dz = c->wp[i][2] - c->wp[i - 1][2];
            const float dpsi = fabsf(angle_wrap_pi(c->wp[i][3] - c->wp[i - 1][3]));
            const bool turn = ((int)c->wp_heading_mode == 2) && dpsi > 1e-3f;
            if (sqrtf(dx * dx + dy * dy + dz * dz) < 1e-3f && !turn) {
                return TRAJ_EDEGENERATE;
            }
        }
    }
    memset(t, 0, sizeof *t);
    t->cfg = *c;
    t->kind = (traj_kind)(int)c->kind;
    t->ramp_s = c->ramp_s;
    t->sigma_end = 0.0f;
    return TRAJ_OK;
}

/* Appends the segment from vertex a to vertex b (x, y, z, psi unwrapped) to the polyline.
 * heading_const: psi is constant (a[3]) along the segment. Zero-length segments are dropped. */
static void traj_add_seg(traj_t *t, const float a[4], const float b[4], float speed,
                         float yaw_rate)
{
    if (t->nseg >= TRAJ_MAX_SEG) {
        return;
    }
    const float dx = b[0] - a[0], dy = b[1] - a[1], dz = b[2] - a[2], dpsi = b[3] - a[3];
    const float len = sqrtf(dx * dx + dy * dy + dz * dz);
    const float d_lin = len / speed;
    const float d_yaw = fabsf(dpsi) / yaw_rate;
    const float d = fmaxf(d_lin, d_yaw);
    if (d < 1e-3f) {
        return;
    }
    const uint32_t k = t->nseg;
    for (int j = 0; j < 4; ++j) {
        t->seg_a[k][j] = a[j];
        t->seg_v[k][j] = (b[j] - a[j]) / d;
    }
    t->seg_t[k + 1u] = t->seg_t[k] + d;
    t->nseg = k + 1u;
}

/* The start pose's heading-frame offset (forward, starboard) rotated into NED. */
static void traj_rotate(float psi, float fwd, float stb, float *x, float *y)
{
    *x = cosf(psi) * fwd - sinf(psi) * stb;
    *y = sinf(psi) * fwd + cosf(psi) * stb;
}

static void traj_build_square(traj_t *t)
{
    const traj_config *c = &t->cfg;
    const float psi0 = t->eta0[5];
    const float fixed = c->square_heading_mode;
    float v[4] = {t->eta0[0], t->eta0[1], t->eta0[2], psi0};
    const int n = 4 * (int)c->square_laps;
    for (int k = 0; k < n; ++k) {
        const float dir = psi0 + c->square_dir * 0.5f * ROV_PI_F * (float)k;
        float dx, dy;
        traj_rotate(dir, c->square_side_m, 0.0f, &dx, &dy);
        /* Along the path the heading is constant on each side and turns in the blends. */
        const float h = (fixed > 0.5f) ? psi0 : dir;
        const float a[4] = {v[0], v[1], v[2], h};
        const float b[4] = {v[0] + dx, v[1] + dy, v[2], h};
        traj_add_seg(t, a, b, c->square_speed_mps, 1.0f);
        /* Close the loop exactly on the start point (no drift from rounding). */
        v[0] = ((k + 1) % 4 == 0) ? t->eta0[0] : b[0];
        v[1] = ((k + 1) % 4 == 0) ? t->eta0[1] : b[1];
        if ((k + 1) % 4 == 0 && t->nseg > 0u) {
            const uint32_t j = t->nseg - 1u;
            const float d = t->seg_t[j + 1u] - t->seg_t[j];
            t->seg_v[j][0] = (v[0] - t->seg_a[j][0]) / d;
            t->seg_v[j][1] = (v[1] - t->seg_a[j][1]) / d;
        }
    }
}

static void traj_build_waypoints(traj_t *t)
{
    const traj_config *c = &t->cfg;
    const int n = (int)c->wp_count;
    const int mode = (int)c->wp_heading_mode;
    const float psi0 = t->eta0[5];
    float cur[4] = {t->eta0[0], t->eta0[1], t->eta0[2], psi0};
    for (int i = 0; i < n; ++i) {
        float p[4];
        if (c->wp_relative > 0.5f) {
            float dx, dy;
            traj_rotate(psi0, c->wp[i][0], c->wp[i][1], &dx, &dy);
            p[0] = t->eta0[0] + dx;
            p[1] = t->eta0[1] + dy;
            p[2] = t->eta0[2] + c->wp[i][2];
            p[3] = psi0 + c->wp[i][3];
        } else {
            p[0] = c->wp[i][0];
            p[1] = c->wp[i][1];
            p[2] = c->wp[i][2];
            p[3] = c->wp[i][3];
        }
        const float hx = p[0] - cur[0], hy = p[1] - cur[1];
        float h = cur[3];
        if (mode == 0) {
            /* Along the path: turn in place first if the leg's bearing differs much from the
             * current heading (only possible on the first leg; later turns are blended). */
            if (sqrtf(hx * hx + hy * hy) > 1e-3f) {
                h = cur[3] + angle_wrap_pi(atan2f(hy, hx) - cur[3]);
            }
            if (i == 0 && fabsf(h - cur[3]) > 1e-3f) {
                const float turn_end[4] = {cur[0], cur[1], cur[2], h};
                traj_add_seg(t, cur, turn_end, c->wp_speed_mps, c->wp_yaw_rate_rps);
                cur[3] = h;
            }
            const float a[4] = {cur[0], cur[1], cur[2], h};
            const float b[4] = {p[0], p[1], p[2], h};
            traj_add_seg(t, a, b, c->wp_speed_mps, c->wp_yaw_rate_rps);
        } else if (mode == 1) {
            const float a[4] = {cur[0], cur[1], cur[2], psi0};
            const float b[4] = {p[0], p[1], p[2], psi0};
            traj_add_seg(t, a, b, c->wp_speed_mps, c->wp_yaw_rate_rps);
        } else {
            h = cur[3] + angle_wrap_pi(p[3] - cur[3]);
            const float b[4] = {p[0], p[1], p[2], h};
            traj_add_seg(t, cur, b, c->wp_speed_mps, c->wp_yaw_rate_rps);
        }
        cur[0] = p[0];
        cur[1] = p[1];
        cur[2] = p[2];
        cur[3] = h;
    }
}

void traj_start(traj_t *t, float t0_s, const float eta0[6])
{
    if (t == NULL) {
        return;
    }
    t->t0_s = isfinite(t0_s) ? t0_s : 0.0f;
    for (int i = 0; i < 6; ++i) {
        const float v = (eta0 != NULL) ? eta0[i] : 0.0f;
        t->eta0[i] = isfinite(v) ? v : 0.0f;
    }
    t->eta0[5] = angle_wrap_pi(t->eta0[5]);
    t->nseg = 0u;
    t->seg_t[0] = 0.0f;
    t->ramp_s = t->cfg.ramp_s;
    t->sigma_end = 0.0f;
    switch (t->kind) {
    case TRAJ_HELIX: {
        const traj_config *c = &t->cfg;
        t->helix_w = c->helix_dir * ROV_TWO_PI_F / c->helix_period_s;
        /* Tangent (-sin th, cos th) * sign(w) must point along psi0. */
        t->helix_th0 = t->eta0[5] - c->helix_dir * 0.5f * ROV_PI_F;
        t->helix_c[0] = t->eta0[0] - c->helix_radius_m * cosf(t->helix_th0);
        t->helix_c[1] = t->eta0[1] - c->helix_radius_m * sinf(t->helix_th0);
        t->sigma_end = -1.0f;
        break;
    }
    case TRAJ_SQUARE:
        traj_build_square(t);
        break;
    case TRAJ_WAYPOINTS:
        traj_build_waypoints(t);
        break;
    case TRAJ_HOLD:
    default:
        break;
    }
    if (t->kind == TRAJ_SQUARE || t->kind == TRAJ_WAYPOINTS) {
        float dmin = 1e30f;
        for (uint32_t k = 0; k < t->nseg; ++k) {
            dmin = fminf(dmin, t->seg_t[k + 1u] - t->seg_t[k]);
        }
        t->blend_s = (t->nseg > 1u) ? fminf(t->cfg.blend_s, dmin) : 0.0f;
        t->sigma_end = t->seg_t[t->nseg];
        t->ramp_s = fminf(t->cfg.ramp_s, t->sigma_end);
    }
    t->started = 1;
}

/* Path clock (Sec. "Smoothness" of the header): sigma, sigma', sigma'' at tau = t - t0. */
static void traj_warp(const traj_t *t, float tau, float *sg, float *sg1, float *sg2)
{
    const float tr = t->ramp_s;
    *sg = 0.0f;
    *sg1 = 0.0f;
    *sg2 = 0.0f;
    if (!(tau > 0.0f) || !(tr > 0.0f)) {
        return;
    }
    const float end = t->sigma_end;
    if (end >= 0.0f) {
        const float tf = end + tr; /* total duration: each ramp loses tr/2 of path clock */
        if (tau >= tf) {
            *sg = end;
            return;
        }
        if (tau > tf - tr && tau > tr) {
            const float u = (tf - tau) / tr;
            *sg = end - tr * (u * u * u - 0.5f * u * u * u * u);
            *sg1 = 3.0f * u * u - 2.0f * u * u * u;
            *sg2 = -(6.0f * u - 6.0f * u * u) / tr;
            return;
        }
    }
    if (tau < tr) {
        const float u = tau / tr;
        *sg = tr * (u * u * u - 0.5f * u * u * u * u);
        *sg1 = 3.0f * u * u - 2.0f * u * u * u;
        *sg2 = (6.0f * u - 6.0f * u * u) / tr;
        return;
    }
    *sg = 0.5f * tr + (tau - tr);
    *sg1 = 1.0f;
}

/* Polyline with quintic corner blends: value, d/dsigma, d2/dsigma2 of x, y, z, psi. */
static void traj_poly(const traj_t *t, float sg, float p[4], float p1[4], float p2[4])
{
    const uint32_t n = t->nseg;
    for (int j = 0; j < 4; ++j) {
        p[j] = t->eta0[j < 3 ? j : 5];
        p1[j] = 0.0f;
        p2[j] = 0.0f;
    }
    if (n == 0u) {
        return;
    }
    if (sg >= t->seg_t[n]) {
        /* At or past the end. Keep the last slope as d/dsigma: the path clock's own rate brings
         * the time derivatives to 0, and near the end sigma can round onto seg_t[n] while
         * sigma' is still (barely) non-zero. */
        const uint32_t k = n - 1u;
        const float d = t->seg_t[n] - t->seg_t[k];
        for (int j = 0; j < 4; ++j) {
            p[j] = t->seg_a[k][j] + t->seg_v[k][j] * d;
            p1[j] = t->seg_v[k][j];
        }
        return;
    }
    if (sg < 0.0f) {
        sg = 0.0f;
    }
    uint32_t k = 0u;
    while (k + 1u < n && sg >= t->seg_t[k + 1u]) {
        ++k;
    }
    const float tb = t->blend_s;
    uint32_t vtx = 0u; /* vertex whose blend we are in (0: none) */
    if (tb > 0.0f) {
        if (k >= 1u && sg < t->seg_t[k] + 0.5f * tb) {
            vtx = k;
        } else if (k + 1u < n && sg > t->seg_t[k + 1u] - 0.5f * tb) {
            vtx = k + 1u;
        }
    }
    if (vtx == 0u) {
        for (int j = 0; j < 4; ++j) {
            p[j] = t->seg_a[k][j] + t->seg_v[k][j] * (sg - t->seg_t[k]);
            p1[j] = t->seg_v[k][j];
        }
        return;
    }
    const uint32_t ka = vtx - 1u, kb = vtx;
    float u = (sg - (t->seg_t[vtx] - 0.5f * tb)) / tb;
    u = fminf(fmaxf(u, 0.0f), 1.0f);
    const float u2 = u * u, u3 = u2 * u;
    const float b = u3 * (10.0f - 15.0f * u + 6.0f * u2);
    const float b1 = (30.0f * u2 - 60.0f * u3 + 30.0f * u2 * u2) / tb;
    const float b2 = (60.0f * u - 180.0f * u2 + 120.0f * u3) / (tb * tb);
    for (int j = 0; j < 4; ++j) {
        const float la = t->seg_a[ka][j] + t->seg_v[ka][j] * (sg - t->seg_t[ka]);
        const float lb = t->seg_a[kb][j] + t->seg_v[kb][j] * (sg - t->seg_t[kb]);
        const float dv = t->seg_v[kb][j] - t->seg_v[ka][j];
        p[j] = la + b * (lb - la);
        p1[j] = t->seg_v[ka][j] + b * dv + b1 * (lb - la);
        p2[j] = 2.0f * b1 * dv + b2 * (lb - la);
    }
}

static void traj_helix(const traj_t *t, float sg, float p[4], float p1[4], float p2[4])
{
    const traj_config *c = &t->cfg;
    const float w = t->helix_w, r = c->helix_radius_m;
    const float th = t->helix_th0 + w * sg;
    const float ct = cosf(th), st = sinf(th);
    p[0] = t->helix_c[0] + r * ct;
    p[1] = t->helix_c[1] + r * st;
    p[2] = t->eta0[2] + c->helix_vz_mps * sg;
    p1[0] = -r * w * st;
    p1[1] = r * w * ct;
    p1[2] = c->helix_vz_mps;
    p2[0] = -r * w * w * ct;
    p2[1] = -r * w * w * st;
    p2[2] = 0.0f;
    if (c->helix_heading_mode > 0.5f) {
        p[3] = t->eta0[5];
        p1[3] = 0.0f;
    } else {
        p[3] = t->eta0[5] + w * sg;
        p1[3] = w;
    }
    p2[3] = 0.0f;
}

static void traj_hold(const traj_t *t, float tau, float p[4], float p1[4], float p2[4])
{
    const traj_config *c = &t->cfg;
    const float delta[4] = {c->hold_dx_m, c->hold_dy_m, c->hold_dz_m, c->hold_dpsi_rad};
    float q = 1.0f, q1 = 0.0f, q2 = 0.0f;
    const float tr = c->hold_ramp_s;
    if (!(tau > 0.0f)) {
        q = (tr > 0.0f) ? 0.0f : 1.0f;
        if (!(tau >= 0.0f)) {
            q = 0.0f;
        }
    } else if (tau < tr) {
        const float u = tau / tr, u2 = u * u, u3 = u2 * u;
        q = u3 * (10.0f - 15.0f * u + 6.0f * u2);
        q1 = (30.0f * u2 - 60.0f * u3 + 30.0f * u2 * u2) / tr;
        q2 = (60.0f * u - 180.0f * u2 + 120.0f * u3) / (tr * tr);
    }
    for (int j = 0; j < 4; ++j) {
        p[j] = t->eta0[j < 3 ? j : 5] + delta[j] * q;
        p1[j] = delta[j] * q1;
        p2[j] = delta[j] * q2;
    }
}

void traj_eval(const traj_t *t, float t_s, traj_ref *out)
{
    if (out == NULL) {
        return;
    }
    memset(out, 0, sizeof *out);
    if (t == NULL) {
        return;
    }
    float p[4], p1[4], p2[4];
    float tau = t_s - t->t0_s;
    if (!isfinite(tau)) {
        tau = 0.0f;
    }
    if (!t->started || t->kind == TRAJ_HOLD) {
        traj_hold(t, t->started ? tau : 0.0f, p, p1, p2);
        if (!t->started) {
            for (int j = 0; j < 4; ++j) {
                p[j] = 0.0f;
                p1[j] = 0.0f;
                p2[j] = 0.0f;
            }
        }
        /* p1, p2 are already time derivatives. */
        for (int j = 0; j < 4; ++j) {
            const int i = j < 3 ? j : 5;
            out->eta[i] = p[j];
            out->eta_dot[i] = p1[j];
            out->eta_ddot[i] = p2[j];
        }
        out->eta[5] = angle_wrap_pi(out->eta[5]);
        return;
    }
    float sg, sg1, sg2;
    traj_warp(t, tau, &sg, &sg1, &sg2);
    if (t->kind == TRAJ_HELIX) {
        traj_helix(t, sg, p, p1, p2);
    } else {
        traj_poly(t, sg, p, p1, p2);
    }
    for (int j = 0; j < 4; ++j) {
        const int i = j < 3 ? j : 5;
        out->eta[i] = p[j];
        out->eta_dot[i] = p1[j] * sg1;
        out->eta_ddot[i] = p2[j] * sg1 * sg1 + p1[j] * sg2;
    }
    out->eta[5] = angle_wrap_pi(out->eta[5]);
}
