#include "control/ctrl.h"

#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <string.h>

#include "math/angle.h"
#include "math/clampf.h"
#include "math/finite.h"
#include "math/kin6.h"
#include "vehicle/vehicle.h"

/* eta index of gain slot j: x, y, z, psi (every vehicle), then phi, theta (6-DOF vehicles). */
static const int k_dof_idx[CTRL_NDOF] = {0, 1, 2, 5, 3, 4};

#define CTRL_OFF(m, j) (offsetof(ctrl_config, m) + sizeof(float) * (size_t)(j))
#define CTRL_P4(sec, key, member, ulin, uang, lo, hi)                                \
    {sec "." key ".x", ulin, CTRL_OFF(member, 0), lo, hi},                           \
        {sec "." key ".y", ulin, CTRL_OFF(member, 1), lo, hi},                       \
        {sec "." key ".z", ulin, CTRL_OFF(member, 2), lo, hi},                       \
        {sec "." key ".psi", uang, CTRL_OFF(member, 3), lo, hi}
#define CTRL_P2(sec, key, member, uang, lo, hi)                                       \
    {sec "." key ".phi", uang, CTRL_OFF(member, 4), lo, hi},                          \
        {sec "." key ".theta", uang, CTRL_OFF(member, 5), lo, hi}

static const param_desc k_ctrl_desc[] = {
    CTRL_P4("hsmc", "kd", hsmc_kd, "N s/m", "N m s/rad", 0.0f, 1e5f),
    CTRL_P4("hsmc", "alpha", hsmc_alpha, "1/s", "1/s", 0.01f, 100.0f),
    CTRL_P4("hsmc", "gamma", hsmc_gamma, "m/s^2", "rad/s^2", 0.0f, 100.0f),
    CTRL_P4("hsmc", "k", hsmc_k, "1/s", "1/s", 0.01f, 100.0f),
    CTRL_P4("hsmc", "phi", hsmc_phi, "m/s", "rad/s", 1e-4f, 100.0f),
    CTRL_P4("hsmc", "imax", hsmc_imax, "s", "s", 0.0f, 1e4f),
    {"hsmc.sign", "", offsetof(ctrl_config, hsmc_sign), 0.0f, 1.0f},
    CTRL_P4("sta", "k1", sta_k1, "N/(m/s)^0.5", "N m/(rad/s)^0.5", 0.0f, 1e5f),
    CTRL_P4("sta", "k2", sta_k2, "N/s", "N m/s", 0.0f, 1e5f),
    CTRL_P4("sta", "lambda", sta_lambda, "1/s", "1/s", 0.01f, 100.0f),
    CTRL_P4("sta", "vmax", sta_vmax, "N", "N m", 0.0f, 1e5f),
    CTRL_P4("pid", "kp", pid_kp, "N/m", "N m/rad", 0.0f, 1e5f),
    CTRL_P4("pid", "ki", pid_ki, "N/(m s)", "N m/(rad s)", 0.0f, 1e5f),
    CTRL_P4("pid", "kd", pid_kd, "N s/m", "N m s/rad", 0.0f, 1e5f),
    CTRL_P4("pid", "imax", pid_imax, "N", "N m", 0.0f, 1e5f),
    {"pid.dref", "", offsetof(ctrl_config, pid_dref), 0.0f, 1.0f},
    /* Roll and pitch of 6-DOF vehicles, appended (the parameter service addresses by index). */
    CTRL_P2("hsmc", "kd", hsmc_kd, "N m s/rad", 0.0f, 1e5f),
    CTRL_P2("hsmc", "alpha", hsmc_alpha, "1/s", 0.01f, 100.0f),
    CTRL_P2("hsmc", "gamma", hsmc_gamma, "rad/s^2", 0.0f, 100.0f),
    CTRL_P2("hsmc", "k", hsmc_k, "1/s", 0.01f, 100.0f),
    CTRL_P2("hsmc", "phi", hsmc_phi, "rad/s", 1e-4f, 100.0f),
    CTRL_P2("hsmc", "imax", hsmc_imax, "s", 0.0f, 1e4f),
    CTRL_P2("sta", "k1", sta_k1, "N m/(rad/s)^0.5", 0.0f, 1e5f),
    CTRL_P2("sta", "k2", sta_k2, "N m/s", 0.0f, 1e5f),
    CTRL_P2("sta", "lambda", sta_lambda, "1/s", 0.01f, 100.0f),
    CTRL_P2("sta", "vmax", sta_vmax, "N m", 0.0f, 1e5f),
    CTRL_P2("pid", "kp", pid_kp, "N m/rad", 0.0f, 1e5f),
    CTRL_P2("pid", "ki", pid_ki, "N m/(rad s)", 0.0f, 1e5f),
    CTRL_P2("pid", "kd", pid_kd, "N m s/rad", 0.0f, 1e5f),
    CTRL_P2("pid", "imax", pid_imax, "N m", 0.0f, 1e5f),
};
static const param_table k_ctrl_table = {k_ctrl_desc, sizeof k_ctrl_desc / sizeof k_ctrl_desc[0]};

