/**
 * @file kin6.h
 * @brief The 6-DOF kinematic transform J(eta) of the paper's Eq. 7 (Fossen 2011, Eq. 2.40).
 *
 * eta = [x, y, z, phi, theta, psi] (NED position in m, ZYX Euler angles in rad),
 * nu  = [u, v, w, p, q, r] (body-frame linear velocity in m/s, body rates in rad/s).
 *
 *   eta_dot = J(eta) nu,  J = diag(R(Theta), T(Theta)),
 *   T = [[1, sphi ttheta, cphi ttheta], [0, cphi, -sphi], [0, sphi/ctheta, cphi/ctheta]].
 *
 * T is singular at theta = +-pi/2. T^-1 is not:
 *   T^-1 = [[1, 0, -stheta], [0, cphi, ctheta sphi], [0, -sphi, ctheta cphi]],
 * so kin6_jinv_mul() is exact everywhere. The functions that need T (kin6_j_mul,
 * kin6_jt_mul, kin6_j_matrix) replace cosf(theta) by +-KIN6_COS_THETA_MIN (same sign) when
 * |cosf(theta)| < KIN6_COS_THETA_MIN (theta within about 0.57 deg of +-90 deg), return
 * KIN6_CLAMPED, and stay finite. An ROV with 4 thrusters never goes there (pitch is passively
 * stable); the clamp only keeps the numbers finite if an estimate does.
 *
 * No 6x6 matrix is formed by the products; all O(1), no allocation. Arrays are float[6].
 */
#ifndef ROV_MATH_KIN6_H
#define ROV_MATH_KIN6_H

#include "math/rotation.h"

#define KIN6_OK 0
/** Non-negative: a result was produced, with cos(theta) clamped. */
#define KIN6_CLAMPED 1
#define KIN6_COS_THETA_MIN 0.01f

/** eta_dot = J(eta) nu. Returns KIN6_OK or KIN6_CLAMPED. */
int kin6_j_mul(const float eta[6], const float nu[6], float eta_dot[6]);
/** out = J(eta)^T f: maps an earth-frame generalised force (paper Eq. 35) to the body frame.
 *  Returns KIN6_OK or KIN6_CLAMPED. */
int kin6_jt_mul(const float eta[6], const float f[6], float out[6]);
/** J(eta)'s trigonometry, evaluated once (kin6_prepare) for several products at the same eta:
 *  the controller's J nu and J^T f each cost a rotation matrix and T's terms (sines and
 *  cosines of phi, theta, psi) otherwise. */
typedef struct {
    mat3f r;                     /**< R(Theta) */
    float sphi, cphi;            /**< sin, cos of phi */
    float ctheta, ttheta;        /**< cos(theta) clamped as above, tan(theta) from it */
    int status;                  /**< KIN6_OK or KIN6_CLAMPED */
} kin6_j;
void kin6_prepare(const float eta[6], kin6_j *j);
/** kin6_j_mul and kin6_jt_mul with J prepared; the same results, bit for bit. */
int kin6_j_mul_prepared(const kin6_j *j, const float nu[6], float eta_dot[6]);
int kin6_jt_mul_prepared(const kin6_j *j, const float f[6], float out[6]);
/** nu = J(eta)^-1 x (exact for every attitude). */
void kin6_jinv_mul(const float eta[6], const float x[6], float nu[6]);
/** The full 6x6 J (row-major), for tests and diagnostics. Returns KIN6_OK or KIN6_CLAMPED. */
int kin6_j_matrix(const float eta[6], float j[6][6]);

#endif /* ROV_MATH_KIN6_H */
