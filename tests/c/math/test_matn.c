/* Dense matrix routines of the Kalman filter: products, A P A^T, Cholesky on SPD / non-SPD. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "math/matn.h"
#include "math/vec3.h"
#include "test_util.h"

#define N 15

static void random_matrix(test_rng *r, float *a, size_t rows, size_t cols)
{
    for (size_t i = 0; i < rows * cols; ++i) {
        a[i] = test_rng_uniform(r, -1.0f, 1.0f);
    }
}

/* SPD matrix: B B^T + n I. */
static void random_spd(test_rng *r, float *p, size_t n)
{
    float b[N * N];
    random_matrix(r, b, n, n);
    matn_mul_nt(p, b, b, n, n, n);
    for (size_t i = 0; i < n; ++i) {
        p[i * n + i] += (float)n;
    }
}

static void test_matn_mul_known_values(void **state)
{
    (void)state;
    const float a[6] = {1, 2, 3, 4, 5, 6}; /* 2x3 */
    const float b[6] = {7, 8, 9, 10, 11, 12}; /* 3x2 */
    float c[4];
    matn_mul(c, a, b, 2, 3, 2);
    assert_float_equal(c[0], 58.0f, 0.0f);
    assert_float_equal(c[1], 64.0f, 0.0f);
    assert_float_equal(c[2], 139.0f, 0.0f);
    assert_float_equal(c[3], 154.0f, 0.0f);
    /* A^T A via mul_tn (A is 2x3 -> 3x3) and A A^T via mul_nt (2x2). */
    float ata[9], aat[4];
    matn_mul_tn(ata, a, a, 3, 2, 3);
    assert_float_equal(ata[0], 17.0f, 0.0f); /* 1*1 + 4*4 */
    assert_float_equal(ata[1], 22.0f, 0.0f); /* 1*2 + 4*5 */
    assert_float_equal(ata[8], 45.0f, 0.0f); /* 3*3 + 6*6 */
    matn_mul_nt(aat, a, a, 2, 3, 2);
    assert_float_equal(aat[0], 14.0f, 0.0f);
    assert_float_equal(aat[1], 32.0f, 0.0f);
    assert_float_equal(aat[3], 77.0f, 0.0f);
}

static void test_matn_apat_matches_two_products_and_is_symmetric(void **state)
{
    (void)state;
    test_rng rng = {21u};
    float a[N * N], p[N * N], out[N * N], work[N * N], ap[N * N], ref[N * N];
    random_matrix(&rng, a, N, N);
    random_spd(&rng, p, N);
    matn_apat(out, a, p, work, N);
    matn_mul(ap, a, p, N, N, N);
    matn_mul_nt(ref, ap, a, N, N, N);
    for (size_t i = 0; i < N; ++i) {
        for (size_t j = 0; j < N; ++j) {
            assert_float_equal(out[i * N + j], ref[i * N + j], 1e-3f);
            assert_float_equal(out[i * N + j], out[j * N + i], 0.0f);
        }
    }
}

static void test_matn_symmetrise(void **state)
{
    (void)state;
    float p[4] = {1.0f, 2.0f, 4.0f, 3.0f};
    matn_symmetrise(p, 2);
    assert_float_equal(p[1], 3.0f, 0.0f);
    assert_float_equal(p[2], 3.0f, 0.0f);
    assert_float_equal(p[0], 1.0f, 0.0f);
}

static void test_matn_cholesky_reconstructs_spd_and_solves(void **state)
{
    (void)state;
    test_rng rng = {22u};
    for (int rep = 0; rep < 50; ++rep) {
        float p[N * N], l[N * N], llt[N * N], b[N], x[N], px[N];
        random_spd(&rng, p, N);
        assert_int_equal(matn_cholesky(l, p, N), MATN_OK);
        matn_mul_nt(llt, l, l, N, N, N);
        for (size_t i = 0; i < N * N; ++i) {
            assert_float_equal(llt[i], p[i], 1e-4f * (float)N);
        }
        for (size_t i = 0; i < N; ++i) {
            for (size_t j = i + 1; j < N; ++j) {
                assert_float_equal(l[i * N + j], 0.0f, 0.0f);
            }
        }
        random_matrix(&rng, b, N, 1);
        matn_chol_solve(l, b, x, N);
        matn_mul(px, p, x, N, N, 1);
        for (size_t i = 0; i < N; ++i) {
            assert_float_equal(px[i], b[i], 1e-4f);
        }
    }
    /* In place, 2x2 known: [[4, 2], [2, 3]] = L L^T with L = [[2, 0], [1, sqrt(2)]]. */
    float a[4] = {4.0f, 2.0f, 2.0f, 3.0f};
    assert_int_equal(matn_cholesky(a, a, 2), MATN_OK);
    assert_float_equal(a[0], 2.0f, 1e-7f);
    assert_float_equal(a[2], 1.0f, 1e-7f);
    assert_float_equal(a[3], sqrtf(2.0f), 1e-6f);
    assert_float_equal(a[1], 0.0f, 0.0f);
}

