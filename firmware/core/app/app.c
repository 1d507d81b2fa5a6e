#include "app/app.h"

#include <math.h>
#include <string.h>

#include "math/angle.h"
#include "math/finite.h"

static const param_desc k_app_desc[] = {
    {"app.align_s", "s", offsetof(app_config, align_s), 0.1f, 60.0f},
    {"app.sensor_timeout_s", "s", offsetof(app_config, sensor_timeout_s), 0.005f, 10.0f},
    {"app.max_imu_dt_s", "s", offsetof(app_config, max_imu_dt_s), 0.001f, 1.0f},
    {"app.rate_lpf_hz", "Hz", offsetof(app_config, rate_lpf_hz), 0.0f, 100.0f},
    {"app.vel_lpf_hz", "Hz", offsetof(app_config, vel_lpf_hz), 0.0f, 100.0f},
    {"app.brake_s", "s", offsetof(app_config, brake_s), 0.0f, 30.0f}, /* appended: CAN index */
};
static const param_table k_app_table = {k_app_desc, sizeof k_app_desc / sizeof k_app_desc[0]};

/* The named tables of app_params, in listing order, with the offset of the struct each
 * describes. Parameter indices (CAN) run through them in this order. */
typedef struct {
    const param_table *(*table)(void);
    size_t offset;
} app_table_ref;

static const param_table *app_own_table(void) { return &k_app_table; }

static const app_table_ref k_tables[] = {
    {app_own_table, offsetof(app_params, app)},
    {ins_param_table, offsetof(app_params, ins)},
    {traj_param_table, offsetof(app_params, traj)},
    {ctrl_param_table, offsetof(app_params, ctrl)},
    {alloc_param_table, offsetof(app_params, alloc)},
    {thrmap_param_table, offsetof(app_params, thrmap)},
};
#define APP_N_TABLES (sizeof k_tables / sizeof k_tables[0])

/* The vehicle's committed firmware defaults ([gains] of its file, docs/vehicles.md) over the
 * compiled ones. */
static int app_vehicle_gains(app_params *p, const vehicle_desc *v)
{
    for (uint32_t i = 0; i < v->n_params; ++i) {
        const int rc = app_param_set(p, v->params[i].name, v->params[i].value);
        if (rc < 0) {
            return rc;
        }
    }
    return PARAM_OK;
}

void app_params_default(app_params *p)
{
    memset(p, 0, sizeof *p);
    p->app.align_s = 1.0f;
    p->app.sensor_timeout_s = 0.1f;
    p->app.max_imu_dt_s = 0.05f;
    /* 5 Hz: well above the closed-loop bandwidth (the motors alone lag 0.25 s, 0.64 Hz) and
     * it removes most of the gyro's white noise from the derivative terms (docs/sil.md). */
    p->app.rate_lpf_hz = 5.0f;
    p->app.vel_lpf_hz = 0.0f;
    /* 2.5 s: the controllers brake the helix's 0.31 m/s to a few cm/s in that time, while the
     * dead-reckoned velocity, once the DVL is gone, is still within a few cm/s of the truth;
     * longer holds follow its drift. The best worst case of those measured (docs/hil.md,
     * degraded hold: 0 to 5 s; hsmc on five seeds, sta and pid on one). */
    p->app.brake_s = 2.5f;
    ins_config_default(&p->ins);
    traj_config_default(&p->traj);
    ctrl_config_default(&p->ctrl);
    alloc_config_default(&p->alloc);
    thrmap_config_default(&p->thrmap);
    (void)app_vehicle_gains(p, vehicle_default());
}

int app_params_from_vehicle(app_params *p, const vehicle_desc *v)
{
    if (p == NULL || v == NULL) {
        return PARAM_EARG;
    }
    alloc_config ac;
    thrmap_config mc;
    int rc = alloc_config_from_vehicle(&ac, v);
    if (rc < 0 || (rc = thrmap_config_from_vehicle(&mc, v)) < 0) {
        return rc;
    }
    p->alloc = ac;
    p->thrmap = mc;
    ctrl_config_default(&p->ctrl); /* no gains of the image's vehicle on another vehicle */
    p->ctrl.dof_mask = v->dof_mask;
    return app_vehicle_gains(p, v);
}

