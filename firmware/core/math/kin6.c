#include "math/kin6.h"

#include <math.h>

void kin6_prepare(const float eta[6], kin6_j *j)
{
    const float sphi = sinf(eta[3]), cphi = cosf(eta[3]);
    const float stheta = sinf(eta[4]), ctheta = cosf(eta[4]);
    j->r = rot_from_euler_sc(sphi, cphi, stheta, ctheta, sinf(eta[5]), cosf(eta[5]));
    j->sphi = sphi;
    j->cphi = cphi;
    j->ctheta = ctheta; /* T's cos(theta), clamped away from 0 (see the header); R's is not */
    j->status = KIN6_OK;
    if (fabsf(ctheta) < KIN6_COS_THETA_MIN) {
        j->ctheta = (ctheta < 0.0f) ? -KIN6_COS_THETA_MIN : KIN6_COS_THETA_MIN;
        j->status = KIN6_CLAMPED;
    }
    j->ttheta = stheta / j->ctheta;
}

int kin6_j_mul_prepared(const kin6_j *t, const float nu[6], float eta_dot[6])
{
    const vec3f p = m3_mul_v(&t->r, v3(nu[0], nu[1], nu[2]));
    const float p_ = nu[3], q_ = nu[4], r_ = nu[5];
    eta_dot[0] = p.x;
    eta_dot[1] = p.y;
    eta_dot[2] = p.z;
    eta_dot[3] = p_ + t->ttheta * (t->sphi * q_ + t->cphi * r_);
    eta_dot[4] = t->cphi * q_ - t->sphi * r_;
    eta_dot[5] = (t->sphi * q_ + t->cphi * r_) / t->ctheta;
    return t->status;
}

int kin6_jt_mul_prepared(const kin6_j *t, const float f[6], float out[6])
{
    const vec3f p = m3_mul_tv(&t->r, v3(f[0], f[1], f[2]));
    out[0] = p.x;
    out[1] = p.y;
    out[2] = p.z;
    /* T^T f2 */
    out[3] = f[3];
    out[4] = t->sphi * t->ttheta * f[3] + t->cphi * f[4] + t->sphi / t->ctheta * f[5];
    out[5] = t->cphi * t->ttheta * f[3] - t->sphi * f[4] + t->cphi / t->ctheta * f[5];
    return t->status;
}

int kin6_j_mul(const float eta[6], const float nu[6], float eta_dot[6])
{
    kin6_j t;
    kin6_prepare(eta, &t);
    return kin6_j_mul_prepared(&t, nu, eta_dot);
}

int kin6_jt_mul(const float eta[6], const float f[6], float out[6])
{
    kin6_j t;
    kin6_prepare(eta, &t);
    return kin6_jt_mul_prepared(&t, f, out);
}

void kin6_jinv_mul(const float eta[6], const float x[6], float nu[6])
{
    const euler3f e = {eta[3], eta[4], eta[5]};
    const mat3f r = rot_from_euler(e);
    const vec3f p = m3_mul_tv(&r, v3(x[0], x[1], x[2]));
    const float sphi = sinf(eta[3]), cphi = cosf(eta[3]);
    const float stheta = sinf(eta[4]), ctheta = cosf(eta[4]);
    nu[0] = p.x;
    nu[1] = p.y;
    nu[2] = p.z;
    nu[3] = x[3] - stheta * x[5];
    nu[4] = cphi * x[4] + ctheta * sphi * x[5];
    nu[5] = -sphi * x[4] + ctheta * cphi * x[5];
}

int kin6_j_matrix(const float eta[6], float j[6][6])
{
    kin6_j t;
    kin6_prepare(eta, &t);
    for (int i = 0; i < 6; ++i) {
        for (int k = 0; k < 6; ++k) {
            j[i][k] = 0.0f;
        }
    }
    for (int i = 0; i < 3; ++i) {
        for (int k = 0; k < 3; ++k) {
            j[i][k] = t.r.m[i][k];
        }
    }
    j[3][3] = 1.0f;
    j[3][4] = t.sphi * t.ttheta;
    j[3][5] = t.cphi * t.ttheta;
    j[4][4] = t.cphi;
    j[4][5] = -t.sphi;
    j[5][4] = t.sphi / t.ctheta;
    j[5][5] = t.cphi / t.ctheta;
    return t.status;
}
