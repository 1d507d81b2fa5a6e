#include "math/matn.h"

#include <math.h>

void matn_identity(float *a, size_t n)
{
    for (size_t i = 0; i < n * n; ++i) {
        a[i] = 0.0f;
    }
    for (size_t i = 0; i < n; ++i) {
        a[i * n + i] = 1.0f;
    }
}

void matn_mul(float *c_out, const float *a, const float *b, size_t r, size_t k, size_t c)
{
    for (size_t i = 0; i < r; ++i) {
        for (size_t j = 0; j < c; ++j) {
            float s = 0.0f;
            for (size_t t = 0; t < k; ++t) {
                s += a[i * k + t] * b[t * c + j];
            }
            c_out[i * c + j] = s;
        }
    }
}

void matn_mul_tn(float *c_out, const float *a, const float *b, size_t r, size_t k, size_t c)
{
    for (size_t i = 0; i < r; ++i) {
        for (size_t j = 0; j < c; ++j) {
            float s = 0.0f;
            for (size_t t = 0; t < k; ++t) {
                s += a[t * r + i] * b[t * c + j];
            }
            c_out[i * c + j] = s;
        }
    }
}

void matn_mul_nt(float *c_out, const float *a, const float *b, size_t r, size_t k, size_t c)
{
    for (size_t i = 0; i < r; ++i) {
        for (size_t j = 0; j < c; ++j) {
            float s = 0.0f;
            for (size_t t = 0; t < k; ++t) {
                s += a[i * k + t] * b[j * k + t];
            }
            c_out[i * c + j] = s;
        }
    }
}

void matn_apat(float *p_out, const float *a, const float *p, float *work, size_t n)
{
    matn_mul(work, a, p, n, n, n); /* work = A P */
    for (size_t i = 0; i < n; ++i) {
        for (size_t j = i; j < n; ++j) {
            float s = 0.0f;
            for (size_t t = 0; t < n; ++t) {
                s += work[i * n + t] * a[j * n + t];
            }
            p_out[i * n + j] = s;
            p_out[j * n + i] = s;
        }
    }
}

void matn_symmetrise(float *p, size_t n)
{
    for (size_t i = 0; i < n; ++i) {
        for (size_t j = i + 1; j < n; ++j) {
            const float m = 0.5f * (p[i * n + j] + p[j * n + i]);
            p[i * n + j] = m;
            p[j * n + i] = m;
        }
    }
}

int matn_cholesky(float *l_out, const float *a, size_t n)
{
    if (n == 0 || n > MATN_MAX_DIM) {
        return MATN_EDIM;
    }
    /* Cholesky-Banachiewicz, row by row; reads a[i][j] for j <= i before writing l[i][j],
     * so l_out == a works. */
    for (size_t i = 0; i < n; ++i) {
        for (size_t j = 0; j <= i; ++j) {
            float s = a[i * n + j];
            for (size_t k = 0; k < j; ++k) {
                s -= l_out[i * n + k] * l_out[j * n + k];
            }
            if (i == j) {
                if (!(s > 0.0f) || !isfinite(s)) {
                    return MATN_ENOTPD;
                }
                l_out[i * n + i] = sqrtf(s);
            } else {
                l_out[i * n + j] = s / l_out[j * n + j];
            }
        }
        for (size_t j = i + 1; j < n; ++j) {
            l_out[i * n + j] = 0.0f;
        }
    }
    return MATN_OK;
}

void matn_chol_solve(const float *l, const float *b, float *x, size_t n)
{
    /* Forward: L y = b (y stored in x). */
    for (size_t i = 0; i < n; ++i) {
        float s = b[i];
        for (size_t k = 0; k < i; ++k) {
            s -= l[i * n + k] * x[k];
        }
        x[i] = s / l[i * n + i];
    }
    /* Backward: L^T x = y. */
    for (size_t ii = n; ii-- > 0;) {
        float s = x[ii];
        for (size_t k = ii + 1; k < n; ++k) {
            s -= l[k * n + ii] * x[k];
        }
        x[ii] = s / l[ii * n + ii];
    }
}
