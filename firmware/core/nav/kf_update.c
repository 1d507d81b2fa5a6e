/*
 * Gated vector measurement update with sparse rows (kf_update.h; docs/nav.md section 6).
 * Where the Cortex-M4 time goes, and why the loops look as they do: U = P H^T walks one row
 * of P per non-zero of h (P is symmetric, so column idx is row idx: contiguous), S is m x m,
 * and the rank-m downdate reads and writes each element of one triangle of P once for all m
 * rows (sequential scalar updates would sweep P m times).
 */
#include "nav/kf_update.h"

#include <float.h>
#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <string.h>

#define NX KFU_NX

static int kfu_args_ok(const kfu_row *h, int m, float r, float gate)
{
    if (m < 1 || m > KFU_MAX_ROWS || !(r > 0.0f) || !(gate > 0.0f)) {
        return 0;
    }
    for (int i = 0; i < m; ++i) {
        if (h[i].n < 1u || h[i].n > KFU_MAX_NZ) {
            return 0;
        }
        for (unsigned k = 0; k < h[i].n; ++k) {
            if (h[i].idx[k] >= NX) {
                return 0;
            }
        }
    }
    return 1;
}

/* u = P h: one sweep of u for all (up to three) non-zeros. P is symmetric, so column idx of P
 * is row idx: contiguous. */
static void kfu_ph(const float P[NX][NX], const kfu_row *h, float u[NX])
{
    const float *p0 = P[h->idx[0]];
    const float v0 = h->val[0];
    if (h->n == 3u) {
        const float *p1 = P[h->idx[1]], *p2 = P[h->idx[2]];
        const float v1 = h->val[1], v2 = h->val[2];
        for (int i = 0; i < NX; ++i) {
            u[i] = p0[i] * v0 + p1[i] * v1 + p2[i] * v2;
        }
        return;
    }
    for (int i = 0; i < NX; ++i) {
        u[i] = p0[i] * v0;
    }
    if (h->n == 2u) {
        const float *p1 = P[h->idx[1]];
        const float v1 = h->val[1];
        for (int i = 0; i < NX; ++i) {
            u[i] += p1[i] * v1;
        }
    }
}

static float kfu_dot_row(const kfu_row *h, const float u[NX])
{
    if (h->n == 3u) { /* the DVL's and heading's rows: unrolled, the loop's order of sums */
        return (h->val[0] * u[h->idx[0]] + h->val[1] * u[h->idx[1]]) + h->val[2] * u[h->idx[2]];
    }
    float acc = 0.0f;
    for (unsigned k = 0; k < h->n; ++k) {
        acc += h->val[k] * u[h->idx[k]];
    }
    return acc;
}

/* Offsets of the contiguous gain vectors' rows after the first (literals, not int products). */
#define R1 15
#define R2 30
#define R3 45
#define R4 60
typedef char kfu_row_offsets_match[(R1 == NX && R2 == 2 * NX && R3 == 3 * NX && R4 == 4 * NX)
                                        ? 1
                                        : -1];

/* dx = sum_k c_k v_k and P <- P - sum_k g_k v_k v_k^T (k < n <= KFU_MAX_STACK) on the upper
 * triangle, mirrored: one pass over P for every row of the cycle. The n rows of v are
 * contiguous (row k at v + k NX: one pointer, constant offsets); the widths are 3 and 5 (the
 * DVL alone, the cycle's five rows), the rows from n to the width are scratch and zeroed (v
 * has at least 3 rows, 5 when n > 3). */