int app_param_set(app_params *p, const char *name, float value)
{
    for (size_t i = 0; i < APP_N_TABLES; ++i) {
        const param_table *t = k_tables[i].table();
        if (param_find(t, name) >= 0) {
            return param_set(t, (char *)p + k_tables[i].offset, name, value);
        }
    }
    return PARAM_ENOTFOUND;
}

int app_param_get(const app_params *p, const char *name, float *value)
{
    for (size_t i = 0; i < APP_N_TABLES; ++i) {
        const param_table *t = k_tables[i].table();
        if (param_find(t, name) >= 0) {
            return param_get(t, (const char *)p + k_tables[i].offset, name, value);
        }
    }
    return PARAM_ENOTFOUND;
}

size_t app_param_count(void)
{
    size_t n = 0;
    for (size_t i = 0; i < APP_N_TABLES; ++i) {
        n += k_tables[i].table()->count;
    }
    return n;
}

int app_param_info(const app_params *p, size_t i, const char **name, const char **unit,
                   float *value, float *min, float *max)
{
    for (size_t k = 0; k < APP_N_TABLES; ++k) {
        const param_table *t = k_tables[k].table();
        if (i < t->count) {
            const param_desc *d = &t->desc[i];
            *name = d->name;
            *unit = d->unit;
            *min = d->min;
            *max = d->max;
            return param_get(t, (const char *)p + k_tables[k].offset, d->name, value);
        }
        i -= t->count;
    }
    return PARAM_ENOTFOUND;
}

static int app_validate(const app_params *p)
{
    for (size_t i = 0; i < APP_N_TABLES; ++i) {
        const int rc =
            param_validate(k_tables[i].table(), (const char *)p + k_tables[i].offset, NULL);
        if (rc != PARAM_OK) {
            return rc;
        }
    }
    return 0;
}

/* The four modules after the INS from p, in this order, stopping at the first refusal (its
 * code). Each init validates before it writes: the refusing module and those after it are
 * left as they were. */
static int app_init_modules(app_t *a, const app_params *p, ctrl_kind kind)
{
    int rc;
    if ((rc = traj_init(&a->traj, &p->traj)) < 0) {
        return rc;
    }
    if ((rc = ctrl_init(&a->ctrl, &p->ctrl, kind)) < 0) {
        return rc;
    }
    if ((rc = alloc_init(&a->alloc, &p->alloc)) < 0) {
        return rc;
    }
    return thrmap_init(&a->thrmap, &p->thrmap);
}

int app_init(app_t *a, const app_params *p, ctrl_kind kind)
{
    memset(a, 0, sizeof *a);
    int rc = app_validate(p);
    if (rc < 0) {
        return rc;
    }
    a->p = *p;
    a->kind = kind;
    if ((rc = ins_init(&a->ins, &a->p.ins)) < 0) {
        return rc;
    }
    if ((rc = app_init_modules(a, &a->p, kind)) < 0) {
        return rc;
    }
    a->mode = APP_MODE_ALIGNING;
    return 0;
}

void app_push_imu(app_t *a, const ins_imu_sample *imu, float t_s)
{
    if (a->imu_count >= APP_IMU_FIFO) {
        /* The loop fell behind by more than the FIFO: drop the oldest so the newest is kept. */
        memmove(&a->imu[0], &a->imu[1], sizeof a->imu[0] * (APP_IMU_FIFO - 1u));
        memmove(&a->imu_t[0], &a->imu_t[1], sizeof a->imu_t[0] * (APP_IMU_FIFO - 1u));
        a->imu_count = APP_IMU_FIFO - 1u;
        a->imu_dropped++;
    }
    a->imu[a->imu_count] = *imu;
    a->imu_t[a->imu_count] = t_s;
    a->imu_count++;
}

