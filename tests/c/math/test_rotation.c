/* Rotation representations: known values and properties over many random attitudes. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "math/angle.h"
#include "math/rotation.h"
#include "test_util.h"

#define N_RANDOM 2000

static euler3f random_euler(test_rng *r)
{
    /* Stay 1 deg away from gimbal lock: the round-trip there is tested separately. */
    euler3f e = {test_rng_uniform(r, -ROV_PI_F, ROV_PI_F),
                 test_rng_uniform(r, -89.0f * ROV_DEG2RAD_F, 89.0f * ROV_DEG2RAD_F),
                 test_rng_uniform(r, -ROV_PI_F, ROV_PI_F)};
    return e;
}

static void assert_mat_near(const mat3f *a, const mat3f *b, float tol)
{
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            assert_float_equal(a->m[i][j], b->m[i][j], tol);
        }
    }
}

static void test_rotation_known_yaw_90_maps_body_x_to_east(void **state)
{
    (void)state;
    const euler3f e = {0.0f, 0.0f, 0.5f * ROV_PI_F};
    const mat3f r = rot_from_euler(e);
    const vec3f v = m3_mul_v(&r, v3(1.0f, 0.0f, 0.0f));
    assert_float_equal(v.x, 0.0f, 1e-6f);
    assert_float_equal(v.y, 1.0f, 1e-6f);
    assert_float_equal(v.z, 0.0f, 1e-6f);
    /* Positive pitch (nose up) maps body x to "up" = -z in NED. */
    const euler3f ep = {0.0f, 0.3f, 0.0f};
    const mat3f rp = rot_from_euler(ep);
    const vec3f vp = m3_mul_v(&rp, v3(1.0f, 0.0f, 0.0f));
    assert_float_equal(vp.z, -sinf(0.3f), 1e-6f);
    /* Positive roll (starboard down) maps body y to +z (down). */
    const euler3f er = {0.2f, 0.0f, 0.0f};
    const mat3f rr = rot_from_euler(er);
    const vec3f vr = m3_mul_v(&rr, v3(0.0f, 1.0f, 0.0f));
    assert_float_equal(vr.z, sinf(0.2f), 1e-6f);
}

static void test_rotation_matrix_is_orthonormal_with_det_one(void **state)
{
    (void)state;
    test_rng rng = {0x1234567u};
    for (int n = 0; n < N_RANDOM; ++n) {
        const mat3f r = rot_from_euler(random_euler(&rng));
        const mat3f rt = m3_transpose(&r);
        const mat3f rrt = m3_mul(&r, &rt);
        const mat3f i3 = m3_identity();
        assert_mat_near(&rrt, &i3, 2e-6f);
        assert_float_equal(m3_det(&r), 1.0f, 2e-6f);
    }
}

static void test_rotation_euler_matrix_euler_round_trip(void **state)
{
    (void)state;
    test_rng rng = {42u};
    for (int n = 0; n < N_RANDOM; ++n) {
        const euler3f e = random_euler(&rng);
        const mat3f r = rot_from_euler(e);
        const euler3f e2 = euler_from_rot(&r);
        assert_float_equal(angle_wrap_pi(e2.phi - e.phi), 0.0f, 5e-4f);
        assert_float_equal(e2.theta, e.theta, 5e-4f);
        assert_float_equal(angle_wrap_pi(e2.psi - e.psi), 0.0f, 5e-4f);
    }
}

static void test_rotation_quat_matrix_quat_round_trip(void **state)
{
    (void)state;
    test_rng rng = {7u};
    for (int n = 0; n < N_RANDOM; ++n) {
        /* Uniform random unit quaternion (Gaussian components): covers all of Shepperd's
         * branches, including those where w is small. */
        quatf q = {(float)test_rng_normal(&rng), (float)test_rng_normal(&rng),
                   (float)test_rng_normal(&rng), (float)test_rng_normal(&rng)};
        q = quat_normalized(q);
        const mat3f r = rot_from_quat(q);
        const quatf q2 = quat_from_rot(&r);
        /* q and -q are the same rotation: both are normalised to w >= 0. */
        const float dot = q.w * q2.w + q.x * q2.x + q.y * q2.y + q.z * q2.z;
        assert_float_equal(fabsf(dot), 1.0f, 1e-5f);
        assert_float_equal(m3_det(&r), 1.0f, 5e-6f);
    }
}

static void test_rotation_quat_from_euler_matches_matrix(void **state)
{
    (void)state;
    test_rng rng = {99u};
    for (int n = 0; n < N_RANDOM; ++n) {
        const euler3f e = random_euler(&rng);
        const mat3f r1 = rot_from_euler(e);
        const mat3f r2 = rot_from_quat(quat_from_euler(e));
        assert_mat_near(&r1, &r2, 3e-6f);
        const euler3f e2 = euler_from_quat(quat_from_euler(e));
        assert_float_equal(angle_wrap_pi(e2.psi - e.psi), 0.0f, 5e-4f);
    }
}

