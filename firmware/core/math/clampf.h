/**
 * @file clampf.h
 * @brief x clamped to [lo, hi] with two compares: fminf(fmaxf(x, lo), hi) without the calls.
 *
 * newlib's fminf and fmaxf are library calls that classify both arguments (__fpclassifyf) to
 * honour NaN operands: about 60 Cortex-M4 instructions a clamp, ~1k of the board's cycle when
 * profiled (docs/performance.md). For bounds that are not NaN (every caller's are constants or
 * validated configuration) this returns the same value as fminf(fmaxf(x, lo), hi) for every
 * x, NaN and infinities included: a NaN x fails the first compare and gives lo, as fmaxf
 * does (C99 7.12.12.2: a NaN argument is treated as missing data).
 */
#ifndef ROV_MATH_CLAMPF_H
#define ROV_MATH_CLAMPF_H

static inline float clampf(float x, float lo, float hi)
{
    const float y = (x > lo) ? x : lo;
    return (y < hi) ? y : hi;
}

#endif /* ROV_MATH_CLAMPF_H */
