/*
 * rovplant dynamics: the 6-DOF model (Fossen 2011 with current), the thrusters, the ocean
 * current, the RK4 integrator, the step functions and the state getters of rovplant.h. The
 * equations are derived in docs/plant.md.
 */
#include "plant_internal.h"

#include <math.h>
#include <string.h>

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
static void b_matrix(const plant_cfg *c, double b[6 * NTHR])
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

/* The constants of plant_deriv() (plant_derived in plant_internal.h), from p->cfg, M^-1
 * (row-major) and B (row-major, stride NTHR). */
static void deriv_constants(rovplant *p, const double minv[36], const double bmat[6 * NTHR])
{
    const plant_cfg *c = &p->cfg;
    plant_derived *d = &p->d;
    for (int i = 0; i < 6; ++i) {
        for (int j = 0; j < 6; ++j) {
            d->minv_t[j * 6 + i] = minv[i * 6 + j];
        }
    }
    d->esc = c->kind > 0.5;
    for (int i = 0; i < NTHR; ++i) {
        for (int k = 0; k < 6; ++k) {
            d->bcol[i][k] = bmat[k * NTHR + i];
        }
        d->thr_coef[i] = d->esc ? c->thr[i].eff : c->thr[i].eff * c->kt;
    }
    d->act_gain = d->esc ? 1.0 : c->km;
    d->mg = c->mass * c->g;
    d->profile = (c->profile > 1.5) ? 2 : (c->profile > 0.5) ? 1 : 0;
    {
        /* Eq. 41, with the standard decomposition of the second segment (docs/plant.md). */
        const double a = c->alpha_deg * DEG, b = c->beta_deg * DEG;
        d->vc_eq41[0] = c->va * cos(a) * cos(b);
        d->vc_eq41[1] = c->va * sin(b);
        d->vc_eq41[2] = c->va * sin(a) * cos(b);
    }
    d->rate[S_IMU] = c->imu_rate;
    d->rate[S_DVL] = c->dvl_rate;
    d->rate[S_DEPTH] = c->depth_rate;
    d->rate[S_HDG] = c->hdg_rate;
}

int plant_update_derived(rovplant *p)
{
    double m[36];
    double inv[36];
    double b[6 * NTHR];
    mass_matrix(&p->cfg, m);
    if (spd_inverse6(m, inv) != 0) {
        return ROVPLANT_ERR_VALUE;
    }
    b_matrix(&p->cfg, b);
    deriv_constants(p, inv, b);
    p->stage1_ok = 0;
    return 0;
}

/* ------------------------------------------------------------------------------------------ */
/* Model.                                                                                      */

/* Earth-frame current at plant time t_plant (Eq. 41 or the piecewise profile). Both schedules
 * count from current.t0_s: Eq. 41 is written in the paper's trajectory time, so a harness that
 * tracks after an alignment phase sets t0 to the start of tracking. */
static inline void current_ned(const rovplant *p, double t_plant, double vc[3])
{
    const plant_cfg *c = &p->cfg;
    const double t = t_plant - c->t0;
    vc[0] = vc[1] = vc[2] = 0.0;
    if (p->d.profile == 2) {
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
    } else if (p->d.profile == 1) {
        /* Eq. 41; the second segment's vector is constant (deriv_constants). */
        if (t >= 20.0 && t < 50.0) {
            vc[0] = 0.5;
        } else if (t >= 50.0 && t < 100.0) {
            vc[0] = p->d.vc_eq41[0];
            vc[1] = p->d.vc_eq41[1];
            vc[2] = p->d.vc_eq41[2];
        }
    }
}

/* Thrust of thruster i from its actuator state s: KT |w| w for dc_motor (Eq. 15), the lagged
 * thrust itself for esc; times the thruster's efficiency (thr_coef = eff or eff KT). */
static inline double thrust_of(const plant_derived *d, int i, double s)
{
    if (d->esc) {
        return d->thr_coef[i] * s;
    }
    return d->thr_coef[i] * fabs(s) * s;
}

/* v clamped to [lo, hi] (lo <= hi, v not NaN): fmin(fmax(v, lo), hi) without the calls. */
static inline double clamp(double v, double lo, double hi)
{
    if (v < lo) {
        return lo;
    }
    return (v > hi) ? hi : v;
}

/* Linear interpolation of one branch of the ESC curve at |u| (saturated to the last point). */
static double esc_branch(const plant_cfg *c, const double *f, double a)
{
    const int n = (int)c->esc_n;
    if (n < 2 || a < c->esc_cmd[0]) {
        return 0.0;
    }
    for (int k = 1; k < n; ++k) {
        if (a <= c->esc_cmd[k]) {
            const double w = c->esc_cmd[k] - c->esc_cmd[k - 1];
            const double s = (w > 0.0) ? (a - c->esc_cmd[k - 1]) / w : 1.0;
            return f[k - 1] + s * (f[k] - f[k - 1]);
        }
    }
    return f[n - 1];
}

