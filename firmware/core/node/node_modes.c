/* The node's modes (DISARMED / ARMED / TRACKING / HOLD / FAILSAFE): health, arming, the mode,
 * controller and trajectory commands, and the failsafe checks of node.h. */
#include <math.h>
#include <string.h>

#include "node/node_internal.h"
#include "proto/can_codec.h"

bool node_mode_active(node_mode m)
{
    return m == ROV_CAN_MODE_ARMED || m == ROV_CAN_MODE_TRACKING || m == ROV_CAN_MODE_HOLD;
}

void node_enter_failsafe(node_t *n, node_cause c)
{
    if (n->mode == ROV_CAN_MODE_FAILSAFE) {
        return;
    }
    n->mode = ROV_CAN_MODE_FAILSAFE;
    n->cause = c;
    n->degraded = ROV_CAN_CAUSE_NONE;
    n->track_end_s = -1.0f;
    app_stop(&n->app);
    node_sat_inc(&n->diag.failsafes);
}

void node_app_restart(node_t *n)
{
    const ctrl_kind kind = n->app.kind;
    n->params_ok = app_init(&n->app, &n->params, kind) == 0;
}

void node_disarm(node_t *n)
{
    app_stop(&n->app);
    n->mode = ROV_CAN_MODE_DISARMED;
    n->degraded = ROV_CAN_CAUSE_NONE;
    n->track_end_s = -1.0f;
    /* A latched app fault (non-finite, IMU time-out, controller error) needs a fresh app: the
     * INS aligns again before the next arm. */
    if (n->app.mode == APP_MODE_FAULT || (n->app.faults & APP_FAULT_CTRL) != 0u) {
        node_app_restart(n);
    }
}

/* Bit i: driver i+1 of the vehicle not heard within the motor time-out (*missing), heard with
 * fault flags (*faulty); a driver heard that the vehicle has not (*extra). */
static void motor_masks(const node_t *n, float now, uint8_t *missing, uint8_t *extra,
                        uint8_t *faulty)
{
    const uint32_t nt = node_thruster_count(n);
    uint8_t mi = 0u, ex = 0u, fa = 0u;
    for (uint32_t i = 0; i < (uint32_t)ROV_MAX_THRUSTERS; ++i) {
        const uint8_t bit = (uint8_t)(1u << i);
        const bool fresh =
            node_fresh(n->have_motor[i], n->t_motor[i], now, n->cfg.motor_timeout_s);
        if (i >= nt) {
            ex = fresh ? (uint8_t)(ex | bit) : ex;
        } else if (!fresh) {
            mi = (uint8_t)(mi | bit);
        } else if (n->motor_faults[i] != 0u) {
            fa = (uint8_t)(fa | bit);
        }
    }
    *missing = mi;
    *extra = ex;
    *faulty = fa;
}

void node_get_health(const node_t *n, node_health *h)
{
    if (n == NULL || h == NULL) {
        return;
    }
    const float now = n->t_now;
    h->params_ok = n->params_ok;
    h->nav_ready = n->params_ok &&
                   (n->app.mode == APP_MODE_READY || n->app.mode == APP_MODE_TRACKING) &&
                   ins_healthy(&n->app.ins);
    h->sensors_ok = node_fresh(n->have_imu, n->t_imu, now, n->cfg.sensor_timeout_s);
    h->host_ok = node_fresh(n->have_host, n->t_host, now, n->cfg.host_timeout_s);
    uint8_t mi = 0u, ex = 0u, fa = 0u;
    if (n->cfg.require_motors) {
        motor_masks(n, now, &mi, &ex, &fa);
    }
    h->motors_ok = (mi | ex | fa) == 0u;
}