static void test_matn_cholesky_rejects_non_spd(void **state)
{
    (void)state;
    float l[9];
    /* Indefinite: eigenvalues 3 and -1. */
    const float indef[4] = {1.0f, 2.0f, 2.0f, 1.0f};
    assert_int_equal(matn_cholesky(l, indef, 2), MATN_ENOTPD);
    /* Singular (PSD, not PD). */
    const float sing[9] = {1, 1, 0, 1, 1, 0, 0, 0, 1};
    assert_int_equal(matn_cholesky(l, sing, 3), MATN_ENOTPD);
    /* Negative diagonal. */
    const float neg[1] = {-1.0f};
    assert_int_equal(matn_cholesky(l, neg, 1), MATN_ENOTPD);
    /* NaN. */
    const float nan1[1] = {NAN};
    assert_int_equal(matn_cholesky(l, nan1, 1), MATN_ENOTPD);
    /* Bad dimensions. */
    assert_int_equal(matn_cholesky(l, neg, 0), MATN_EDIM);
    assert_int_equal(matn_cholesky(l, neg, MATN_MAX_DIM + 1), MATN_EDIM);
}

static void test_matn_identity(void **state)
{
    (void)state;
    float i3[9];
    matn_identity(i3, 3);
    for (size_t i = 0; i < 3; ++i) {
        for (size_t j = 0; j < 3; ++j) {
            assert_float_equal(i3[i * 3 + j], (i == j) ? 1.0f : 0.0f, 0.0f);
        }
    }
}

static void test_vec3_skew_is_cross_product(void **state)
{
    (void)state;
    test_rng rng = {23u};
    for (int n = 0; n < 200; ++n) {
        const vec3f a = v3(test_rng_uniform(&rng, -1, 1), test_rng_uniform(&rng, -1, 1),
                           test_rng_uniform(&rng, -1, 1));
        const vec3f b = v3(test_rng_uniform(&rng, -1, 1), test_rng_uniform(&rng, -1, 1),
                           test_rng_uniform(&rng, -1, 1));
        const mat3f s = m3_skew(a);
        const vec3f c1 = m3_mul_v(&s, b);
        const vec3f c2 = v3_cross(a, b);
        assert_float_equal(c1.x, c2.x, 1e-6f);
        assert_float_equal(c1.y, c2.y, 1e-6f);
        assert_float_equal(c1.z, c2.z, 1e-6f);
        const vec3f t = m3_mul_tv(&s, b); /* S^T b = -a x b */
        assert_float_equal(t.x, -c2.x, 1e-6f);
    }
    const vec3f z = v3_normalized(v3(0, 0, 0));
    assert_float_equal(z.x, 0.0f, 0.0f);
    const vec3f u = v3_normalized(v3(3, 0, 4));
    assert_float_equal(u.x, 0.6f, 1e-7f);
    assert_float_equal(v3_norm(v3(3, 0, 4)), 5.0f, 1e-6f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_matn_mul_known_values),
        cmocka_unit_test(test_matn_apat_matches_two_products_and_is_symmetric),
        cmocka_unit_test(test_matn_symmetrise),
        cmocka_unit_test(test_matn_cholesky_reconstructs_spd_and_solves),
        cmocka_unit_test(test_matn_cholesky_rejects_non_spd),
        cmocka_unit_test(test_matn_identity),
        cmocka_unit_test(test_vec3_skew_is_cross_product),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
