/* Helpers shared by the plant tests (not a test file itself: no test_ prefix). */
#ifndef PLANT_TEST_UTIL_H
#define PLANT_TEST_UTIL_H

#include <math.h>
#include <stdio.h>

#include "rovplant.h"

#define PT_PI 3.14159265358979323846

static inline rovplant *pt_create(const char *vehicle)
{
    rovplant *p = rovplant_create(vehicle);
    if (p == NULL) {
        fprintf(stderr, "rovplant_create(%s) failed\n", vehicle);
    }
    return p;
}

/* Sets a parameter and reports a refused name/value loudly (returns the code). */
static inline int pt_set(rovplant *p, const char *name, double v)
{
    const int rc = rovplant_set_param(p, name, v);
    if (rc != 0) {
        fprintf(stderr, "set_param(%s, %g) -> %d\n", name, v, rc);
    }
    return rc;
}

/* 0.5 nu^T M nu */
static inline double pt_kinetic_energy(const rovplant *p)
{
    double m[36], nu[6], e = 0.0;
    rovplant_get_mass_matrix(p, m);
    rovplant_get_nu(p, nu);
    for (int i = 0; i < 6; ++i) {
        for (int j = 0; j < 6; ++j) {
            e += 0.5 * nu[i] * m[i * 6 + j] * nu[j];
        }
    }
    return e;
}

static inline void pt_step_force_n(rovplant *p, const double tau[6], double dt, long n)
{
    for (long i = 0; i < n; ++i) {
        rovplant_step_force(p, tau, dt);
    }
}

#endif /* PLANT_TEST_UTIL_H */
