#include "math/rotation.h"

#include <math.h>

#include "math/clampf.h"

quatf quat_identity(void)
{
    quatf q = {1.0f, 0.0f, 0.0f, 0.0f};
    return q;
}

quatf quat_mul(quatf a, quatf b)
{
    quatf r;
    r.w = a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z;
    r.x = a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y;
    r.y = a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x;
    r.z = a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w;
    return r;
}

quatf quat_conj(quatf q)
{
    quatf r = {q.w, -q.x, -q.y, -q.z};
    return r;
}

quatf quat_normalized(quatf q)
{
    const float n = sqrtf(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    if (!(n > 0.0f) || !isfinite(n)) {
        return quat_identity();
    }
    const float k = (q.w < 0.0f) ? -1.0f / n : 1.0f / n;
    quatf r = {q.w * k, q.x * k, q.y * k, q.z * k};
    return r;
}

vec3f quat_rotate(quatf q, vec3f v)
{
    /* v' = v + 2w (u x v) + 2 u x (u x v), u = vector part: 2 crosses instead of 2 products. */
    const vec3f u = v3(q.x, q.y, q.z);
    const vec3f t = v3_scale(v3_cross(u, v), 2.0f);
    return v3_add(v3_add(v, v3_scale(t, q.w)), v3_cross(u, t));
}

quatf quat_from_rotvec(vec3f rv)
{
    const float a2 = v3_dot(rv, rv);
    float w;
    float k; /* sinf(a/2) / a */
    if (a2 < 1e-6f) {
        w = 1.0f - a2 / 8.0f;
        k = 0.5f - a2 / 48.0f;
    } else {
        const float a = sqrtf(a2);
        w = cosf(0.5f * a);
        k = sinf(0.5f * a) / a;
    }
    quatf q = {w, rv.x * k, rv.y * k, rv.z * k};
    return q;
}

mat3f rot_from_quat(quatf q)
{
    const float xx = q.x * q.x, yy = q.y * q.y, zz = q.z * q.z;
    const float xy = q.x * q.y, xz = q.x * q.z, yz = q.y * q.z;
    const float wx = q.w * q.x, wy = q.w * q.y, wz = q.w * q.z;
    mat3f r = {{{1.0f - 2.0f * (yy + zz), 2.0f * (xy - wz), 2.0f * (xz + wy)},
                {2.0f * (xy + wz), 1.0f - 2.0f * (xx + zz), 2.0f * (yz - wx)},
                {2.0f * (xz - wy), 2.0f * (yz + wx), 1.0f - 2.0f * (xx + yy)}}};
    return r;
}

quatf quat_from_rot(const mat3f *r)
{
    const float (*m)[3] = r->m;
    const float tr = m[0][0] + m[1][1] + m[2][2];
    quatf q;
    if (tr > m[0][0] && tr > m[1][1] && tr > m[2][2]) {
        const float s = 2.0f * sqrtf(1.0f + tr); /* s = 4w */
        q.w = 0.25f * s;
        q.x = (m[2][1] - m[1][2]) / s;
        q.y = (m[0][2] - m[2][0]) / s;
        q.z = (m[1][0] - m[0][1]) / s;
    } else if (m[0][0] > m[1][1] && m[0][0] > m[2][2]) {
        const float s = 2.0f * sqrtf(fmaxf(1.0f + m[0][0] - m[1][1] - m[2][2], 0.0f)); /* 4x */
        q.w = (m[2][1] - m[1][2]) / s;
        q.x = 0.25f * s;
        q.y = (m[0][1] + m[1][0]) / s;
        q.z = (m[0][2] + m[2][0]) / s;
    } else if (m[1][1] > m[2][2]) {
        const float s = 2.0f * sqrtf(fmaxf(1.0f + m[1][1] - m[0][0] - m[2][2], 0.0f)); /* 4y */
        q.w = (m[0][2] - m[2][0]) / s;
        q.x = (m[0][1] + m[1][0]) / s;
        q.y = 0.25f * s;
        q.z = (m[1][2] + m[2][1]) / s;
    } else {
        const float s = 2.0f * sqrtf(fmaxf(1.0f + m[2][2] - m[0][0] - m[1][1], 0.0f)); /* 4z */
        q.w = (m[1][0] - m[0][1]) / s;
        q.x = (m[0][2] + m[2][0]) / s;
        q.y = (m[1][2] + m[2][1]) / s;
        q.z = 0.25f * s;
    }
    return quat_normalized(q);
}

mat3f rot_from_euler(euler3f e)
{
    return rot_from_euler_sc(sinf(e.phi), cosf(e.phi), sinf(e.theta), cosf(e.theta),
                             sinf(e.psi), cosf(e.psi));
}

mat3f rot_from_euler_sc(float sf, float cf, float st, float ct, float sp, float cp)
{
    /* Fossen (2011) Eq. 2.18 */
    mat3f r = {{{cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st},
                {sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf},
                {-st, ct * sf, ct * cf}}};
    return r;
}

euler3f euler_from_rot(const mat3f *r)
{
    const float (*m)[3] = r->m;
    euler3f e;
    const float s = clampf(-m[2][0], -1.0f, 1.0f);
    e.theta = asinf(s);
    /* cosf(theta)^2 = 1 - m20^2; below ~1e-10 the roll/yaw split is numerically lost. */
    const float c2 = m[2][1] * m[2][1] + m[2][2] * m[2][2];
    if (c2 < 1e-10f) {
        e.phi = 0.0f;
        /* With phi = 0: m01 = -sinf(psi), m11 = cosf(psi) (for either sign of theta). */
        e.psi = atan2f(-m[0][1], m[1][1]);
    } else {
        e.phi = atan2f(m[2][1], m[2][2]);
        e.psi = atan2f(m[1][0], m[0][0]);
    }
    return e;
}

quatf quat_from_euler(euler3f e)
{
    const float cf = cosf(0.5f * e.phi), sf = sinf(0.5f * e.phi);
    const float ct = cosf(0.5f * e.theta), st = sinf(0.5f * e.theta);
    const float cp = cosf(0.5f * e.psi), sp = sinf(0.5f * e.psi);
    /* q = qz(psi) (x) qy(theta) (x) qx(phi) */
    quatf q = {cf * ct * cp + sf * st * sp, sf * ct * cp - cf * st * sp,
               cf * st * cp + sf * ct * sp, cf * ct * sp - sf * st * cp};
    return quat_normalized(q);
}

euler3f euler_from_quat(quatf q)
{
    const mat3f r = rot_from_quat(q);
    return euler_from_rot(&r);
}