void app_push_dvl(app_t *a, const float v_body_mps[3], bool valid, float t_s)
{
    if (!valid) {
        return; /* no bottom lock: nothing to fuse; the INS's time-out notices the gap */
    }
    memcpy(a->dvl, v_body_mps, sizeof a->dvl);
    a->dvl_pending = true;
    a->t_last_dvl = t_s;
    a->have_dvl = true;
}

void app_push_depth(app_t *a, float depth_m, float t_s)
{
    (void)t_s;
    a->depth_m = depth_m;
    a->depth_pending = true;
    a->have_depth = a->have_depth || isfinite(depth_m);
}

void app_push_heading(app_t *a, float psi_rad, float t_s)
{
    (void)t_s;
    a->heading_rad = psi_rad;
    a->heading_pending = true;
    a->have_heading = a->have_heading || isfinite(psi_rad);
}

int app_start(app_t *a, float t_s)
{
    ins_output nav;
    ins_get_output(&a->ins, &nav);
    /* Start the path where the vehicle is (estimate), at rest (traj_start's contract). */
    return app_start_at(a, t_s, nav.eta);
}

int app_start_at(app_t *a, float t_s, const float eta0[6])
{
    if (a->mode != APP_MODE_READY && a->mode != APP_MODE_TRACKING) {
        return APP_ENOTREADY;
    }
    traj_start(&a->traj, t_s, eta0);
    ctrl_start(&a->ctrl, t_s);
    a->t_track0 = t_s;
    a->nu_filt_init = false;
    a->mode = APP_MODE_TRACKING;
    return 0;
}

int app_start_trajectory(app_t *a, const traj_config *c, float t_s)
{
    if (a->mode != APP_MODE_READY && a->mode != APP_MODE_TRACKING) {
        return APP_ENOTREADY;
    }
    /* traj_init leaves a->traj as it was when it refuses c (app_set_params' comment). */
    const int rc = traj_init(&a->traj, c);
    if (rc < 0) {
        return rc;
    }
    a->p.traj = *c;
    return app_start(a, t_s);
}

void app_stop(app_t *a)
{
    if (a->mode == APP_MODE_TRACKING) {
        a->mode = APP_MODE_READY;
    }
    a->horiz_off = false;
}

void app_set_horizontal_off(app_t *a, bool off, float t_s)
{
    if (a == NULL) {
        return;
    }
    if (off && !a->horiz_off) {
        /* The dead reckoning's start: now (the DVL isolated, or the heading lost with the DVL
         * still fused), or the last valid DVL sample of a DVL that timed out: braking on a
         * velocity dead-reckoned for longer than app.brake_s follows its drift (docs/hil.md,
         * dropout=dvl@8-16: 1.57 m braked, 0.93 m not). */
        a->t_horiz_off = a->have_dvl ? fminf(t_s, a->t_last_dvl) : t_s - a->p.app.brake_s;
    }
    a->horiz_off = off;
}

bool app_horizontal_zeroed(const app_t *a, float t_s)
{
    /* !(<) so that a non-finite time zeroes the forces: the safe side */
    return a != NULL && a->horiz_off && !(t_s - a->t_horiz_off < a->p.app.brake_s);
}

int app_set_controller(app_t *a, ctrl_kind kind)
{
    const int rc = ctrl_init(&a->ctrl, &a->p.ctrl, kind);
    if (rc < 0) {
        return rc;
    }
    a->kind = kind;
    return 0;
}

/* Bitwise equality of two all-float config structs (ins_config, app_config): a changed bit,
 * even -0 for 0, counts as a change, which only costs a restart. */
