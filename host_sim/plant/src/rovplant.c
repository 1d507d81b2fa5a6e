/*
 * rovplant: 6-DOF Fossen truth model with thrusters, ocean current and sensors.
 * The contract is in rovplant.h; the equations and their sources in docs/plant.md.
 * This file holds the instance's lifecycle (create, destroy, reset); the model is in
 * plant_dynamics.c, the sensors in plant_sensors.c, the parameters in plant_params.c.
 *
 * Attitude is integrated as a quaternion so that theta = +/-90 deg is not a singularity of the
 * integrator (ZYX Euler rates are); eta is derived from it on output.
 */
#include "plant_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------------------------------------------ */
/* Public API.                                                                                 */

rovplant *rovplant_create(const char *vehicle)
{
    const plant_vehicle *v = (vehicle != NULL) ? plant_vehicle_find(vehicle) : NULL;
    if (v == NULL) {
        return NULL;
    }
    return rovplant_create_from_params(v->n_thrusters, v->names, v->values, v->n_kv);
}

rovplant *rovplant_create_from_params(unsigned n_thrusters, const char *const *names,
                                      const double *values, size_t n_kv)
{
    rovplant *p;
    plant_cfg c;
    if (plant_cfg_from_params(&c, n_thrusters, names, values, n_kv) != 0) {
        return NULL;
    }
    p = calloc(1, sizeof *p);
    if (p == NULL) {
        return NULL;
    }
    p->cfg = c;
    if (plant_update_derived(p) != 0) {
        free(p);
        return NULL;
    }
    rovplant_reset(p, NULL, 0u);
    return p;
}

void rovplant_destroy(rovplant *p)
{
    free(p);
}

size_t rovplant_thruster_count(const rovplant *p)
{
    return (p == NULL) ? 0u : p->cfg.n_thr;
}

void rovplant_reset(rovplant *p, const double eta0[6], uint64_t seed)
{
    if (p == NULL) {
        return;
    }
    memset(p->x, 0, sizeof p->x);
    if (eta0 != NULL) {
        for (int k = 0; k < 3; ++k) {
            p->x[k] = isfinite(eta0[k]) ? eta0[k] : 0.0;
        }
        euler_to_quat(isfinite(eta0[3]) ? eta0[3] : 0.0, isfinite(eta0[4]) ? eta0[4] : 0.0,
                      isfinite(eta0[5]) ? eta0[5] : 0.0, &p->x[3]);
    } else {
        p->x[3] = 1.0;
    }
    p->t = 0.0;
    p->stage1_ok = 0;
    memset(p->thrust, 0, sizeof p->thrust);
    memset(&p->last_in, 0, sizeof p->last_in);
    p->last_in.mode = IN_FORCE;
    plant_sensors_reset(p, seed);
}
