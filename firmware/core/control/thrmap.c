#include "control/thrmap.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "math/clampf.h"

#define THRMAP_OFF(m) offsetof(thrmap_config, m)
#define THRMAP_OFF1(m, i) (offsetof(thrmap_config, m) + sizeof(float) * (size_t)(i))
#define THRMAP_T(n, i)                                                                \
    {"thrmap.t" #n ".gain", "", THRMAP_OFF1(gain, i), 0.1f, 10.0f},                   \
        {"thrmap.t" #n ".dir", "", THRMAP_OFF1(dir, i), -1.0f, 1.0f},                 \
        {"thrmap.t" #n ".dzp_trim", "V", THRMAP_OFF1(dzp_trim_v, i), -2.0f, 2.0f},    \
        {"thrmap.t" #n ".dzn_trim", "V", THRMAP_OFF1(dzn_trim_v, i), -2.0f, 2.0f}

static const param_desc k_thrmap_desc[] = {
    {"thrmap.model", "", THRMAP_OFF(model), 0.0f, 1.0f},
    {"thrmap.km", "V_tach/V", THRMAP_OFF(km), 1e-3f, 100.0f},
    {"thrmap.kt", "N/V_tach^2", THRMAP_OFF(kt), 1e-3f, 1e4f},
    {"thrmap.dz_pos", "V", THRMAP_OFF(dz_pos_v), 0.0f, 9.0f},
    {"thrmap.dz_neg", "V", THRMAP_OFF(dz_neg_v), 0.0f, 9.0f},
    {"thrmap.vmax", "V", THRMAP_OFF(vmax_v), 1.0f, 48.0f},
    {"thrmap.band", "N", THRMAP_OFF(band_n), 0.0f, 50.0f},
    {"thrmap.eq17.ra", "ohm", THRMAP_OFF(eq17_ra_ohm), 0.0f, 100.0f},
    {"thrmap.eq17.km", "N/A", THRMAP_OFF(eq17_km), 1e-3f, 1e3f},
    {"thrmap.eq17.kb", "V/V_tach", THRMAP_OFF(eq17_kb), 1e-3f, 100.0f},
    THRMAP_T(1, 0),
    THRMAP_T(2, 1),
    THRMAP_T(3, 2),
    THRMAP_T(4, 3),
    /* Appended (the CAN parameter service addresses entries by index). */
    THRMAP_T(5, 4),
    THRMAP_T(6, 5),
    THRMAP_T(7, 6),
    THRMAP_T(8, 7),
};
static const param_table k_thrmap_table = {k_thrmap_desc,
                                           sizeof k_thrmap_desc / sizeof k_thrmap_desc[0]};

const param_table *thrmap_param_table(void) { return &k_thrmap_table; }

void thrmap_config_default(thrmap_config *c)
{
    if (c == NULL) {
        return;
    }
    memset(c, 0, sizeof *c); /* an image whose vehicle does not fit: a config init refuses */
    (void)thrmap_config_from_vehicle(c, vehicle_default());
}

int thrmap_config_from_vehicle(thrmap_config *c, const vehicle_desc *v)
{
    if (c == NULL || v == NULL) {
        return THRMAP_EARG;
    }
    const int esc = ROV_VEHICLE_HAS_ESC && (v->actuator == VEHICLE_ACT_ESC);
    if (v->n_thrusters < 1u || v->n_thrusters > (uint32_t)ROV_MAX_THRUSTERS ||
        (!esc && v->actuator != VEHICLE_ACT_DC_MOTOR) || (esc && v->esc == NULL)) {
        return THRMAP_ERANGE;
    }
    memset(c, 0, sizeof *c);
    c->model = 0.0f;
#if ROV_VEHICLE_HAS_ESC
    c->esc = esc ? v->esc : NULL;
#endif
    /* An ESC has no motor constants: 1 keeps the (unused) named parameters in range. */
    c->km = esc ? 1.0f : v->km;
    c->kt = esc ? 1.0f : v->kt;
    c->dz_pos_v = v->dz_pos_v;
    c->dz_neg_v = v->dz_neg_v;
    c->vmax_v = v->vmax_v;
    c->band_n = 2.0f;
    /* Eq. 17 with Ra = 0 and kb = 1/Km is model 0 (thrmap.h). */
    c->eq17_ra_ohm = 0.0f;
    c->eq17_km = 1.0f;
    c->eq17_kb = 1.0f / c->km;
    for (int i = 0; i < ROV_MAX_THRUSTERS; ++i) {
        c->gain[i] = 1.0f;
        c->dir[i] = 1.0f;
    }
    c->n_thrusters = v->n_thrusters;
    return THRMAP_OK;
}

int thrmap_init(thrmap_t *m, const thrmap_config *c)
{
    if (m == NULL || c == NULL) {
        return THRMAP_EARG;
    }
    if (param_validate(&k_thrmap_table, c, NULL) != PARAM_OK) {
        return THRMAP_ERANGE;
    }
    if (!(c->model <= 0.0f || c->model >= 1.0f) || c->n_thrusters < 1u ||
        c->n_thrusters > (uint32_t)ROV_MAX_THRUSTERS
#if ROV_VEHICLE_HAS_ESC
        || (c->esc != NULL && (c->model > 0.5f || c->esc->points < 2u ||
                               c->esc->points > (uint32_t)VEHICLE_ESC_POINTS))
#endif
    ) {
        return THRMAP_ERANGE;
    }
    for (uint32_t i = 0; i < c->n_thrusters; ++i) {
        const float ep = c->dz_pos_v + c->dzp_trim_v[i];
        const float en = c->dz_neg_v + c->dzn_trim_v[i];
        if (fabsf(c->dir[i]) < 1.0f || ep < 0.0f || en < 0.0f || ep >= c->vmax_v ||
            en >= c->vmax_v) {
            return THRMAP_ERANGE;
        }
    }
    memset(m, 0, sizeof *m);
    m->cfg = *c;
    return THRMAP_OK;
}

void thrmap_reset(thrmap_t *m)
{
    if (m != NULL) {
        memset(m->state, 0, sizeof m->state);
    }
}

uint32_t thrmap_error_count(const thrmap_t *m) { return (m != NULL) ? m->err_count : 0u; }

#if ROV_VEHICLE_HAS_ESC
/* The ESC curve's inverse: the command above the dead-band edge cmd[0] that gives thrust
 * magnitude f >= 0 on branch tab (forward or reverse), by linear interpolation between the
 * points; f at or beyond the last point saturates at the full command. */
static float thrmap_esc_cmd(const vehicle_esc_curve *e, const float *tab, float f)
{
    for (uint32_t k = 1; k < e->points; ++k) {
        if (f < tab[k]) {
            const float s = (f - tab[k - 1]) / (tab[k] - tab[k - 1]);
            return e->cmd[k - 1] + s * (e->cmd[k] - e->cmd[k - 1]) - e->cmd[0];
        }
    }
    return e->cmd[e->points - 1u] - e->cmd[0];
}
#endif

/* |ve| for a thrust magnitude f >= 0 of the motor (before efficiency), direction st. */
static float thrmap_ve(const thrmap_config *c, float f, int8_t st)
{
#if ROV_VEHICLE_HAS_ESC
    if (c->esc != NULL) {
        return thrmap_esc_cmd(c->esc, (st > 0) ? c->esc->fwd_n : c->esc->rev_n, f);
    }
#else
    (void)st;
#endif
    if (c->model > 0.5f) {
        return c->eq17_ra_ohm * f / c->eq17_km + c->eq17_kb * sqrtf(f / c->kt); /* Eq. 17 */
    }
    return sqrtf(f / c->kt) / c->km; /* Eq. 15 with w = Km ve at steady state */
}

void thrmap_volts(thrmap_t *m, const float *thrust_n, float *volts_out)
{
    if (volts_out == NULL || m == NULL) {
        return;
    }
    const thrmap_config *c = &m->cfg;
    if (thrust_n == NULL) {
        memset(volts_out, 0, sizeof(float) * c->n_thrusters);
        return;
    }
    for (uint32_t i = 0; i < c->n_thrusters; ++i) {
        const float f = thrust_n[i];
        if (!isfinite(f)) {
            m->state[i] = 0;
            ++m->err_count;
            volts_out[i] = 0.0f;
            continue;
        }
        const float fm = c->dir[i] * f / c->gain[i]; /* what the motor must produce */
        int8_t st = m->state[i];
        if (!(fm > 0.0f) && !(fm < 0.0f)) {
            m->state[i] = 0;
            volts_out[i] = 0.0f;
            continue;
        }
        if (st == 0) {
            st = (fm > 0.0f) ? 1 : -1;
        } else if (st > 0 && fm <= -c->band_n) {
            st = -1;
        } else if (st < 0 && fm >= c->band_n) {
            st = 1;
        }
        m->state[i] = st;
        /* Inside the band against the current direction: the edge (zero thrust). */
        const float mag = ((st > 0) == (fm > 0.0f)) ? fabsf(fm) : 0.0f;
        const float ve = thrmap_ve(c, mag, st);
        float va;
        if (st > 0) {
            va = c->dz_pos_v + c->dzp_trim_v[i] + ve;
        } else {
            va = -(c->dz_neg_v + c->dzn_trim_v[i] + ve);
        }
        volts_out[i] = clampf(va, -c->vmax_v, c->vmax_v);
    }
}