static bool app_same_floats(const void *x, const void *y, size_t bytes)
{
    const unsigned char *px = x;
    const unsigned char *py = y;
    for (size_t i = 0; i + sizeof(uint32_t) <= bytes; i += sizeof(uint32_t)) {
        uint32_t ux, uy;
        memcpy(&ux, px + i, sizeof ux);
        memcpy(&uy, py + i, sizeof uy);
        if (ux != uy) {
            return false;
        }
    }
    return true;
}

typedef char app_ins_config_all_floats[(sizeof(ins_config) % sizeof(float) == 0u) ? 1 : -1];
typedef char app_config_all_floats[(sizeof(app_config) % sizeof(float) == 0u) ? 1 : -1];

int app_set_params(app_t *a, const app_params *p)
{
    if (a->mode == APP_MODE_TRACKING) {
        return APP_ETRACKING;
    }
    int rc = app_validate(p);
    if (rc < 0) {
        return rc;
    }
    if (a->mode == APP_MODE_FAULT || !app_same_floats(&p->ins, &a->p.ins, sizeof p->ins) ||
        !app_same_floats(&p->app, &a->p.app, sizeof p->app)) {
        const ctrl_kind kind = a->kind;
        return app_init(a, p, kind);
    }
    /* In place, without a staging copy (it was 2.7 KiB of the board's 16 KiB of RAM): each
     * module's init validates before it writes, so one that refuses is left as it was, and the
     * modules it follows are initialised again from a->p, the running configuration they
     * accepted before (deterministic, so this succeeds). The modules keep pointers to nothing
     * in p, so p may be a->p itself. What a refusal changes against the running app is the
     * re-initialised modules' run state, which app_start_at() sets anew anyway (not TRACKING
     * here). */
    if ((rc = app_init_modules(a, p, a->kind)) < 0) {
        (void)app_init_modules(a, &a->p, a->kind);
        return rc;
    }
    if (p != &a->p) {
        a->p = *p;
    }
    return 0;
}

/* INS: predictions for the buffered IMU samples, then the aiding updates that arrived. */
static void app_ins_step(app_t *a, float t_s)
{
    for (uint32_t i = 0; i < a->imu_count; ++i) {
        const float ti = a->imu_t[i];
        if (!a->have_imu) {
            a->have_imu = true;
            a->t_first_imu = ti;
            a->t_last_imu = ti;
        }
        if (a->mode == APP_MODE_ALIGNING) {
            if (a->have_heading && a->have_depth && !a->aligned) {
                a->aligned = ins_align_static(&a->ins, &a->imu[i], a->heading_rad, a->depth_m) == 1;
            }
        } else {
            float dt = ti - a->t_last_imu;
            if (!(dt >= 0.0f)) {
                dt = 0.0f;
            }
            dt = fminf(dt, a->p.app.max_imu_dt_s);
            ins_predict(&a->ins, &a->imu[i], dt);
        }
        a->t_last_imu = ti;
    }
    a->imu_count = 0;
    if (a->mode != APP_MODE_ALIGNING) {
        /* The cycle's aiding samples in one stacked update (nav/ins.h). */
        const ins_aiding aid = {a->dvl_pending ? a->dvl : NULL,
                                a->depth_pending ? &a->depth_m : NULL,
                                a->heading_pending ? &a->heading_rad : NULL};
        int outcome[3];
        (void)ins_update_aiding(&a->ins, &aid, t_s, outcome);
        ins_tick(&a->ins, t_s);
    }
    a->dvl_pending = false;
    a->depth_pending = false;
    a->heading_pending = false;
}

/* First-order low-pass of the velocity the controller sees; f = 0 passes through. The same
 * filter serves every controller, so the comparison stays fair. */
