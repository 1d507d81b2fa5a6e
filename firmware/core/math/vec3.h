/**
 * @file vec3.h
 * @brief float32 3-vectors and 3x3 matrices for the firmware core.
 *
 * Conventions (the whole core follows them):
 *  - Earth frame: NED (x north, y east, z down). Body frame: x forward, y starboard, z down
 *    (SNAME / Fossen).
 *  - Matrices are row-major: m[row][col].
 *  - A rotation matrix R "body to NED" maps body coordinates to NED: v_ned = R v_body.
 *  - Everything is float32; no function allocates, none can fail unless it says so, all are O(1).
 */
#ifndef ROV_MATH_VEC3_H
#define ROV_MATH_VEC3_H

typedef struct {
    float x, y, z;
} vec3f;

/** Row-major 3x3 matrix, m[row][col]. */
typedef struct {
    float m[3][3];
} mat3f;

static inline vec3f v3(float x, float y, float z)
{
    vec3f r = {x, y, z};
    return r;
}
static inline vec3f v3_add(vec3f a, vec3f b) { return v3(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline vec3f v3_sub(vec3f a, vec3f b) { return v3(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline vec3f v3_scale(vec3f a, float k) { return v3(a.x * k, a.y * k, a.z * k); }
static inline float v3_dot(vec3f a, vec3f b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline vec3f v3_cross(vec3f a, vec3f b)
{
    return v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
/** Euclidean norm. */
float v3_norm(vec3f a);
/** a / |a|; returns the zero vector when |a| is 0 or not finite. */
vec3f v3_normalized(vec3f a);

/** Identity matrix. */
mat3f m3_identity(void);
/** Skew-symmetric (cross-product) matrix: m3_skew(a) * b == a x b. */
mat3f m3_skew(vec3f a);
/** A * v */
vec3f m3_mul_v(const mat3f *a, vec3f v);
/** A^T * v (no transpose formed). */
vec3f m3_mul_tv(const mat3f *a, vec3f v);
/** A * B */
mat3f m3_mul(const mat3f *a, const mat3f *b);
/** A^T */
mat3f m3_transpose(const mat3f *a);
/** Determinant. */
float m3_det(const mat3f *a);

#endif /* ROV_MATH_VEC3_H */