rov_can_arm_reason node_arm_reason(const node_t *n, uint8_t *missing, uint8_t *extra)
{
    uint8_t mi = 0u, ex = 0u, fa = 0u;
    if (n != NULL && n->cfg.require_motors) {
        motor_masks(n, n->t_now, &mi, &ex, &fa);
    }
    if (missing != NULL) {
        *missing = mi;
    }
    if (extra != NULL) {
        *extra = ex;
    }
    if (n == NULL || n->mode != ROV_CAN_MODE_DISARMED) {
        return ROV_CAN_ARM_REASON_NOT_DISARMED;
    }
    node_health h;
    node_get_health(n, &h);
    if (!h.params_ok) {
        return ROV_CAN_ARM_REASON_PARAMS;
    }
    if (!h.nav_ready) {
        return ROV_CAN_ARM_REASON_NAV_NOT_READY;
    }
    if (!h.sensors_ok) {
        return ROV_CAN_ARM_REASON_SENSORS;
    }
    if (!h.host_ok) {
        return ROV_CAN_ARM_REASON_HOST;
    }
    if (mi != 0u) {
        return ROV_CAN_ARM_REASON_MOTORS_MISSING;
    }
    if (ex != 0u) {
        return ROV_CAN_ARM_REASON_MOTORS_EXTRA;
    }
    if (fa != 0u) {
        return ROV_CAN_ARM_REASON_MOTOR_FAULT;
    }
    if ((n->app.faults & ~APP_FAULT_INS) != 0u || n->app.mode != APP_MODE_READY) {
        return ROV_CAN_ARM_REASON_APP_FAULT;
    }
    return ROV_CAN_ARM_REASON_NONE;
}

bool node_arm_ready(const node_t *n)
{
    return node_arm_reason(n, NULL, NULL) == ROV_CAN_ARM_REASON_NONE;
}

/* INS health bits that degrade instead of failing safe: the horizontal aiding (DVL) and the
 * heading reference; what remains (IMU, depth) still holds depth and heading. */
#define NODE_DVL_BITS (INS_HEALTH_DVL_FAULT | INS_HEALTH_DVL_TIMEOUT)
#define NODE_HEADING_BITS (INS_HEALTH_HEADING_FAULT | INS_HEALTH_HEADING_TIMEOUT)
#define NODE_DEPTH_BITS (INS_HEALTH_DEPTH_FAULT | INS_HEALTH_DEPTH_TIMEOUT)

node_cause node_degrade_check(const node_t *n)
{
    const uint32_t h = n->app.ins.health;
    if ((h & NODE_DVL_BITS) != 0u) {
        return ROV_CAN_CAUSE_DVL_LOST;
    }
    if ((h & NODE_HEADING_BITS) != 0u) {
        return ROV_CAN_CAUSE_HEADING_LOST;
    }
    return ROV_CAN_CAUSE_NONE;
}

void node_degrade(node_t *n, node_cause c)
{
    if (node_hold_here(n) != NODE_OK) {
        node_enter_failsafe(n, ROV_CAN_CAUSE_INTERNAL);
        return;
    }
    app_set_horizontal_off(&n->app, true, n->t_now);
    n->degraded = c;
    n->cause = c;
    node_sat_inc(&n->diag.degradations);
}

static int start_traj(node_t *n, const traj_config *c, node_mode to, float duration_s)
{
    if (to == ROV_CAN_MODE_TRACKING &&
        (n->degraded != ROV_CAN_CAUSE_NONE || node_degrade_check(n) != ROV_CAN_CAUSE_NONE)) {
        return NODE_EREFUSED; /* no tracking without the DVL and the heading */
    }
    if (app_start_trajectory(&n->app, c, n->t_now) != 0) {
        return NODE_EREFUSED;
    }
    n->mode = to;
    n->track_end_s = duration_s > 0.0f ? n->t_now + duration_s : -1.0f;
    return NODE_OK;
}

int node_hold_here(node_t *n)
{
    traj_config *c = &n->traj_scratch;
    *c = n->params.traj;
    c->kind = (float)TRAJ_HOLD;
    c->hold_dx_m = 0.0f;
    c->hold_dy_m = 0.0f;
    c->hold_dz_m = 0.0f;
    c->hold_dpsi_rad = 0.0f;
    return start_traj(n, c, ROV_CAN_MODE_HOLD, 0.0f);
}