static void app_filter_nu(app_t *a, const float nu[6], float dt)
{
    if (!a->nu_filt_init || !(dt > 0.0f)) {
        memcpy(a->nu_filt, nu, sizeof a->nu_filt);
        a->nu_filt_init = true;
        return;
    }
    /* One coefficient per group (2 expf per cycle, not 6). */
    const float fv = a->p.app.vel_lpf_hz, fr = a->p.app.rate_lpf_hz;
    const float kv = (fv > 0.0f) ? 1.0f - expf(-2.0f * ROV_PI_F * fv * dt) : 1.0f;
    const float kr = (fr > 0.0f) ? 1.0f - expf(-2.0f * ROV_PI_F * fr * dt) : 1.0f;
    for (int i = 0; i < 6; ++i) {
        const float k = (i < 3) ? kv : kr;
        if (k < 1.0f) {
            a->nu_filt[i] += k * (nu[i] - a->nu_filt[i]);
        } else {
            a->nu_filt[i] = nu[i];
        }
    }
}


static void app_zero_output(app_output *out)
{
    for (int i = 0; i < ROV_MAX_THRUSTERS; ++i) {
        out->volts[i] = 0.0f;
        out->thrust_n[i] = 0.0f;
    }
    for (int i = 0; i < 6; ++i) {
        out->tau[i] = 0.0f;
    }
}

void app_navigate(app_t *a, float t_s, app_output *out)
{
    memset(out, 0, sizeof *out);
    a->cycle_dt = a->have_cycle ? (t_s - a->t_last_cycle) : 0.0f;
    a->t_last_cycle = t_s;
    a->have_cycle = true;

    app_ins_step(a, t_s);
    ins_get_output(&a->ins, &out->nav);

    if (a->have_imu && (t_s - a->t_last_imu) > a->p.app.sensor_timeout_s) {
        a->faults |= APP_FAULT_IMU_TIMEOUT;
        a->mode = APP_MODE_FAULT;
    }
    if (a->mode == APP_MODE_ALIGNING && a->aligned && a->have_imu &&
        (t_s - a->t_first_imu) >= a->p.app.align_s) {
        a->mode = APP_MODE_READY;
    }
    if (!ins_healthy(&a->ins)) {
        a->faults |= APP_FAULT_INS;
    } else {
        a->faults &= ~APP_FAULT_INS;
    }
    out->mode = (uint32_t)a->mode;
    out->faults = a->faults;
}

void app_control(app_t *a, float t_s, const float eta[6], const float nu_in[6], app_output *out)
{
    if (a->mode == APP_MODE_TRACKING) {
        app_filter_nu(a, nu_in, a->cycle_dt);
        const float *nu = a->nu_filt;
        traj_eval(&a->traj, t_s, &out->ref);
        (void)ctrl_step(&a->ctrl, &out->ref, eta, nu, t_s, a->cycle_dt, &out->ctrl);
        if (app_horizontal_zeroed(a, t_s)) {
            out->ctrl.tau[0] = 0.0f; /* X, Y: no horizontal thrust without a position fix */
            out->ctrl.tau[1] = 0.0f;
        }
        alloc_solve(&a->alloc, out->ctrl.tau, &out->alloc);
        ctrl_set_saturation(&a->ctrl, out->alloc.sat_mask);
        thrmap_volts(&a->thrmap, out->alloc.thrust_n, out->volts);
        memcpy(out->tau, out->ctrl.tau, sizeof out->tau);
        memcpy(out->thrust_n, out->alloc.thrust_n, sizeof out->thrust_n);
        if (out->ctrl.error_flags != 0u) {
            a->faults |= APP_FAULT_CTRL;
        }
        if (!all_finite(out->volts, ROV_MAX_THRUSTERS) || !all_finite(out->tau, 6) ||
            !all_finite(eta, 6) || !all_finite(nu, 6)) {
            a->faults |= APP_FAULT_NONFINITE;
            a->mode = APP_MODE_FAULT;
        }
    }
    if (a->mode != APP_MODE_TRACKING) {
        app_zero_output(out);
    }
    out->mode = (uint32_t)a->mode;
    out->faults = a->faults;
}

void app_cycle(app_t *a, float t_s, app_output *out)
{
    app_navigate(a, t_s, out);
    app_control(a, t_s, out->nav.eta, out->nav.nu, out);
}