const param_table *ctrl_param_table(void) { return &k_ctrl_table; }

int ctrl_kind_from_name(const char *name)
{
    if (name == NULL) {
        return CTRL_EKIND;
    }
    if (strcmp(name, "hsmc") == 0) {
        return (int)CTRL_HSMC;
    }
    if (strcmp(name, "sta") == 0) {
        return (int)CTRL_STA;
    }
    if (strcmp(name, "pid") == 0) {
        return (int)CTRL_PID;
    }
    return CTRL_EKIND;
}

const char *ctrl_kind_name(ctrl_kind k)
{
    switch (k) {
    case CTRL_HSMC:
        return "hsmc";
    case CTRL_STA:
        return "sta";
    case CTRL_PID:
        return "pid";
    default:
        return "?";
    }
}

static bool ctrl_kind_valid(ctrl_kind k)
{
    return k == CTRL_HSMC || k == CTRL_STA || k == CTRL_PID;
}

void ctrl_config_default(ctrl_config *c)
{
    if (c == NULL) {
        return;
    }
    /* Rationale: docs/control.md, "Default gains". Order x, y, z, psi, phi, theta; roll and
     * pitch (used by 6-DOF vehicles only) start from the yaw gains. */
    static const ctrl_config k_def = {
        .hsmc_kd = {500.0f, 500.0f, 500.0f, 50.0f, 50.0f, 50.0f},
        .hsmc_alpha = {1.0f, 1.0f, 1.0f, 1.0f, 1.0f, 1.0f},
        .hsmc_gamma = {0.1f, 0.1f, 0.1f, 0.1f, 0.1f, 0.1f},
        .hsmc_k = {1.0f, 1.0f, 1.0f, 1.0f, 1.0f, 1.0f},
        .hsmc_phi = {1.0f, 1.0f, 1.0f, 1.0f, 1.0f, 1.0f},
        .hsmc_imax = {20.0f, 20.0f, 20.0f, 20.0f, 20.0f, 20.0f},
        .hsmc_sign = 0.0f,
        .sta_k1 = {135.0f, 136.0f, 200.0f, 6.0f, 6.0f, 6.0f},
        .sta_k2 = {70.0f, 71.0f, 104.0f, 3.1f, 3.1f, 3.1f},
        .sta_lambda = {1.0f, 1.0f, 1.0f, 1.0f, 1.0f, 1.0f},
        .sta_vmax = {200.0f, 200.0f, 250.0f, 40.0f, 40.0f, 40.0f},
        .pid_kp = {550.0f, 550.0f, 550.0f, 55.0f, 55.0f, 55.0f},
        .pid_ki = {50.0f, 50.0f, 50.0f, 5.0f, 5.0f, 5.0f},
        .pid_kd = {500.0f, 500.0f, 500.0f, 50.0f, 50.0f, 50.0f},
        .pid_imax = {200.0f, 200.0f, 250.0f, 40.0f, 40.0f, 40.0f},
        .pid_dref = 1.0f,
    };
    *c = k_def;
    c->dof_mask = vehicle_default()->dof_mask;
}

static void ctrl_reset_state(ctrl_t *c)
{
    c->arm_pending = 1;
    for (int j = 0; j < CTRL_NDOF; ++j) {
        c->s0[j] = 0.0f;
        c->integ[j] = 0.0f;
        c->tau_prev[j] = 0.0f;
    }
    c->sat_mask = 0u;
}

int ctrl_init(ctrl_t *c, const ctrl_config *cfg, ctrl_kind kind)
{
    if (c == NULL || cfg == NULL) {
        return CTRL_EARG;
    }
    if (!ctrl_kind_valid(kind)) {
        return CTRL_EKIND;
    }
    if (param_validate(&k_ctrl_table, cfg, NULL) != PARAM_OK) {
        return CTRL_ERANGE;
    }
    if (!(cfg->hsmc_sign <= 0.0f || cfg->hsmc_sign >= 1.0f)) {
        return CTRL_ERANGE; /* an option, not a blend */
    }
    if (cfg->dof_mask != CTRL_DOFS_4 && cfg->dof_mask != CTRL_DOFS_6) {
        return CTRL_ERANGE;
    }
    memset(c, 0, sizeof *c);
    c->cfg = *cfg;
    c->kind = kind;
    ctrl_reset_state(c);
    return CTRL_OK;
}