double plant_esc_thrust(const plant_cfg *c, double u)
{
    u = isfinite(u) ? clamp(u, -1.0, 1.0) : 0.0;
    return (u >= 0.0) ? esc_branch(c, c->esc_fwd, u) : -esc_branch(c, c->esc_rev, -u);
}

/* dx[13 + i], the actuator states' rates, for the vehicle's n thrusters only (the slots past
 * them stay zero, and rk4() integrates the first 13 + n states): toward the target Km ve for
 * the motor (Eq. 15), the curve's thrust for an ESC (the input is that thrust already). */
static void actuator_rates(const rovplant *p, const double *x, const plant_input *in,
                           double dx[NX])
{
    const int n = (int)p->cfg.n_thr;
    if (in->mode == IN_VOLTS) {
        const double gain = p->d.act_gain, tau_s = p->cfg.tau_s;
        const double *u = in->u;
        const double *s = &x[13];
        double *ds = &dx[13];
        for (int i = 0; i < n; ++i) {
            ds[i] = (gain * u[i] - s[i]) / tau_s;
        }
    } else {
        for (int i = 0; i < n; ++i) {
            dx[13 + i] = 0.0;
        }
    }
}

/*
 * dx = f(t, x, input). The dynamics (Fossen 2011 Eqs. 6.1, 10.x with current):
 *   M_RB nu' + C_RB(nu) nu + M_A nu_r' + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta) = tau
 * with nu_r = nu - [v_c^b; 0], v_c^b = R^T v_c^n and, for an irrotational current constant in
 * NED, v_c^b' = -S(omega) v_c^b. Hence
 *   (M_RB + M_A) nu' = tau - C_RB(nu) nu - C_A(nu_r) nu_r - D(nu_r) nu_r - g(eta) + M_A nu_c'.
 */