static void kfu_apply(float P[NX][NX], float (*v)[NX], const float *g, const float *c, int n,
                      float dx[NX])
{
    float gx[KFU_MAX_STACK], cx[KFU_MAX_STACK];
    for (int k = 0; k < KFU_MAX_STACK; ++k) {
        gx[k] = (k < n) ? g[k] : 0.0f;
        cx[k] = (k < n) ? c[k] : 0.0f;
    }
    const int width = (n <= 3) ? 3 : 5;
    if (n < width) {
        memset(v[n], 0, sizeof(float) * (size_t)(width - n) * NX);
    }
    const float *x = v[0];
    if (width == 3) {
        for (int i = 0; i < NX; ++i) {
            const float *xi = x + i;
            const float a0 = gx[0] * xi[0], a1 = gx[1] * xi[R1], a2 = gx[2] * xi[R2];
            dx[i] = cx[0] * xi[0] + cx[1] * xi[R1] + cx[2] * xi[R2];
            float *row = &P[i][i]; /* as below */
            float *col = &P[i][i];
            for (int j = i; j < NX; ++j) {
                const float *xj = x + j;
                const float p = *row - (a0 * xj[0] + a1 * xj[R1] + a2 * xj[R2]);
                *row++ = p;
                *col = p;
                col += NX;
            }
        }
        return;
    }
    for (int i = 0; i < NX; ++i) {
        const float *xi = x + i;
        const float a0 = gx[0] * xi[0], a1 = gx[1] * xi[R1], a2 = gx[2] * xi[R2];
        const float a3 = gx[3] * xi[R3], a4 = gx[4] * xi[R4];
        dx[i] = cx[0] * xi[0] + cx[1] * xi[R1] + cx[2] * xi[R2] + cx[3] * xi[R3] +
                cx[4] * xi[R4];
        /* Row i from the diagonal on, and its mirror down column i (one pointer each: the
         * mirror's address is one add a step). */
        float *row = &P[i][i];
        float *col = &P[i][i];
        for (int j = i; j < NX; ++j) {
            const float *xj = x + j;
            const float p = *row - (a0 * xj[0] + a1 * xj[R1] + a2 * xj[R2] +
                                    a3 * xj[R3] + a4 * xj[R4]);
            *row++ = p;
            *col = p;
            col += NX;
        }
    }
}

/* y -= a x over the 15 states (its own function: fewer live registers in the row loop). */
static void kfu_sub_scaled(float *restrict y, const float *restrict x, float a)
{
    for (int j = 0; j < NX; ++j) {
        y[j] -= a * x[j];
    }
}

/* y = (y - a x) - b z: two of the row's corrections in one pass over y (the same operations,
 * in the same order, as two kfu_sub_scaled; y is loaded and stored once, not twice). */
static void kfu_sub_scaled2(float *restrict y, const float *restrict x, float a,
                            const float *restrict z, float b)
{
    for (int j = 0; j < NX; ++j) {
        y[j] = (y[j] - a * x[j]) - b * z[j];
    }
}

static void kfu_stats_clear(kfu_stats *st)
{
    for (int i = 0; i < KFU_MAX_ROWS; ++i) {
        st->innov[i] = 0.0f;
        st->innov_var[i] = 0.0f;
    }
    st->nis = 0.0f;
    st->test_ratio = 0.0f;
}

/*
 * One block (one sensor's sample) of the stacked update, as rows K = n .. n + m - 1 after the n
 * rows already accepted this cycle. Row by row (the LDL^T of the stacked S, in the form of
 * sequential scalar updates on a P that is only downdated at the end):
 *   v_K = P h_K - sum_{l < K} v_l (h_K . v_l) / d_l   (= P_{K-1} h_K, P after the rows before)
 *   d_K = h_K . v_K + r,   e_K = y_K - sum_{l < K} e_l (h_K . v_l) / d_l
 * so e_K and d_K are the innovation and variance sequential updates would see, and the block's
 * NIS sum e_K^2 / d_K is the one of updating after the earlier sensors. Returns the block's
 * KFU_* outcome; only KFU_APPLIED keeps its rows (n grows by m).
 */