static void test_rotation_quat_rotate_equals_matrix_and_product_composes(void **state)
{
    (void)state;
    test_rng rng = {5u};
    for (int n = 0; n < 500; ++n) {
        const quatf a = quat_from_euler(random_euler(&rng));
        const quatf b = quat_from_euler(random_euler(&rng));
        const vec3f v = v3(test_rng_uniform(&rng, -2, 2), test_rng_uniform(&rng, -2, 2),
                           test_rng_uniform(&rng, -2, 2));
        const mat3f ra = rot_from_quat(a);
        const vec3f v1 = quat_rotate(a, v);
        const vec3f v2 = m3_mul_v(&ra, v);
        assert_float_equal(v1.x, v2.x, 1e-5f);
        assert_float_equal(v1.y, v2.y, 1e-5f);
        assert_float_equal(v1.z, v2.z, 1e-5f);
        /* R(a (x) b) = R(a) R(b) */
        const mat3f rb = rot_from_quat(b);
        const mat3f rab = m3_mul(&ra, &rb);
        const mat3f rq = rot_from_quat(quat_mul(a, b));
        assert_mat_near(&rab, &rq, 5e-6f);
    }
}

static void test_rotation_rotvec_exp_map_small_and_large(void **state)
{
    (void)state;
    /* 90 deg about z: identical to yaw 90. */
    const quatf q = quat_from_rotvec(v3(0.0f, 0.0f, 0.5f * ROV_PI_F));
    const euler3f e = euler_from_quat(q);
    assert_float_equal(e.psi, 0.5f * ROV_PI_F, 1e-6f);
    assert_float_equal(e.phi, 0.0f, 1e-6f);
    /* A tiny increment keeps unit norm and the first-order value. */
    const quatf d = quat_from_rotvec(v3(1e-5f, -2e-5f, 3e-5f));
    assert_float_equal(d.x, 0.5e-5f, 1e-12f);
    assert_float_equal(d.y, -1e-5f, 1e-12f);
    assert_float_equal(d.z, 1.5e-5f, 1e-12f);
    assert_float_equal(d.w * d.w + d.x * d.x + d.y * d.y + d.z * d.z, 1.0f, 1e-7f);
    /* Continuity across the series/closed-form switch (|rv| = 1e-3). */
    const quatf s1 = quat_from_rotvec(v3(0.999e-3f, 0, 0));
    const quatf s2 = quat_from_rotvec(v3(1.001e-3f, 0, 0));
    assert_float_equal(s2.x - s1.x, 1e-6f, 1e-9f);
}

static void test_rotation_gimbal_lock_keeps_the_rotation(void **state)
{
    (void)state;
    const float thetas[2] = {0.5f * ROV_PI_F, -0.5f * ROV_PI_F};
    for (int i = 0; i < 2; ++i) {
        const euler3f e = {0.4f, thetas[i], 1.1f};
        const mat3f r = rot_from_euler(e);
        const euler3f e2 = euler_from_rot(&r);
        assert_true(isfinite(e2.phi) && isfinite(e2.psi));
        assert_float_equal(e2.phi, 0.0f, 0.0f);
        const mat3f r2 = rot_from_euler(e2);
        assert_mat_near(&r, &r2, 1e-5f);
    }
}

static void test_angle_wrap_pi(void **state)
{
    (void)state;
    assert_float_equal(angle_wrap_pi(0.0f), 0.0f, 0.0f);
    assert_float_equal(angle_wrap_pi(ROV_PI_F), -ROV_PI_F, 1e-6f);
    assert_float_equal(angle_wrap_pi(-ROV_PI_F), -ROV_PI_F, 1e-6f);
    assert_float_equal(angle_wrap_pi(3.0f * ROV_PI_F + 0.1f), -ROV_PI_F + 0.1f, 1e-5f);
    assert_float_equal(angle_wrap_pi(-7.0f), -7.0f + ROV_TWO_PI_F, 1e-5f);
    assert_float_equal(angle_wrap_pi(1000.0f), 1000.0f - 159.0f * ROV_TWO_PI_F, 1e-3f);
    test_rng rng = {3u};
    for (int n = 0; n < N_RANDOM; ++n) {
        const float a = test_rng_uniform(&rng, -100.0f, 100.0f);
        const float w = angle_wrap_pi(a);
        assert_true(w >= -ROV_PI_F && w < ROV_PI_F);
        assert_float_equal(sinf(w), sinf(a), 1e-4f);
        assert_float_equal(cosf(w), cosf(a), 1e-4f);
    }
    assert_true(isnan(angle_wrap_pi(NAN)));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rotation_known_yaw_90_maps_body_x_to_east),
        cmocka_unit_test(test_rotation_matrix_is_orthonormal_with_det_one),
        cmocka_unit_test(test_rotation_euler_matrix_euler_round_trip),
        cmocka_unit_test(test_rotation_quat_matrix_quat_round_trip),
        cmocka_unit_test(test_rotation_quat_from_euler_matches_matrix),
        cmocka_unit_test(test_rotation_quat_rotate_equals_matrix_and_product_composes),
        cmocka_unit_test(test_rotation_rotvec_exp_map_small_and_large),
        cmocka_unit_test(test_rotation_gimbal_lock_keeps_the_rotation),
        cmocka_unit_test(test_angle_wrap_pi),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
