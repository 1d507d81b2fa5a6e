/**
 * @file angle.h
 * @brief Angle constants and wrapping (float32).
 */
#ifndef ROV_MATH_ANGLE_H
#define ROV_MATH_ANGLE_H

#define ROV_PI_F 3.14159265358979323846f
#define ROV_TWO_PI_F 6.28318530717958647692f
#define ROV_DEG2RAD_F (ROV_PI_F / 180.0f)
#define ROV_RAD2DEG_F (180.0f / ROV_PI_F)

/**
 * Wraps an angle to [-pi, pi). Any finite input is accepted (large values go through fmodf);
 * a non-finite input is returned unchanged so callers' guards still see it. O(1).
 */
float angle_wrap_pi(float a_rad);

#endif /* ROV_MATH_ANGLE_H */
