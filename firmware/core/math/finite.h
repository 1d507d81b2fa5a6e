/**
 * @file finite.h
 * @brief Are n floats all finite? One multiply-add a value, one compare in all.
 *
 * x * 0 is +-0 for a finite x and NaN for an infinite or NaN x (IEEE 754), and a NaN stays in
 * a sum, so sum(x_i * 0) is +-0 exactly when every x_i is finite. A compare and branch a value
 * (isfinite, or fabsf(x) <= FLT_MAX) costs ~7 Cortex-M4 instructions; this ~4 (profiled in
 * the board cycle, docs/performance.md). The compiler may not fold x * 0 away (it would be
 * wrong for inf and NaN) unless told to ignore IEEE semantics, which no build here does.
 */
#ifndef ROV_MATH_FINITE_H
#define ROV_MATH_FINITE_H

#include <stdbool.h>
#include <stddef.h>

/** sum(v_i * 0): +-0 when all n values are finite, NaN otherwise (add such sums freely). */
static inline float finite_z(const float *v, size_t n)
{
    float z = 0.0f;
    for (size_t i = 0; i < n; ++i) {
        z += v[i] * 0.0f;
    }
    return z;
}

/** A finite_z sum: true when it is +-0 (every value finite); NaN compares false. */
static inline bool finite_z_ok(float z) { return z <= 0.0f; }

static inline bool all_finite(const float *v, size_t n) { return finite_z_ok(finite_z(v, n)); }

#endif /* ROV_MATH_FINITE_H */