int node_on_arm(node_t *n, const uint8_t *d, uint8_t dlc)
{
    struct rov_can_arm_cmd_t s;
    (void)rov_can_arm_cmd_unpack(&s, d, dlc);
    if (s.arm_request == ROV_CAN_ARM_CMD_ARM_REQUEST_DISARM_CHOICE) {
        node_disarm(n);
        return NODE_OK;
    }
    if (s.arm_request == ROV_CAN_ARM_CMD_ARM_REQUEST_ARM_CHOICE) {
        if (node_mode_active(n->mode)) {
            return NODE_OK; /* already armed */
        }
        uint8_t missing = 0u, extra = 0u;
        const rov_can_arm_reason why = node_arm_reason(n, &missing, &extra);
        if (why == ROV_CAN_ARM_REASON_NONE) {
            n->mode = ROV_CAN_MODE_ARMED;
            n->cause = ROV_CAN_CAUSE_NONE;
            n->motor_fault_seen = 0u;
            return NODE_OK;
        }
        node_queue_arm_refused(n, why, missing, extra); /* the host learns why */
    }
    return NODE_EREFUSED;
}

int node_on_mode(node_t *n, const uint8_t *d, uint8_t dlc)
{
    struct rov_can_mode_cmd_t s;
    (void)rov_can_mode_cmd_unpack(&s, d, dlc);
    switch (s.requested_mode) {
    case ROV_CAN_MODE_CMD_REQUESTED_MODE_DISARMED_CHOICE:
        node_disarm(n);
        return NODE_OK;
    case ROV_CAN_MODE_CMD_REQUESTED_MODE_ARMED_CHOICE:
        if (!node_mode_active(n->mode)) {
            return NODE_EREFUSED;
        }
        app_stop(&n->app);
        n->mode = ROV_CAN_MODE_ARMED;
        n->degraded = ROV_CAN_CAUSE_NONE;
        n->track_end_s = -1.0f;
        return NODE_OK;
    case ROV_CAN_MODE_CMD_REQUESTED_MODE_TRACKING_CHOICE:
        if (!node_mode_active(n->mode)) {
            return NODE_EREFUSED;
        }
        return start_traj(n, &n->params.traj, ROV_CAN_MODE_TRACKING, 0.0f);
    case ROV_CAN_MODE_CMD_REQUESTED_MODE_HOLD_CHOICE:
        if (!node_mode_active(n->mode)) {
            return NODE_EREFUSED;
        }
        return node_hold_here(n);
    default:
        return NODE_EREFUSED; /* FAILSAFE is entered by the board only */
    }
}

/* ControllerSel.Controller and BoardHeartbeat.Controller carry a ctrl_kind as it is. */
typedef char node_ctrl_kinds_match_dbc[(CTRL_HSMC == (int)ROV_CAN_CONTROLLER_HSMC &&
                                        CTRL_STA == (int)ROV_CAN_CONTROLLER_STA &&
                                        CTRL_PID == (int)ROV_CAN_CONTROLLER_PID &&
                                        ROV_CAN_CONTROLLER_COUNT == 3u)
                                           ? 1
                                           : -1];

int node_on_controller(node_t *n, const uint8_t *d, uint8_t dlc)
{
    struct rov_can_controller_sel_t s;
    (void)rov_can_controller_sel_unpack(&s, d, dlc);
    if (n->mode != ROV_CAN_MODE_DISARMED || s.controller >= ROV_CAN_CONTROLLER_COUNT) {
        return NODE_EREFUSED;
    }
    return app_set_controller(&n->app, (ctrl_kind)s.controller) == 0 ? NODE_OK : NODE_EREFUSED;
}

