/* Thrust allocation (alloc.h): weighted pseudo-inverse, and a box-constrained weighted
 * least-squares problem with priorities when a thruster saturates. */
#include "control/alloc.h"

#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <string.h>

#include "math/matn.h"

#define NMAX ROV_MAX_THRUSTERS
/* DOF sets the allocator accepts: X, Y, Z, N (4-DOF vehicles) and all six. */
#define DOFS4 0x27u
#define DOFS6 0x3fu
/* Rows served first when thrusters saturate: Z, K, M, N (eta indices 2..5). */
#define PRIO_ROWS 0x3cu

#define ALLOC_OFF2(m, i, j) (offsetof(alloc_config, m) + sizeof(float) * (size_t)(3 * (i) + (j)))
#define ALLOC_OFF1(m, i) (offsetof(alloc_config, m) + sizeof(float) * (size_t)(i))
#define ALLOC_T(n, i)                                                                   \
    {"alloc.t" #n ".x", "m", ALLOC_OFF2(pos_m, i, 0), -5.0f, 5.0f},                     \
        {"alloc.t" #n ".y", "m", ALLOC_OFF2(pos_m, i, 1), -5.0f, 5.0f},                 \
        {"alloc.t" #n ".z", "m", ALLOC_OFF2(pos_m, i, 2), -5.0f, 5.0f},                 \
        {"alloc.t" #n ".fmax", "N", ALLOC_OFF1(fmax_n, i), 0.1f, 1e4f},                 \
        {"alloc.t" #n ".fmin", "N", ALLOC_OFF1(fmin_n, i), -1e4f, -0.1f},               \
        {"alloc.t" #n ".weight", "", ALLOC_OFF1(weight, i), 1e-3f, 1e3f},               \
        {"alloc.t" #n ".ax", "", ALLOC_OFF2(axis, i, 0), -1.0f, 1.0f},                  \
        {"alloc.t" #n ".ay", "", ALLOC_OFF2(axis, i, 1), -1.0f, 1.0f},                  \
        {"alloc.t" #n ".az", "", ALLOC_OFF2(axis, i, 2), -1.0f, 1.0f}
#define ALLOC_PER_THRUSTER 9u

/* Append only (the CAN parameter service addresses entries by index): t1..t4 first. */
static const param_desc k_alloc_desc[] = {
    ALLOC_T(1, 0), ALLOC_T(2, 1), ALLOC_T(3, 2), ALLOC_T(4, 3),
    ALLOC_T(5, 4), ALLOC_T(6, 5), ALLOC_T(7, 6), ALLOC_T(8, 7),
};
static const param_table k_alloc_table = {k_alloc_desc,
                                          sizeof k_alloc_desc / sizeof k_alloc_desc[0]};

const param_table *alloc_param_table(void) { return &k_alloc_table; }

void alloc_config_default(alloc_config *c)
{
    if (c == NULL) {
        return;
    }
    memset(c, 0, sizeof *c); /* an image whose vehicle does not fit: alloc_init refuses */
    (void)alloc_config_from_vehicle(c, vehicle_default());
}

int alloc_config_from_vehicle(alloc_config *c, const vehicle_desc *v)
{
    if (c == NULL || v == NULL) {
        return ALLOC_EARG;
    }
    if (v->n_thrusters < 1u || v->n_thrusters > (uint32_t)NMAX) {
        return ALLOC_ERANGE;
    }
    memset(c, 0, sizeof *c);
    for (uint32_t i = 0; i < (uint32_t)NMAX; ++i) {
        c->weight[i] = 1.0f;
        if (i < v->n_thrusters) {
            const vehicle_thruster *t = &v->thr[i];
            memcpy(c->pos_m[i], t->pos_m, sizeof c->pos_m[i]);
            memcpy(c->axis[i], t->axis, sizeof c->axis[i]);
            c->fmax_n[i] = t->fmax_n;
            c->fmin_n[i] = t->fmin_n;
        } else {
            /* Unused slot: in range, so that listings and the parameter service accept it. */
            c->axis[i][0] = 1.0f;
            c->fmax_n[i] = 1.0f;
            c->fmin_n[i] = -1.0f;
        }
    }
    c->n_thrusters = v->n_thrusters;
    c->dof_mask = v->dof_mask;
    return ALLOC_OK;
}

static void qp_setup(alloc_t *a);

int alloc_init(alloc_t *a, const alloc_config *c)
{
    if (a == NULL || c == NULL) {
        return ALLOC_EARG;
    }
    const uint32_t n = c->n_thrusters;
    if (n < 1u || n > (uint32_t)NMAX || (c->dof_mask != DOFS4 && c->dof_mask != DOFS6)) {
        return ALLOC_ERANGE;
    }
    /* Only the used slots are validated: the table is t1..t8 in order, 9 entries each. */
    const param_table used = {k_alloc_table.desc, (size_t)n * ALLOC_PER_THRUSTER};
    if (param_validate(&used, c, NULL) != PARAM_OK) {
        return ALLOC_ERANGE;
    }
    int rows[6] = {0}; /* unused entries zero: the state is deterministic (compared bytewise) */
    uint32_t m = 0u;
    for (int r = 0; r < 6; ++r) {
        if ((c->dof_mask >> (unsigned)r) & 1u) {
            rows[m++] = r;
        }
    }
    if (n < m) {
        return ALLOC_ERANK;
    }
    float b[6][NMAX];
    memset(b, 0, sizeof b);
    for (uint32_t i = 0; i < n; ++i) {
        const float *ax = c->axis[i];
        const float *r = c->pos_m[i];
        const float nrm = sqrtf(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
        if (fabsf(nrm - 1.0f) > 1e-3f) {
            return ALLOC_ERANGE;
        }
        b[0][i] = ax[0];
        b[1][i] = ax[1];
        b[2][i] = ax[2];
        b[3][i] = r[1] * ax[2] - r[2] * ax[1]; /* r x a (Eq. 9) */
        b[4][i] = r[2] * ax[0] - r[0] * ax[2];
        b[5][i] = r[0] * ax[1] - r[1] * ax[0];
    }
    /* A = Bc W^-1 Bc^T (m x m, SPD when Bc has full rank). Bc W^-1 is formed on the fly and A
     * is factorised in place: alloc_init is on the board's deepest stack path (parameter
     * writes re-initialise the app). */
    float mm[36];
    float ainv[36];
    float amax = 0.0f;
    for (uint32_t r = 0; r < m; ++r) {
        for (uint32_t k = 0; k < m; ++k) {
            float s = 0.0f;
            for (uint32_t i = 0; i < n; ++i) {
                s += (b[rows[r]][i] / c->weight[i]) * b[rows[k]][i];
            }
            mm[r * m + k] = s;
        }
        amax = fmaxf(amax, mm[r * m + r]);
    }
    if (matn_cholesky(mm, mm, m) != MATN_OK) {
        return ALLOC_ERANK;
    }
    /* Relative pivot test: a tiny pivot means a near-singular layout (condition ~ 1e6+). */
    for (uint32_t r = 0; r < m; ++r) {
        if (!(mm[r * m + r] * mm[r * m + r] > 1e-6f * amax)) {
            return ALLOC_ERANK;
        }
    }
    /* pinv = (Bc W^-1)^T A^-1: column k of A^-1 by solving A x = e_k. */
    for (uint32_t k = 0; k < m; ++k) {
        float e[6] = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
        e[k] = 1.0f;
        matn_chol_solve(mm, e, e, m);
        for (uint32_t r = 0; r < m; ++r) {
            ainv[r * m + k] = e[r];
        }
    }
    memset(a, 0, sizeof *a);
    a->cfg = *c;
    a->m = m;
    memcpy(a->rows, rows, sizeof rows);
    memcpy(a->b, b, sizeof b);
    for (uint32_t i = 0; i < n; ++i) {
        for (uint32_t k = 0; k < m; ++k) {
            float s = 0.0f;
            for (uint32_t r = 0; r < m; ++r) {
                s += (b[rows[r]][i] / c->weight[i]) * ainv[r * m + k];
            }
            a->pinv[i][k] = s;
        }
    }
    qp_setup(a);
    return ALLOC_OK;
}

uint32_t alloc_thruster_count(const alloc_t *a) { return (a == NULL) ? 0u : a->cfg.n_thrusters; }

void alloc_forward(const alloc_t *a, const float *thrust_n, float tau_out[6])
{
    if (a == NULL || thrust_n == NULL || tau_out == NULL) {
        return;
    }
    for (int r = 0; r < 6; ++r) {
        float s = 0.0f;
        for (uint32_t i = 0; i < a->cfg.n_thrusters; ++i) {
            s += a->b[r][i] * thrust_n[i];
        }
        tau_out[r] = s;
    }
}

/* ---- the saturated problem: min 1/2 T^T H T - g^T T, fmin <= T <= fmax (alloc.h step 2) ---- */

/* g = Bc^T P tau_c into a's scratch (P and H: qp_setup). */
static void qp_build(alloc_t *a, const float tau[6])
{
    for (uint32_t i = 0; i < a->cfg.n_thrusters; ++i) {
        float gi = 0.0f;
        for (uint32_t k = 0; k < a->m; ++k) {
            gi += a->b[a->rows[k]][i] * a->qp_p[k] * tau[a->rows[k]];
        }
        a->qp_g[i] = gi;
    }
}

/* The configuration's part of the QP, once (alloc_init): row weights p, the Tikhonov factor
 * and H_ij = (Bc^T P Bc)_ij + reg / w_i [i = j]. */
static void qp_setup(alloc_t *a)
{
    float psum = 0.0f;
    for (uint32_t k = 0; k < a->m; ++k) {
        a->qp_p[k] = ((PRIO_ROWS >> (unsigned)a->rows[k]) & 1u) ? ALLOC_PRIO_WEIGHT : 1.0f;
        psum += a->qp_p[k];
    }
    a->qp_reg = ALLOC_REG_EPS * psum / (float)a->m;
    for (uint32_t i = 0; i < a->cfg.n_thrusters; ++i) {
        for (uint32_t j = 0; j < a->cfg.n_thrusters; ++j) {
            float s = 0.0f;
            for (uint32_t k = 0; k < a->m; ++k) {
                s += a->b[a->rows[k]][i] * a->qp_p[k] * a->b[a->rows[k]][j];
            }
            a->qp_hm[i][j] = s + ((i == j) ? a->qp_reg / a->cfg.weight[i] : 0.0f);
        }
    }
}

static float qp_h(const alloc_t *a, uint32_t i, uint32_t j) { return a->qp_hm[i][j]; }

/* Minimiser over the free variables with the others held at t: solves H_FF x_F = g_F - H_FA t_A.
 * Returns false if H_FF is not positive definite (cannot happen with reg > 0). */
static bool qp_face_min(alloc_t *a, const int8_t act[NMAX], const float t[NMAX], float x[NMAX])
{
    const uint32_t n = a->cfg.n_thrusters;
    uint32_t idx[NMAX];
    uint32_t nf = 0u;
    for (uint32_t i = 0; i < n; ++i) {
        x[i] = t[i];
        if (act[i] == 0) {
            idx[nf++] = i;
        }
    }
    if (nf == 0u) {
        return true;
    }
    float rhs[NMAX];
    for (uint32_t r = 0; r < nf; ++r) {
        float s = a->qp_g[idx[r]];
        for (uint32_t j = 0; j < n; ++j) {
            if (act[j] != 0) {
                s -= qp_h(a, idx[r], j) * t[j];
            }
        }
        rhs[r] = s;
        for (uint32_t k = 0; k < nf; ++k) {
            a->qp_f[r * nf + k] = qp_h(a, idx[r], idx[k]);
        }
    }
    if (matn_cholesky(a->qp_f, a->qp_f, nf) != MATN_OK) {
        return false;
    }
    matn_chol_solve(a->qp_f, rhs, rhs, nf);
    for (uint32_t r = 0; r < nf; ++r) {
        x[idx[r]] = rhs[r];
    }
    return true;
}

/* Primal active-set method for the box QP min 1/2 T^T H T - g^T T, fmin <= T <= fmax, from the
 * feasible T = 0 (fmin < 0 < fmax). act[i]: 0 free, -1 held at fmin, +1 held at fmax. Each step
 * moves towards the minimiser on the current face; the first bound on the way joins the active
 * set, and at the face minimiser the bound with the worst multiplier is freed (or, none left,
 * T is optimal). The iterate stays feasible throughout, so the bound on steps is safe. */
static void qp_solve(alloc_t *a, float t[NMAX])
{
    const uint32_t n = a->cfg.n_thrusters;
    const float *lo = a->cfg.fmin_n;
    const float *hi = a->cfg.fmax_n;
    int8_t act[NMAX];
    float x[NMAX];
    memset(act, 0, sizeof act);
    for (uint32_t i = 0; i < n; ++i) {
        t[i] = 0.0f;
    }
    for (int it = 0; it < ALLOC_MAX_ITER; ++it) {
        if (!qp_face_min(a, act, t, x)) {
            return;
        }
        float step = 1.0f;
        int block = -1;
        int8_t block_side = 0;
        for (uint32_t i = 0; i < n; ++i) {
            const float d = x[i] - t[i];
            if (act[i] != 0 || !(fabsf(d) > 0.0f)) {
                continue;
            }
            const float lim = (d > 0.0f) ? hi[i] : lo[i];
            const float s = (lim - t[i]) / d;
            if (s < step) {
                step = fmaxf(s, 0.0f);
                block = (int)i;
                block_side = (d > 0.0f) ? 1 : -1;
            }
        }
        for (uint32_t i = 0; i < n; ++i) {
            t[i] += step * (x[i] - t[i]);
        }
        if (block >= 0) {
            act[block] = block_side;
            t[block] = (block_side > 0) ? hi[block] : lo[block];
            continue;
        }
        /* The multiplier of bound i is the gradient (H t - g)_i: optimal when it pushes against
         * the bound (negative at fmax, positive at fmin). */
        int worst = -1;
        float wv = 0.0f;
        for (uint32_t i = 0; i < n; ++i) {
            if (act[i] == 0) {
                continue;
            }
            float grad = -a->qp_g[i];
            for (uint32_t j = 0; j < n; ++j) {
                grad += qp_h(a, i, j) * t[j];
            }
            const float wrong = (act[i] > 0) ? grad : -grad; /* > 0: freeing lowers the cost */
            if (wrong > wv) {
                wv = wrong;
                worst = (int)i;
            }
        }
        if (worst < 0) {
            return;
        }
        act[worst] = 0;
    }
}

void alloc_solve(alloc_t *a, const float tau[6], alloc_result *out)
{
    if (out == NULL) {
        return;
    }
    memset(out, 0, sizeof *out);
    out->scale = 1.0f;
    if (a == NULL || tau == NULL) {
        out->error_flags = ALLOC_ERR_INPUT;
        out->scale = 0.0f;
        return;
    }
    bool finite = true;
    for (int r = 0; r < 6; ++r) {
        if (!isfinite(tau[r])) {
            finite = false;
        }
    }
    if (!finite) {
        for (int r = 0; r < 6; ++r) {
            out->unallocated[r] = isfinite(tau[r]) ? tau[r] : 0.0f;
        }
        out->error_flags = ALLOC_ERR_INPUT;
        out->scale = 0.0f;
        return;
    }
    const uint32_t n = a->cfg.n_thrusters;
    float t[NMAX] = {0.0f};
    bool feasible = true;
    for (uint32_t i = 0; i < n; ++i) {
        float s = 0.0f;
        for (uint32_t k = 0; k < a->m; ++k) {
            s += a->pinv[i][k] * tau[a->rows[k]];
        }
        t[i] = s;
        if (s > a->cfg.fmax_n[i] || s < a->cfg.fmin_n[i]) {
            feasible = false;
        }
    }
    if (!feasible) {
        qp_build(a, tau);
        qp_solve(a, t);
        for (uint32_t i = 0; i < n; ++i) {
            /* Rounding must not leave a thruster a hair outside its limit. */
            t[i] = fminf(fmaxf(t[i], a->cfg.fmin_n[i]), a->cfg.fmax_n[i]);
        }
    }
    memcpy(out->thrust_n, t, sizeof(float) * n);
    float f[6];
    alloc_forward(a, out->thrust_n, f);
    for (int r = 0; r < 6; ++r) {
        out->unallocated[r] = tau[r] - f[r];
    }
    if (!feasible) {
        float dot = 0.0f;
        float nn = 0.0f;
        for (uint32_t k = 0; k < a->m; ++k) {
            const int r = a->rows[k];
            dot += tau[r] * f[r];
            nn += tau[r] * tau[r];
            if (fabsf(tau[r]) > 0.0f && fabsf(out->unallocated[r]) > 0.01f * fabsf(tau[r]) + 1e-3f) {
                out->sat_mask |= 1u << (unsigned)r;
            }
        }
        out->scale = (nn > 0.0f) ? fminf(fmaxf(dot / nn, 0.0f), 1.0f) : 1.0f;
    }
}

const char *alloc_param_note(const char *name)
{
    if (name == NULL || strncmp(name, "alloc.t", 7) != 0) {
        return NULL;
    }
    const int idx = param_find(&k_alloc_table, name);
    if (idx < 0) {
        return NULL;
    }
    const vehicle_desc *v = vehicle_default();
    uint32_t m = 0u;
    for (unsigned r = 0; r < 6u; ++r) {
        m += (v->dof_mask >> r) & 1u;
    }
    if ((uint32_t)idx / ALLOC_PER_THRUSTER >= v->n_thrusters) {
        return "no effect: the vehicle has fewer thrusters (docs/vehicles.md)";
    }
    const size_t n = strlen(name);
    static const char k_suffix[] = ".weight";
    const size_t ns = sizeof k_suffix - 1u;
    if (v->n_thrusters == m && n > ns && strcmp(name + n - ns, k_suffix) == 0) {
        return "no effect while the allocation is square (as many thrusters as allocated "
               "DOFs: the weighted pseudo-inverse of a square B is its inverse; saturated, only "
               "through the small Tikhonov term)";
    }
    return NULL;
}
