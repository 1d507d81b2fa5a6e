#include "math/vec3.h"

#include <math.h>

float v3_norm(vec3f a) { return sqrtf(v3_dot(a, a)); }

vec3f v3_normalized(vec3f a)
{
    const float n = v3_norm(a);
    if (!(n > 0.0f) || !isfinite(n)) {
        return v3(0.0f, 0.0f, 0.0f);
    }
    return v3_scale(a, 1.0f / n);
}

mat3f m3_identity(void)
{
    mat3f r = {{{1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, {0.0f, 0.0f, 1.0f}}};
    return r;
}

mat3f m3_skew(vec3f a)
{
    mat3f r = {{{0.0f, -a.z, a.y}, {a.z, 0.0f, -a.x}, {-a.y, a.x, 0.0f}}};
    return r;
}

vec3f m3_mul_v(const mat3f *a, vec3f v)
{
    return v3(a->m[0][0] * v.x + a->m[0][1] * v.y + a->m[0][2] * v.z,
              a->m[1][0] * v.x + a->m[1][1] * v.y + a->m[1][2] * v.z,
              a->m[2][0] * v.x + a->m[2][1] * v.y + a->m[2][2] * v.z);
}

vec3f m3_mul_tv(const mat3f *a, vec3f v)
{
    return v3(a->m[0][0] * v.x + a->m[1][0] * v.y + a->m[2][0] * v.z,
              a->m[0][1] * v.x + a->m[1][1] * v.y + a->m[2][1] * v.z,
              a->m[0][2] * v.x + a->m[1][2] * v.y + a->m[2][2] * v.z);
}

mat3f m3_mul(const mat3f *a, const mat3f *b)
{
    mat3f r;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            r.m[i][j] = a->m[i][0] * b->m[0][j] + a->m[i][1] * b->m[1][j] + a->m[i][2] * b->m[2][j];
        }
    }
    return r;
}

mat3f m3_transpose(const mat3f *a)
{
    mat3f r;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            r.m[i][j] = a->m[j][i];
        }
    }
    return r;
}

float m3_det(const mat3f *a)
{
    const float (*m)[3] = a->m;
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
           m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}