int ctrl_set_kind(ctrl_t *c, ctrl_kind kind)
{
    if (c == NULL) {
        return CTRL_EARG;
    }
    if (!ctrl_kind_valid(kind)) {
        return CTRL_EKIND;
    }
    c->kind = kind;
    ctrl_reset_state(c);
    return CTRL_OK;
}

int ctrl_set_param(ctrl_t *c, const char *name, float value)
{
    if (c == NULL) {
        return PARAM_EARG;
    }
    if (name != NULL && strcmp(name, "hsmc.sign") == 0 && !(value <= 0.0f || value >= 1.0f)) {
        return PARAM_ERANGE;
    }
    return param_set(&k_ctrl_table, &c->cfg, name, value);
}

void ctrl_start(ctrl_t *c, float t0_s)
{
    if (c == NULL) {
        return;
    }
    ctrl_reset_state(c);
    c->t0_s = isfinite(t0_s) ? t0_s : 0.0f;
}

void ctrl_set_saturation(ctrl_t *c, uint32_t dof_mask)
{
    if (c != NULL) {
        c->sat_mask = dof_mask;
    }
}

uint32_t ctrl_error_count(const ctrl_t *c) { return (c != NULL) ? c->err_count : 0u; }
uint32_t ctrl_error_flags(const ctrl_t *c) { return (c != NULL) ? c->err_flags : 0u; }

void ctrl_clear_errors(ctrl_t *c)
{
    if (c != NULL) {
        c->err_flags = 0u;
    }
}

static float ctrl_sgn(float x) { return (x > 0.0f) ? 1.0f : ((x < 0.0f) ? -1.0f : 0.0f); }

static float ctrl_clampf(float x, float lim) { return clampf(x, -lim, lim); }

/* Earth-frame DOF (eta index i) saturated? Body X/Y both map to earth x and y (yaw mixes them). */
static bool ctrl_dof_saturated(uint32_t body_mask, int i)
{
    if (i < 2) {
        return (body_mask & (CTRL_DOF_X | CTRL_DOF_Y)) != 0u;
    }
    return (body_mask & (1u << (unsigned)i)) != 0u;
}

/*
 * Integrator update with conditional anti-windup. inc: the integrator's increment; gain_sign:
 * sign of d(command)/d(integrator) (-1 for HSMC and PID, +1 for STA). Frozen when the DOF is
 * saturated and the increment would grow the command in the direction it already has.
 * Returns true when frozen or clamped.
 */
static bool ctrl_integrate(float *x, float inc, float gain_sign, float lim, bool saturated,
                           float tau_prev)
{
    bool flag = false;
    if (saturated && (gain_sign * inc * tau_prev) > 0.0f) {
        flag = true;
    } else {
        *x += inc;
    }
    if (fabsf(*x) > lim) {
        *x = ctrl_clampf(*x, lim);
        flag = true;
    }
    return flag;
}

static void ctrl_zero_output(ctrl_output *out)
{
    memset(out, 0, sizeof *out);
}

static int ctrl_fail(ctrl_t *c, ctrl_output *out, uint32_t flag, int code)
{
    c->err_flags |= flag;
    ++c->err_count;
    if (out != NULL) {
        ctrl_zero_output(out);
        out->error_flags = c->err_flags;
    }
    return code;
}

