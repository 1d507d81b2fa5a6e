/*
 * Shared helpers for the C unit tests: a seeded PRNG (so "random" cases are repeatable)
 * and a few float assertions with explicit tolerances.
 */
#ifndef ROV_TEST_UTIL_H
#define ROV_TEST_UTIL_H

#include <math.h>
#include <stdint.h>

/* xorshift64*: deterministic, good enough to pick test cases. */
typedef struct {
    uint64_t s;
} test_rng;

static inline uint64_t test_rng_next(test_rng *r)
{
    r->s ^= r->s >> 12;
    r->s ^= r->s << 25;
    r->s ^= r->s >> 27;
    return r->s * 2685821657736338717ULL;
}

/* Uniform in [lo, hi). */
static inline float test_rng_uniform(test_rng *r, float lo, float hi)
{
    const double u = (double)(test_rng_next(r) >> 11) * (1.0 / 9007199254740992.0);
    return lo + (hi - lo) * (float)u;
}

/* Standard normal (Box-Muller), double precision. */
static inline double test_rng_normal(test_rng *r)
{
    const double u1 = ((double)(test_rng_next(r) >> 11) + 1.0) * (1.0 / 9007199254740993.0);
    const double u2 = (double)(test_rng_next(r) >> 11) * (1.0 / 9007199254740992.0);
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}

#endif /* ROV_TEST_UTIL_H */