static int kfu_block_rows(const float P[NX][NX], kfu_block *b, float w[][NX], float *d,
                          float *e, int n)
{
    kfu_stats *st = b->st;
    kfu_stats_clear(st);
    float nis = 0.0f;
    bool ok = true;
    for (int i = 0; i < b->m; ++i) {
        const int K = n + i;
        const kfu_row *h = &b->h[i];
        float *vk = w[K];
        kfu_ph(P, h, vk);
        float var = kfu_dot_row(h, vk) + b->r; /* h P h^T + r, before this cycle's rows */
        float innov = b->y[i];                 /* against the earlier sensors' update */
        float ek = innov;
        float lk[KFU_MAX_STACK]; /* L's row K: every w[l] (l < K) is final, so first all of
                                    them, then the corrections of v_K two at a time */
        for (int l = 0; l < K; ++l) {
            const float a = kfu_dot_row(h, w[l]);
            const float lkl = a / d[l];
            lk[l] = lkl;
            ek -= lkl * e[l];
            if (l < n) {
                innov -= lkl * e[l];
                var -= lkl * a;
            }
        }
        int l = 0;
        for (; l + 1 < K; l += 2) {
            kfu_sub_scaled2(vk, w[l], lk[l], w[l + 1], lk[l + 1]);
        }
        if (l < K) {
            kfu_sub_scaled(vk, w[l], lk[l]);
        }
        const float dk = kfu_dot_row(h, vk) + b->r;
        st->innov[i] = innov;
        st->innov_var[i] = var;
        if (!(dk > 0.0f && dk <= FLT_MAX)) { /* not positive, NaN or inf: a one-compare
                                                  isfinite (newlib's is a call) */
            ok = false;
            d[K] = 1.0f; /* only read by this block's later rows, which are dropped too */
            e[K] = 0.0f;
            continue;
        }
        d[K] = dk;
        e[K] = ek;
        nis += ek * ek / dk;
    }
    if (!ok) {
        st->nis = INFINITY;
        st->test_ratio = INFINITY;
        return KFU_SINGULAR;
    }
    st->nis = nis;
    st->test_ratio = nis / b->gate;
    if (b->mode == KFU_MODE_TEST) {
        return KFU_TESTED;
    }
    return (b->mode == KFU_MODE_GATED && !(nis <= b->gate)) ? KFU_GATED : KFU_APPLIED;
}

static bool kfu_block_ok(const kfu_block *b)
{
    return b->h != NULL && b->y != NULL && b->st != NULL && kfu_args_ok(b->h, b->m, b->r, b->gate);
}

int kfu_update_stacked(float P[KFU_NX][KFU_NX], kfu_block *b, int nb, float dx[KFU_NX],
                       float w[][KFU_NX])
{
    if (P == NULL || b == NULL || dx == NULL || w == NULL || nb < 1) {
        return KFU_EARG;
    }
    int rows = 0;
    for (int k = 0; k < nb; ++k) {
        if (!kfu_block_ok(&b[k])) {
            return KFU_EARG;
        }
        rows += b[k].m;
    }
    if (rows > KFU_MAX_STACK) {
        return KFU_EARG;
    }
    float d[KFU_MAX_STACK], e[KFU_MAX_STACK];
    int n = 0;
    for (int k = 0; k < nb; ++k) {
        b[k].rc = kfu_block_rows((const float (*)[NX])P, &b[k], w, d, e, n);
        if (b[k].rc == KFU_APPLIED) {
            n += b[k].m;
        }
    }
    /* dx = sum_K v_K e_K / d_K; P <- P - sum_K v_K v_K^T / d_K (the optimal-gain update of
     * every accepted row at once). */
    if (n == 0) {
        memset(dx, 0, sizeof(float) * NX);
        return 0;
    }
    float g[KFU_MAX_STACK], c[KFU_MAX_STACK];
    for (int k = 0; k < n; ++k) {
        g[k] = 1.0f / d[k];
        c[k] = e[k] * g[k];
    }
    kfu_apply(P, w, g, c, n, dx);
    return n;
}

int kfu_update(float P[KFU_NX][KFU_NX], const kfu_row *h, int m, const float *y, float r,
               float gate, kfu_mode mode, float dx[KFU_NX], float w[KFU_MAX_ROWS][KFU_NX],
               kfu_stats *st)
{
    if (P == NULL || h == NULL || y == NULL || dx == NULL || w == NULL || st == NULL ||
        !kfu_args_ok(h, m, r, gate)) {
        return KFU_EARG;
    }
    kfu_block b = {h, m, y, r, gate, mode, st, KFU_EARG};
    (void)kfu_update_stacked(P, &b, 1, dx, w);
    return b.rc;
}