int ctrl_step(ctrl_t *c, const traj_ref *ref, const float eta_hat[6], const float nu_hat[6],
              float t_s, float dt_s, ctrl_output *out)
{
    if (c == NULL) {
        if (out != NULL) {
            ctrl_zero_output(out);
            out->error_flags = CTRL_ERR_ARG;
        }
        return CTRL_EARG;
    }
    if (ref == NULL || eta_hat == NULL || nu_hat == NULL || out == NULL) {
        return ctrl_fail(c, out, CTRL_ERR_ARG, CTRL_EARG);
    }
    if (!all_finite(ref->eta, 6) || !all_finite(ref->eta_dot, 6) ||
        !all_finite(ref->eta_ddot, 6) || !all_finite(eta_hat, 6) ||
        !all_finite(nu_hat, 6) || !isfinite(t_s)) {
        return ctrl_fail(c, out, CTRL_ERR_INPUT, CTRL_EINPUT);
    }
    if (!(dt_s > 0.0f && dt_s <= CTRL_DT_MAX_S)) {
        return ctrl_fail(c, out, CTRL_ERR_DT, CTRL_EINPUT);
    }

    ctrl_zero_output(out);
    kin6_j jac; /* J(eta_hat) once for J nu_hat here and J^T tau_eta (Eq. 35) below */
    kin6_prepare(eta_hat, &jac);
    float eta_dot_hat[6];
    (void)kin6_j_mul_prepared(&jac, nu_hat, eta_dot_hat); /* clamped near theta = +-90 deg:
                                                            finite */

    const ctrl_config *g = &c->cfg;
    const bool arm = (c->arm_pending != 0);
    if (arm) {
        c->t0_s = t_s;
        c->arm_pending = 0;
    }
    float el = t_s - c->t0_s;
    if (el < 0.0f) {
        el = 0.0f;
    }
    float integ[CTRL_NDOF];
    float tau_eta[6] = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
    uint32_t sat = 0u;
    for (int j = 0; j < CTRL_NDOF; ++j) {
        const int i = k_dof_idx[j];
        integ[j] = c->integ[j];
        if (((g->dof_mask >> (unsigned)i) & 1u) == 0u) {
            continue; /* not controlled: left to the restoring moment */
        }
        float e = eta_hat[i] - ref->eta[i];
        if (i == 5 || i == 3) {
            e = angle_wrap_pi(e);
        }
        const float ed = eta_dot_hat[i] - ref->eta_dot[i];
        const bool saturated = ctrl_dof_saturated(c->sat_mask, i);
        out->e[i] = e;
        out->e_dot[i] = ed;
        float u = 0.0f;
        bool flag = false;
        switch (c->kind) {
        case CTRL_HSMC: {
            const float s = ed + g->hsmc_alpha[j] * e; /* Eq. 21 */
            if (arm) {
                c->s0[j] = s;
            }
            const float sd = c->s0[j] * expf(-g->hsmc_k[j] * el); /* Eq. 21 */
            const float se = s - sd;
            const float f = (g->hsmc_sign > 0.5f) ? ctrl_sgn(se) : tanhf(se / g->hsmc_phi[j]);
            flag = ctrl_integrate(&integ[j], f * dt_s, -1.0f, g->hsmc_imax[j], saturated,
                                  c->tau_prev[j]);
            const float sr = se + g->hsmc_gamma[j] * integ[j]; /* Eqs. 22, 34 */
            u = -g->hsmc_kd[j] * sr;                           /* Eq. 23 */
            out->s[i] = s;
            out->s_eta[i] = se;
            out->s_r[i] = sr;
            break;
        }
        case CTRL_STA: {
            const float sg = ed + g->sta_lambda[j] * e;
            u = -g->sta_k1[j] * sqrtf(fabsf(sg)) * ctrl_sgn(sg) + integ[j];
            flag = ctrl_integrate(&integ[j], -g->sta_k2[j] * ctrl_sgn(sg) * dt_s, 1.0f,
                                  g->sta_vmax[j], saturated, c->tau_prev[j]);
            out->s[i] = sg;
            out->s_eta[i] = sg;
            out->s_r[i] = sg;
            break;
        }
        case CTRL_PID:
        default: {
            const float lim = (g->pid_ki[j] > 0.0f) ? g->pid_imax[j] / g->pid_ki[j] : 0.0f;
            flag = ctrl_integrate(&integ[j], e * dt_s, -1.0f, lim, saturated, c->tau_prev[j]);
            const float d = eta_dot_hat[i] - g->pid_dref * ref->eta_dot[i];
            u = -(g->pid_kp[j] * e + g->pid_ki[j] * integ[j] + g->pid_kd[j] * d);
            break;
        }
        }
        tau_eta[i] = u;
        if (flag) {
            sat |= 1u << (unsigned)i;
        }
    }

    float tau[6];
    (void)kin6_jt_mul_prepared(&jac, tau_eta, tau); /* Eq. 35 */
    if (!all_finite(tau, 6) || !all_finite(integ, CTRL_NDOF)) {
        ctrl_reset_state(c);
        return ctrl_fail(c, out, CTRL_ERR_NUMERIC, CTRL_ENUMERIC);
    }
    for (int j = 0; j < CTRL_NDOF; ++j) {
        c->integ[j] = integ[j];
        c->tau_prev[j] = tau_eta[k_dof_idx[j]];
    }
    memcpy(out->tau, tau, sizeof tau);
    memcpy(out->tau_eta, tau_eta, sizeof tau_eta);
    out->sat_flags = sat;
    out->error_flags = c->err_flags;
    return CTRL_OK;
}