int node_on_traj(node_t *n, const uint8_t *d, uint8_t dlc)
{
    struct rov_can_traj_start_t s;
    (void)rov_can_traj_start_unpack(&s, d, dlc);
    if (!node_mode_active(n->mode)) {
        return NODE_EREFUSED;
    }
    const float size = rov_can_traj_start_size_decode(s.size);
    const float period = rov_can_traj_start_period_decode(s.period);
    const float vz = rov_can_traj_start_descent_rate_decode(s.descent_rate);
    const float duration = rov_can_traj_start_duration_decode(s.duration);
    traj_config *c = &n->traj_scratch;
    *c = n->params.traj;
    switch (s.traj_type) {
    case ROV_CAN_TRAJ_START_TRAJ_TYPE_HOLD_HERE_CHOICE:
        return node_hold_here(n);
    case ROV_CAN_TRAJ_START_TRAJ_TYPE_HELIX_CHOICE:
        c->kind = (float)TRAJ_HELIX;
        if (size > 0.0f) {
            c->helix_radius_m = size;
        }
        if (period > 0.0f) {
            c->helix_period_s = period;
        }
        c->helix_vz_mps = vz;
        break;
    case ROV_CAN_TRAJ_START_TRAJ_TYPE_SQUARE_CHOICE:
        c->kind = (float)TRAJ_SQUARE;
        if (size > 0.0f) {
            c->square_side_m = size;
        }
        if (period > 0.0f) {
            c->square_speed_mps = 4.0f * c->square_side_m / period; /* one lap per Period */
        }
        break;
    case ROV_CAN_TRAJ_START_TRAJ_TYPE_DIRECTION_CHANGE_CHOICE:
        c->kind = (float)TRAJ_WAYPOINTS; /* the configured traj.wp.* path */
        break;
    default:
        return NODE_EREFUSED;
    }
    return start_traj(n, c, ROV_CAN_MODE_TRACKING, duration);
}

/* The first failsafe condition that holds while active, or NONE. */
node_cause node_failsafe_check(node_t *n, float t_s)
{
    if (!isfinite(t_s) || n->pending_cause != ROV_CAN_CAUSE_NONE) {
        return ROV_CAN_CAUSE_NON_FINITE;
    }
    if (n->app.mode == APP_MODE_FAULT) {
        if ((n->app.faults & APP_FAULT_NONFINITE) != 0u) {
            return ROV_CAN_CAUSE_NON_FINITE;
        }
        if ((n->app.faults & APP_FAULT_IMU_TIMEOUT) != 0u) {
            return ROV_CAN_CAUSE_SENSOR_TIMEOUT;
        }
        return ROV_CAN_CAUSE_INTERNAL;
    }
    node_health h;
    node_get_health(n, &h);
    if (!h.host_ok) {
        return ROV_CAN_CAUSE_HOST_HEARTBEAT_TIMEOUT;
    }
    if (!h.sensors_ok) {
        return ROV_CAN_CAUSE_SENSOR_TIMEOUT;
    }
    if (n->cfg.require_motors) {
        bool fault = n->motor_fault_seen != 0u;
        bool silent = false;
        for (uint32_t i = 0; i < node_thruster_count(n); ++i) {
            fault = fault || n->motor_faults[i] != 0u;
            silent = silent ||
                     !node_fresh(n->have_motor[i], n->t_motor[i], t_s, n->cfg.motor_timeout_s);
        }
        if (fault) {
            return ROV_CAN_CAUSE_MOTOR_FAULT;
        }
        if (silent) {
            return ROV_CAN_CAUSE_MOTOR_SILENT;
        }
    }
    const uint32_t ins_h = n->app.ins.health;
    if ((ins_h & INS_HEALTH_IMU_FAULT) != 0u) {
        return ROV_CAN_CAUSE_IMU_FAULT;
    }
    if ((ins_h & NODE_DEPTH_BITS) != 0u) {
        return ROV_CAN_CAUSE_DEPTH_LOST; /* 0 V: the vehicle is positively buoyant */
    }
    /* DVL and heading losses degrade (node_degrade_check; ARMED is at 0 V already) */
    if ((ins_h & ~(uint32_t)(NODE_DVL_BITS | NODE_HEADING_BITS)) != 0u) {
        return ROV_CAN_CAUSE_INS_UNHEALTHY;
    }
    if ((n->app.faults & APP_FAULT_CTRL) != 0u) {
        return ROV_CAN_CAUSE_INTERNAL;
    }
    if (!all_finite(n->out.volts, ROV_MAX_THRUSTERS)) {
        return ROV_CAN_CAUSE_NON_FINITE;
    }
    if ((n->mode == ROV_CAN_MODE_TRACKING || n->mode == ROV_CAN_MODE_HOLD) &&
        n->app.mode != APP_MODE_TRACKING) {
        return ROV_CAN_CAUSE_INTERNAL; /* the app stopped under us */
    }
    return ROV_CAN_CAUSE_NONE;
}
