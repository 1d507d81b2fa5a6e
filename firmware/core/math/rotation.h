/**
 * @file rotation.h
 * @brief Attitude representations: Hamilton quaternions, ZYX Euler angles, rotation matrices.
 *
 * Conventions:
 *  - Quaternion q = [w, x, y, z], Hamilton product (i*j = k), unit norm, representing the
 *    rotation body -> NED: v_ned = q (x) [0, v_body] (x) q*, equivalently v_ned = R(q) v_body.
 *  - Euler angles: ZYX (yaw psi about z, then pitch theta about the new y, then roll phi about
 *    the new x), SNAME / Fossen: R = Rz(psi) Ry(theta) Rx(phi). theta is in [-pi/2, pi/2].
 *  - Matrices row-major (see vec3.h).
 * No function allocates or fails; all are O(1).
 */
#ifndef ROV_MATH_ROTATION_H
#define ROV_MATH_ROTATION_H

#include "math/vec3.h"

typedef struct {
    float w, x, y, z;
} quatf;

/** ZYX Euler angles in rad: roll phi, pitch theta, yaw psi. */
typedef struct {
    float phi, theta, psi;
} euler3f;

quatf quat_identity(void);
/** Hamilton product a (x) b: first rotate by b, then by a (for body-to-NED chains). */
quatf quat_mul(quatf a, quatf b);
quatf quat_conj(quatf q);
/** q / |q|; returns identity if |q| is 0 or not finite. The sign is made w >= 0. */
quatf quat_normalized(quatf q);
/** R(q) v without forming R. */
vec3f quat_rotate(quatf q, vec3f v);
/** Exponential map of a rotation vector (axis * angle, rad); exact for any angle, with a
 *  Taylor series below 1e-3 rad so small increments keep full float precision. */
quatf quat_from_rotvec(vec3f rv);

mat3f rot_from_quat(quatf q);
/** Shepperd's method (picks the largest diagonal term): accurate for every attitude. */
quatf quat_from_rot(const mat3f *r);
mat3f rot_from_euler(euler3f e);
/** The same from the angles' sines and cosines (sin, cos of phi, theta, psi): for a caller
 *  that needs them for more than R (kin6_prepare), so they are evaluated once. */
mat3f rot_from_euler_sc(float sf, float cf, float st, float ct, float sp, float cp);
/** At theta = +-pi/2 (gimbal lock) phi and psi are not separable: phi is set to 0 and the
 *  whole rotation about the vertical goes into psi, so rot_from_euler() of the result still
 *  equals r. */
euler3f euler_from_rot(const mat3f *r);
quatf quat_from_euler(euler3f e);
euler3f euler_from_quat(quatf q);

#endif /* ROV_MATH_ROTATION_H */