PLANT_HOT void plant_deriv(const rovplant *p, double t, const double *x,
                           const plant_input *in, double dx[NX])
{
    const plant_cfg *c = &p->cfg;
    const plant_derived *d = &p->d;
    double r[9];
    double tau[6];
    double rhs[6];
    double vcn[3], vcb[3], nur[6], tmp[3], tmp2[3], a1[3], a2[3];
    const double *v = &x[7];
    const double *w = &x[10];
    const int n = (int)c->n_thr; /* >= 1: a vehicle has a thruster */
    quat_to_r(&x[3], r);

    actuator_rates(p, x, in, dx);
    if (in->mode == IN_FORCE) {
        memcpy(tau, in->u, sizeof tau);
    } else {
        /* tau = B f, f_i the thrusts, each component summed left to right from thruster 1
         * (the order fixes the rounding); B column by column so the six sums advance
         * together. */
        const double *s = (in->mode == IN_SPEEDS) ? in->u : &x[13];
        const double f0 = thrust_of(d, 0, s[0]);
        for (int k = 0; k < 6; ++k) {
            tau[k] = d->bcol[0][k] * f0;
        }
        for (int i = 1; i < n; ++i) {
            const double fi = thrust_of(d, i, s[i]);
            for (int k = 0; k < 6; ++k) {
                tau[k] += d->bcol[i][k] * fi;
            }
        }
    }

    /* Current in body axes and relative velocity. */
    current_ned(p, t, vcn);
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
        const double *e3b = &r[6]; /* R^T [0 0 1], in place (a copy's stores stall the loads) */
        double fg[3], fb[3];
        for (int k = 0; k < 3; ++k) {
            fg[k] = d->mg * e3b[k];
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

    /* nu' = M^-1 rhs, row i summed left to right over j (as M^-1's row times rhs), the six
     * rows together from M^-1's columns. */
    {
        double nd[6];
        for (int i = 0; i < 6; ++i) {
            nd[i] = d->minv_t[i] * rhs[0];
        }
        for (int j = 1; j < 6; ++j) {
            for (int i = 0; i < 6; ++i) {
                nd[i] += d->minv_t[j * 6 + i] * rhs[j];
            }
        }
        memcpy(&dx[7], nd, sizeof nd);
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
/* Stepping.                                                                                   */

/* One RK4 step of the first 13 + n states (the thruster slots past the vehicle's n stay
 * zero: plant_deriv() leaves them alone). */
PLANT_HOT static void rk4(rovplant *p, const plant_input *in, double dt)
{
    double k1[NX], k2[NX], k3[NX], k4[NX], xs[NX];
    double h;
    const int nx = 13 + (int)p->cfg.n_thr;
    if (!(dt > 0.0) || !isfinite(dt)) {
        dt = p->cfg.dt;
    }
    h = 0.5 * dt;
    memcpy(xs, p->x, sizeof xs); /* its slots past 13 + n: the state's zeros, never updated */
    if (p->stage1_ok && in->mode == IN_VOLTS) {
        memcpy(k1, p->stage1, sizeof p->stage1);
        actuator_rates(p, p->x, in, k1);
    } else {
        plant_deriv(p, p->t, p->x, in, k1);
    }
    p->stage1_ok = 0;
    for (int i = 0; i < nx; ++i) {
        xs[i] = p->x[i] + h * k1[i];
    }
    plant_deriv(p, p->t + h, xs, in, k2);
    for (int i = 0; i < nx; ++i) {
        xs[i] = p->x[i] + h * k2[i];
    }
    plant_deriv(p, p->t + h, xs, in, k3);
    for (int i = 0; i < nx; ++i) {
        xs[i] = p->x[i] + dt * k3[i];
    }
    plant_deriv(p, p->t + dt, xs, in, k4);
    for (int i = 0; i < nx; ++i) {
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
    for (int i = 0; i < (int)p->cfg.n_thr; ++i) {
        p->thrust[i] = (in->mode == IN_FORCE) ? 0.0 : thrust_of(&p->d, i, p->x[13 + i]);
    }
    plant_sample_due(p);
}

static void sanitize(const double *in, double *out, int n)
{
    for (int i = 0; i < n; ++i) {
        out[i] = isfinite(in[i]) ? in[i] : 0.0;
    }
}

/* The actuator's command stage (rovplant_thruster_volts() of rovplant.h): the effective motor
 * voltage of armature voltage va for dc_motor, the curve's steady-state thrust for an ESC. */
static inline double thruster_input(const plant_cfg *c, int esc, double va)
{
    if (esc) {
        return plant_esc_thrust(c, va);
    }
    /* Saturation, then the asymmetric dead zone (docs/architecture.md); dz_neg is the width of
     * the negative side, so its edge is at -dz_neg. */
    va = isfinite(va) ? va : 0.0;
    va = clamp(va, -c->vmax, c->vmax);
    if (va > c->dz_pos) {
        return va - c->dz_pos;
    }
    if (va < -c->dz_neg) {
        return va + c->dz_neg;
    }
    return 0.0;
}

double rovplant_thruster_volts(const rovplant *p, double va)
{
    if (p == NULL) {
        return 0.0;
    }
    return thruster_input(&p->cfg, p->d.esc, va);
}

int rovplant_step_volts(rovplant *p, const double *cmd, size_t n, double dt_s)
{
    plant_input in;
    if (p == NULL || cmd == NULL || n != p->cfg.n_thr) {
        return ROVPLANT_ERR_ARG;
    }
    memset(&in, 0, sizeof in);
    in.mode = IN_VOLTS;
    for (size_t i = 0; i < n; ++i) {
        in.u[i] = thruster_input(&p->cfg, p->d.esc, cmd[i]);
    }
    rk4(p, &in, dt_s);
    return 0;
}

int rovplant_step_speeds(rovplant *p, const double *speed, size_t n, double dt_s)
{
    plant_input in;
    if (p == NULL || speed == NULL || n != p->cfg.n_thr) {
        return ROVPLANT_ERR_ARG;
    }
    memset(&in, 0, sizeof in);
    in.mode = IN_SPEEDS;
    sanitize(speed, in.u, (int)n);
    for (size_t i = 0; i < n; ++i) {
        p->x[13 + i] = in.u[i];
    }
    p->stage1_ok = 0;
    rk4(p, &in, dt_s);
    return 0;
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

size_t rovplant_get_thruster_speed(const rovplant *p, double *w, size_t n)
{
    if (p == NULL || w == NULL || n < p->cfg.n_thr) {
        return 0u;
    }
    memcpy(w, &p->x[13], p->cfg.n_thr * sizeof w[0]);
    return p->cfg.n_thr;
}

size_t rovplant_get_thrust(const rovplant *p, double *f, size_t n)
{
    if (p == NULL || f == NULL || n < p->cfg.n_thr) {
        return 0u;
    }
    memcpy(f, p->thrust, p->cfg.n_thr * sizeof f[0]);
    return p->cfg.n_thr;
}

void rovplant_get_current_ned(const rovplant *p, double vc[3])
{
    if (p == NULL || vc == NULL) {
        return;
    }
    current_ned(p, p->t, vc);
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
    p->stage1_ok = 0;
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

size_t rovplant_get_b_matrix(const rovplant *p, double *b, size_t n)
{
    const size_t m = (p != NULL) ? p->cfg.n_thr : 0u;
    if (p == NULL || b == NULL || n < m) {
        return 0u;
    }
    /* The derivative's column-major table -> the caller's row-major 6 x m. */
    for (size_t k = 0; k < 6; ++k) {
        for (size_t i = 0; i < m; ++i) {
            b[k * m + i] = p->d.bcol[i][k];
        }
    }
    return m;
}

void rovplant_get_nu_dot(const rovplant *p, double nu_dot[6])
{
    double dx[NX];
    if (p == NULL || nu_dot == NULL) {
        return;
    }
    plant_deriv(p, p->t, p->x, &p->last_in, dx);
    memcpy(nu_dot, &dx[7], 6 * sizeof nu_dot[0]);
}
