/* The board's CAN node: see node.h for the contract, docs/protocol.md "Board behaviour". */
#include "node/node.h"

#include <math.h>
#include <string.h>

#include "proto/can_codec.h"

/* Receivers of the consumed E2E messages. */
enum {
    RX_ARM = 0,
    RX_MS1, /* MotorStatus1..4: RX_MS1 + i */
    RX_MS2,
    RX_MS3,
    RX_MS4,
    RX_ACC,
    RX_GYRO,
    RX_DVL,
    RX_DEPTH,
    RX_HEADING,
    RX_TICK,
    RX_HB,
    RX_MODE,
    RX_CSEL,
    RX_TRAJ,
    RX_PSET,
    RX_PGET,
    RX_COUNT
};

typedef char node_rx_count_matches[(RX_COUNT == (int)NODE_N_RX) ? 1 : -1];

static const char *const k_prefix[NODE_N_TABLES] = {"hsmc.", "sta.",   "pid.",    "traj.",
                                                    "ins.",  "alloc.", "thrmap.", "app."};

/* Physical limits the telemetry saturates at: inside the DBC ranges of the signals
 * (tests/c/node/test_node.c checks each against the generated _is_in_phys_range). */
#define LIM_VOLT 10.0f
#define LIM_POS 1048.0f
#define LIM_ANGLE 3.2767f
#define LIM_POS_STD 65.535f
#define LIM_VEL 32.767f
#define LIM_RATE 3.2767f
#define LIM_ERR 16.383f
#define LIM_SURF 32.767f

static void sat_inc(uint32_t *c)
{
    if (*c < UINT32_MAX) {
        ++*c;
    }
}

static float sat(float v, float lo, float hi)
{
    if (!isfinite(v)) {
        return 0.0f;
    }
    return fminf(fmaxf(v, lo), hi);
}

static bool all_finite(const float *v, size_t k)
{
    for (size_t i = 0; i < k; ++i) {
        if (!isfinite(v[i])) {
            return false;
        }
    }
    return true;
}

/* Float rounding margin of the time-outs: ages are differences of float times (t = k / 200
 * in lockstep), so exactly 100 ms can come out a few ulp above 0.1 s. Well below one cycle. */
#define NODE_TIME_EPS_S 1e-3f

/* Fresh when seen and at most timeout old; NaN ages (non-finite clocks) are stale. */
static bool fresh(bool have, float t_last, float now, float timeout)
{
    return have && (now - t_last) <= timeout + NODE_TIME_EPS_S;
}

static int rx_index(uint32_t id)
{
    switch (id) {
    case ROV_CAN_ARM_CMD_FRAME_ID: return RX_ARM;
    case ROV_CAN_MOTOR_STATUS1_FRAME_ID: return RX_MS1;
    case ROV_CAN_MOTOR_STATUS2_FRAME_ID: return RX_MS2;
    case ROV_CAN_MOTOR_STATUS3_FRAME_ID: return RX_MS3;
    case ROV_CAN_MOTOR_STATUS4_FRAME_ID: return RX_MS4;
    case ROV_CAN_HIL_IMU_ACCEL_FRAME_ID: return RX_ACC;
    case ROV_CAN_HIL_IMU_GYRO_FRAME_ID: return RX_GYRO;
    case ROV_CAN_HIL_DVL_FRAME_ID: return RX_DVL;
    case ROV_CAN_HIL_DEPTH_FRAME_ID: return RX_DEPTH;
    case ROV_CAN_HIL_HEADING_FRAME_ID: return RX_HEADING;
    case ROV_CAN_HIL_TICK_FRAME_ID: return RX_TICK;
    case ROV_CAN_HOST_HEARTBEAT_FRAME_ID: return RX_HB;
    case ROV_CAN_MODE_CMD_FRAME_ID: return RX_MODE;
    case ROV_CAN_CONTROLLER_SEL_FRAME_ID: return RX_CSEL;
    case ROV_CAN_TRAJ_START_FRAME_ID: return RX_TRAJ;
    case ROV_CAN_PARAM_SET_FRAME_ID: return RX_PSET;
    case ROV_CAN_PARAM_GET_FRAME_ID: return RX_PGET;
    default: return -1;
    }
}

static bool is_command(int k)
{
    return k == RX_ARM || k == RX_MODE || k == RX_CSEL || k == RX_TRAJ || k == RX_PSET ||
           k == RX_PGET;
}

void node_config_default(node_config *cfg)
{
    if (cfg == NULL) {
        return;
    }
    cfg->rate_hz = 200.0f;
    cfg->host_timeout_s = 0.1f;
    cfg->sensor_timeout_s = 0.1f;
    cfg->motor_timeout_s = 0.1f;
    cfg->heartbeat_decim = 20u;
    cfg->telemetry_decim = 4u;
    cfg->stream_max_delta = 2u;
    cfg->require_motors = true;
}

static bool config_ok(const node_config *c)
{
    return c->rate_hz >= 1.0f && c->rate_hz <= 1000.0f && c->host_timeout_s > 0.0f &&
           c->sensor_timeout_s > 0.0f && c->motor_timeout_s > 0.0f &&
           c->host_timeout_s <= 10.0f && c->sensor_timeout_s <= 10.0f &&
           c->motor_timeout_s <= 10.0f && c->stream_max_delta >= 1u &&
           c->stream_max_delta <= E2E_COUNTER_MAX;
}

static void rx_setup(node_t *n)
{
    for (size_t i = 0; i < can_codec_count(); ++i) {
        const can_codec_msg_info *m = can_codec_at(i);
        const int k = (m != NULL) ? rx_index(m->frame_id) : -1;
        if (k >= 0) {
            const uint8_t delta = is_command(k) ? 1u : n->cfg.stream_max_delta;
            e2e_rx_init(&n->rx[k], m->data_id, m->dlc, delta);
        }
    }
}

static void rx_resync_all(node_t *n)
{
    for (size_t k = 0; k < NODE_N_RX; ++k) {
        e2e_rx_resync(&n->rx[k]);
    }
}

/* (Re)starts the app on n->params; ParamsOk follows the result. */
static void app_restart(node_t *n)
{
    const ctrl_kind kind = n->app.kind;
    n->params_ok = app_init(&n->app, &n->params, kind) == 0;
}

int node_init(node_t *n, const app_params *p, ctrl_kind kind, const node_config *cfg)
{
    if (n == NULL || p == NULL) {
        return NODE_EARG;
    }
    memset(n, 0, sizeof *n);
    if (cfg != NULL) {
        n->cfg = *cfg;
    } else {
        node_config_default(&n->cfg);
    }
    n->params = *p;
    n->params.app.auto_start = 0.0f; /* the board starts tracking on a host command only */
    n->mode = NODE_MODE_DISARMED;
    n->cause = NODE_CAUSE_NONE;
    n->pending_cause = NODE_CAUSE_NONE;
    n->track_end_s = -1.0f;
    e2e_tx_init(&n->tx_cmd, ROV_CAN_THRUSTER_CMD_E2E_DATA_ID);
    const bool cfg_good = config_ok(&n->cfg);
    if (!cfg_good) {
        node_config_default(&n->cfg);
    }
    rx_setup(n);
    n->params_ok = app_init(&n->app, &n->params, kind) == 0;
    if (!n->params_ok) {
        n->app.kind = kind;
    }
    return (cfg_good && n->params_ok) ? NODE_OK : NODE_ECONFIG;
}

/* ---- modes ---- */

static bool is_active(node_mode m)
{
    return m == NODE_MODE_ARMED || m == NODE_MODE_TRACKING || m == NODE_MODE_HOLD;
}

static void enter_failsafe(node_t *n, node_cause c)
{
    if (n->mode == NODE_MODE_FAILSAFE) {
        return;
    }
    n->mode = NODE_MODE_FAILSAFE;
    n->cause = c;
    n->track_end_s = -1.0f;
    app_stop(&n->app);
    sat_inc(&n->diag.failsafes);
}

static void disarm(node_t *n)
{
    app_stop(&n->app);
    n->mode = NODE_MODE_DISARMED;
    n->track_end_s = -1.0f;
    /* A latched app fault (non-finite, IMU time-out, controller error) needs a fresh app: the
     * INS aligns again before the next arm. */
    if (n->app.mode == APP_MODE_FAULT || (n->app.faults & APP_FAULT_CTRL) != 0u) {
        app_restart(n);
    }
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
    h->sensors_ok = fresh(n->have_imu, n->t_imu, now, n->cfg.sensor_timeout_s);
    h->host_ok = fresh(n->have_host, n->t_host, now, n->cfg.host_timeout_s);
    bool motors = true;
    if (n->cfg.require_motors) {
        for (int i = 0; i < 4; ++i) {
            motors = motors && n->motor_faults[i] == 0u &&
                     fresh(n->have_motor[i], n->t_motor[i], now, n->cfg.motor_timeout_s);
        }
    }
    h->motors_ok = motors;
}

bool node_arm_ready(const node_t *n)
{
    if (n == NULL || n->mode != NODE_MODE_DISARMED) {
        return false;
    }
    node_health h;
    node_get_health(n, &h);
    return h.params_ok && h.nav_ready && h.sensors_ok && h.host_ok && h.motors_ok &&
           (n->app.faults & ~APP_FAULT_INS) == 0u && n->app.mode == APP_MODE_READY;
}

static int start_traj(node_t *n, const traj_config *c, node_mode to, float duration_s)
{
    if (app_start_trajectory(&n->app, c, n->t_now) != 0) {
        return NODE_EREFUSED;
    }
    n->mode = to;
    n->track_end_s = duration_s > 0.0f ? n->t_now + duration_s : -1.0f;
    return NODE_OK;
}

static int hold_here(node_t *n)
{
    traj_config *c = &n->traj_scratch;
    *c = n->params.traj;
    c->kind = (float)TRAJ_HOLD;
    c->hold_dx_m = 0.0f;
    c->hold_dy_m = 0.0f;
    c->hold_dz_m = 0.0f;
    c->hold_dpsi_rad = 0.0f;
    return start_traj(n, c, NODE_MODE_HOLD, 0.0f);
}

/* ---- TX ---- */

static void queue_cycle(node_t *n, uint32_t id, const uint8_t *data, uint8_t dlc)
{
    if (n->txq_cycle_len >= NODE_TXQ_CYCLE) {
        sat_inc(&n->diag.tx_overflow);
        return;
    }
    node_frame *f = &n->txq_cycle[n->txq_cycle_len++];
    f->id = id;
    f->dlc = dlc;
    memset(f->data, 0, sizeof f->data);
    memcpy(f->data, data, dlc);
}

static void queue_reply(node_t *n, uint32_t table, uint32_t status, uint32_t index, float value)
{
    if (n->txq_reply_pos > 0u && n->txq_reply_len >= NODE_TXQ_REPLY) {
        const uint8_t left = (uint8_t)(n->txq_reply_len - n->txq_reply_pos);
        memmove(&n->txq_reply[0], &n->txq_reply[n->txq_reply_pos], left * sizeof n->txq_reply[0]);
        n->txq_reply_len = left;
        n->txq_reply_pos = 0u;
    }
    if (n->txq_reply_len >= NODE_TXQ_REPLY) {
        sat_inc(&n->diag.tx_overflow);
        return;
    }
    struct rov_can_param_value_t s;
    memset(&s, 0, sizeof s);
    s.table = (uint8_t)(table & 0xFu);
    s.status = (uint8_t)(status & 0xFu);
    s.index = (uint8_t)(index & 0xFFu);
    s.value = value;
    node_frame *f = &n->txq_reply[n->txq_reply_len++];
    memset(f, 0, sizeof *f);
    f->id = ROV_CAN_PARAM_VALUE_FRAME_ID;
    f->dlc = ROV_CAN_PARAM_VALUE_LENGTH;
    (void)rov_can_param_value_pack(f->data, &s, sizeof f->data);
}

bool node_drain(node_t *n, node_frame *out)
{
    if (n == NULL || out == NULL) {
        return false;
    }
    if (n->txq_cycle_pos < n->txq_cycle_len) {
        *out = n->txq_cycle[n->txq_cycle_pos++];
    } else if (n->txq_reply_pos < n->txq_reply_len) {
        *out = n->txq_reply[n->txq_reply_pos++];
        if (n->txq_reply_pos >= n->txq_reply_len) {
            n->txq_reply_pos = 0u;
            n->txq_reply_len = 0u;
        }
    } else {
        return false;
    }
    sat_inc(&n->diag.tx_frames);
    return true;
}

static void thruster_frame(node_t *n, bool enable, const float volts[4], node_frame *f)
{
    struct rov_can_thruster_cmd_t s;
    memset(&s, 0, sizeof s);
    s.enable = enable ? 1u : 0u;
    s.t1_voltage = rov_can_thruster_cmd_t1_voltage_encode(sat(volts[0], -LIM_VOLT, LIM_VOLT));
    s.t2_voltage = rov_can_thruster_cmd_t2_voltage_encode(sat(volts[1], -LIM_VOLT, LIM_VOLT));
    s.t3_voltage = rov_can_thruster_cmd_t3_voltage_encode(sat(volts[2], -LIM_VOLT, LIM_VOLT));
    s.t4_voltage = rov_can_thruster_cmd_t4_voltage_encode(sat(volts[3], -LIM_VOLT, LIM_VOLT));
    memset(f, 0, sizeof *f);
    f->id = ROV_CAN_THRUSTER_CMD_FRAME_ID;
    f->dlc = ROV_CAN_THRUSTER_CMD_LENGTH;
    (void)rov_can_thruster_cmd_pack(f->data, &s, sizeof f->data);
    (void)e2e_protect(&n->tx_cmd, f->data, f->dlc);
}

void node_safe_frame(node_t *n, node_frame *out)
{
    if (n == NULL || out == NULL) {
        return;
    }
    if (n->mode != NODE_MODE_DISARMED) {
        disarm(n);
    }
    const float zero[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    thruster_frame(n, false, zero, out);
}

static uint16_t sat16(uint32_t v)
{
    return (uint16_t)(v > 0xFFFFu ? 0xFFFFu : v);
}

uint32_t node_e2e_errors(const node_t *n)
{
    return n != NULL ? n->diag.rx_e2e_errors : 0u;
}

static void queue_heartbeat(node_t *n)
{
    node_health h;
    node_get_health(n, &h);
    struct rov_can_board_heartbeat_t s;
    memset(&s, 0, sizeof s);
    s.mode = (uint8_t)n->mode;
    s.controller = (uint8_t)n->app.kind;
    s.ins_ok = h.nav_ready ? 1u : 0u;
    s.sensors_ok = h.sensors_ok ? 1u : 0u;
    s.host_ok = h.host_ok ? 1u : 0u;
    s.motors_ok = h.motors_ok ? 1u : 0u;
    s.params_ok = h.params_ok ? 1u : 0u;
    s.cause = (uint8_t)n->cause;
    s.e2e_errors = sat16(n->diag.rx_e2e_errors);
    s.dropped_frames = sat16(n->diag.rx_dropped);
    s.sequence = n->hb_sequence++;
    uint8_t d[8] = {0};
    (void)rov_can_board_heartbeat_pack(d, &s, sizeof d);
    queue_cycle(n, ROV_CAN_BOARD_HEARTBEAT_FRAME_ID, d, ROV_CAN_BOARD_HEARTBEAT_LENGTH);
}

static void queue_telemetry(node_t *n)
{
    const ins_output *nav = &n->out.nav;
    const ctrl_output *c = &n->out.ctrl;
    uint8_t d[8];
    {
        struct rov_can_nav_position_t s;
        s.pos_x = rov_can_nav_position_pos_x_encode(sat(nav->eta[0], -LIM_POS, LIM_POS));
        s.pos_y = rov_can_nav_position_pos_y_encode(sat(nav->eta[1], -LIM_POS, LIM_POS));
        s.pos_z = rov_can_nav_position_pos_z_encode(sat(nav->eta[2], -LIM_POS, LIM_POS));
        memset(d, 0, sizeof d);
        (void)rov_can_nav_position_pack(d, &s, sizeof d);
        queue_cycle(n, ROV_CAN_NAV_POSITION_FRAME_ID, d, ROV_CAN_NAV_POSITION_LENGTH);
    }
    {
        float var = fmaxf(fmaxf(nav->var_diag[INS_IX_POS], nav->var_diag[INS_IX_POS + 1]),
                          nav->var_diag[INS_IX_POS + 2]);
        const float std = (isfinite(var) && var > 0.0f) ? sqrtf(var) : 0.0f;
        struct rov_can_nav_attitude_t s;
        s.roll = rov_can_nav_attitude_roll_encode(sat(nav->eta[3], -LIM_ANGLE, LIM_ANGLE));
        s.pitch = rov_can_nav_attitude_pitch_encode(sat(nav->eta[4], -LIM_ANGLE, LIM_ANGLE));
        s.yaw = rov_can_nav_attitude_yaw_encode(sat(nav->eta[5], -LIM_ANGLE, LIM_ANGLE));
        s.pos_std = rov_can_nav_attitude_pos_std_encode(sat(std, 0.0f, LIM_POS_STD));
        memset(d, 0, sizeof d);
        (void)rov_can_nav_attitude_pack(d, &s, sizeof d);
        queue_cycle(n, ROV_CAN_NAV_ATTITUDE_FRAME_ID, d, ROV_CAN_NAV_ATTITUDE_LENGTH);
    }
    {
        struct rov_can_nav_velocity_t s;
        s.vel_u = rov_can_nav_velocity_vel_u_encode(sat(nav->nu[0], -LIM_VEL, LIM_VEL));
        s.vel_v = rov_can_nav_velocity_vel_v_encode(sat(nav->nu[1], -LIM_VEL, LIM_VEL));
        s.vel_w = rov_can_nav_velocity_vel_w_encode(sat(nav->nu[2], -LIM_VEL, LIM_VEL));
        s.yaw_rate = rov_can_nav_velocity_yaw_rate_encode(sat(nav->nu[5], -LIM_RATE, LIM_RATE));
        memset(d, 0, sizeof d);
        (void)rov_can_nav_velocity_pack(d, &s, sizeof d);
        queue_cycle(n, ROV_CAN_NAV_VELOCITY_FRAME_ID, d, ROV_CAN_NAV_VELOCITY_LENGTH);
    }
    {
        struct rov_can_ctrl_track_err_t s;
        s.err_x = rov_can_ctrl_track_err_err_x_encode(sat(c->e[0], -LIM_ERR, LIM_ERR));
        s.err_y = rov_can_ctrl_track_err_err_y_encode(sat(c->e[1], -LIM_ERR, LIM_ERR));
        s.err_z = rov_can_ctrl_track_err_err_z_encode(sat(c->e[2], -LIM_ERR, LIM_ERR));
        s.err_psi = rov_can_ctrl_track_err_err_psi_encode(sat(c->e[5], -LIM_ERR, LIM_ERR));
        memset(d, 0, sizeof d);
        (void)rov_can_ctrl_track_err_pack(d, &s, sizeof d);
        queue_cycle(n, ROV_CAN_CTRL_TRACK_ERR_FRAME_ID, d, ROV_CAN_CTRL_TRACK_ERR_LENGTH);
    }
    {
        struct rov_can_ctrl_surface_t s;
        s.surf_x = rov_can_ctrl_surface_surf_x_encode(sat(c->s_r[0], -LIM_SURF, LIM_SURF));
        s.surf_y = rov_can_ctrl_surface_surf_y_encode(sat(c->s_r[1], -LIM_SURF, LIM_SURF));
        s.surf_z = rov_can_ctrl_surface_surf_z_encode(sat(c->s_r[2], -LIM_SURF, LIM_SURF));
        s.surf_psi = rov_can_ctrl_surface_surf_psi_encode(sat(c->s_r[5], -LIM_SURF, LIM_SURF));
        memset(d, 0, sizeof d);
        (void)rov_can_ctrl_surface_pack(d, &s, sizeof d);
        queue_cycle(n, ROV_CAN_CTRL_SURFACE_FRAME_ID, d, ROV_CAN_CTRL_SURFACE_LENGTH);
    }
}

/* ---- parameter service ---- */

const char *node_table_prefix(uint32_t table)
{
    return table < NODE_N_TABLES ? k_prefix[table] : NULL;
}

static bool has_prefix(const char *name, const char *prefix)
{
    return strncmp(name, prefix, strlen(prefix)) == 0;
}

/* Global app parameter index of (table, index), or a NODE_PARAM_* error status. */
static uint32_t param_resolve(const node_t *n, uint32_t table, uint32_t index, size_t *gi)
{
    if (table >= NODE_N_TABLES) {
        return NODE_PARAM_BAD_TABLE;
    }
    uint32_t k = 0u;
    for (size_t i = 0; i < app_param_count(); ++i) {
        const char *name = NULL;
        const char *unit = NULL;
        float v, lo, hi;
        if (app_param_info(&n->params, i, &name, &unit, &v, &lo, &hi) != PARAM_OK) {
            continue;
        }
        if (has_prefix(name, k_prefix[table])) {
            if (k == index) {
                *gi = i;
                return NODE_PARAM_OK;
            }
            ++k;
        }
    }
    return NODE_PARAM_NOT_FOUND;
}

uint32_t node_param_info(const node_t *n, uint32_t table, uint32_t index, const char **name,
                         const char **unit, float *value, float *min, float *max)
{
    if (n == NULL) {
        return NODE_PARAM_NOT_FOUND;
    }
    size_t gi = 0;
    const uint32_t st = param_resolve(n, table, index, &gi);
    if (st != NODE_PARAM_OK) {
        return st;
    }
    const char *nm = NULL;
    const char *un = NULL;
    float v = 0.0f, lo = 0.0f, hi = 0.0f;
    (void)app_param_info(&n->params, gi, &nm, &un, &v, &lo, &hi);
    if (name != NULL) {
        *name = nm;
    }
    if (unit != NULL) {
        *unit = un;
    }
    if (value != NULL) {
        *value = v;
    }
    if (min != NULL) {
        *min = lo;
    }
    if (max != NULL) {
        *max = hi;
    }
    return NODE_PARAM_OK;
}

int node_param_lookup(const node_t *n, const char *name, uint8_t *table, uint8_t *index)
{
    if (n == NULL || name == NULL) {
        return NODE_EARG;
    }
    for (uint32_t t = 0; t < NODE_N_TABLES; ++t) {
        if (!has_prefix(name, k_prefix[t])) {
            continue;
        }
        for (uint32_t i = 0; i <= 0xFFu; ++i) {
            const char *nm = NULL;
            if (node_param_info(n, t, i, &nm, NULL, NULL, NULL, NULL) != NODE_PARAM_OK) {
                break;
            }
            if (strcmp(nm, name) == 0) {
                if (table != NULL) {
                    *table = (uint8_t)t;
                }
                if (index != NULL) {
                    *index = (uint8_t)i;
                }
                return NODE_OK;
            }
        }
    }
    return NODE_EUNKNOWN;
}

uint32_t node_param_write(node_t *n, uint32_t table, uint32_t index, float value, float *now)
{
    if (now != NULL) {
        *now = 0.0f;
    }
    if (n == NULL) {
        return NODE_PARAM_NOT_FOUND;
    }
    const char *name = NULL;
    float cur = 0.0f, lo = 0.0f, hi = 0.0f;
    const uint32_t st = node_param_info(n, table, index, &name, NULL, &cur, &lo, &hi);
    if (st != NODE_PARAM_OK) {
        return st;
    }
    if (now != NULL) {
        *now = cur;
    }
    if (n->mode != NODE_MODE_DISARMED) {
        return NODE_PARAM_REFUSED_ARMED;
    }
    if (!isfinite(value) || value < lo || value > hi) {
        return NODE_PARAM_OUT_OF_RANGE;
    }
    /* Deviation from the app's range: on the board tracking starts on a host command only. */
    if (strcmp(name, "app.auto_start") == 0 && value > 0.0f) {
        return NODE_PARAM_OUT_OF_RANGE;
    }
    if (app_param_set(&n->params, name, value) != PARAM_OK) {
        return NODE_PARAM_OUT_OF_RANGE;
    }
    if (app_set_params(&n->app, &n->params) != 0) {
        /* A module refused the combination (e.g. a floor above its ceiling): put it back. */
        (void)app_param_set(&n->params, name, cur);
        if (app_set_params(&n->app, &n->params) != 0) {
            app_restart(n);
        }
        return NODE_PARAM_OUT_OF_RANGE;
    }
    n->params_ok = true;
    if (now != NULL) {
        *now = value;
    }
    return NODE_PARAM_OK;
}

/* ---- RX ---- */

static bool push_finite_or_fail(node_t *n, bool finite)
{
    if (finite) {
        return true;
    }
    sat_inc(&n->diag.nonfinite);
    if (is_active(n->mode)) {
        n->pending_cause = NODE_CAUSE_NON_FINITE;
        enter_failsafe(n, NODE_CAUSE_NON_FINITE);
    }
    return false;
}

void node_push_imu(node_t *n, const float gyro_rps[3], const float accel_mps2[3], float t_s)
{
    if (n == NULL || gyro_rps == NULL || accel_mps2 == NULL) {
        return;
    }
    if (!push_finite_or_fail(n, all_finite(gyro_rps, 3) && all_finite(accel_mps2, 3) &&
                                    isfinite(t_s))) {
        return;
    }
    ins_imu_sample s;
    memcpy(s.gyro_rps, gyro_rps, sizeof s.gyro_rps);
    memcpy(s.accel_mps2, accel_mps2, sizeof s.accel_mps2);
    app_push_imu(&n->app, &s, t_s);
    n->t_imu = t_s;
    n->have_imu = true;
}

void node_push_dvl(node_t *n, const float v_body_mps[3], bool valid, float t_s)
{
    if (n == NULL || v_body_mps == NULL) {
        return;
    }
    if (!valid) {
        sat_inc(&n->diag.rx_invalid);
        return;
    }
    if (push_finite_or_fail(n, all_finite(v_body_mps, 3) && isfinite(t_s))) {
        app_push_dvl(&n->app, v_body_mps, true, t_s);
    }
}

void node_push_depth(node_t *n, float depth_m, float t_s)
{
    if (n != NULL && push_finite_or_fail(n, isfinite(depth_m) && isfinite(t_s))) {
        app_push_depth(&n->app, depth_m, t_s);
    }
}

void node_push_heading(node_t *n, float psi_rad, float t_s)
{
    if (n != NULL && push_finite_or_fail(n, isfinite(psi_rad) && isfinite(t_s))) {
        app_push_heading(&n->app, psi_rad, t_s);
    }
}

static void try_push_imu(node_t *n, float t_s)
{
    if (n->acc_pending && n->gyro_pending) {
        n->acc_pending = false;
        n->gyro_pending = false;
        node_push_imu(n, n->gyro_rps, n->acc_mps2, t_s);
    }
}

static int on_arm(node_t *n, const uint8_t *d, uint8_t dlc)
{
    struct rov_can_arm_cmd_t s;
    (void)rov_can_arm_cmd_unpack(&s, d, dlc);
    if (s.arm_request == ROV_CAN_ARM_CMD_ARM_REQUEST_DISARM_CHOICE) {
        disarm(n);
        return NODE_OK;
    }
    if (s.arm_request == ROV_CAN_ARM_CMD_ARM_REQUEST_ARM_CHOICE) {
        if (is_active(n->mode)) {
            return NODE_OK; /* already armed */
        }
        if (node_arm_ready(n)) {
            n->mode = NODE_MODE_ARMED;
            n->cause = NODE_CAUSE_NONE;
            n->motor_fault_seen = 0u;
            return NODE_OK;
        }
    }
    return NODE_EREFUSED;
}

static int on_mode(node_t *n, const uint8_t *d, uint8_t dlc)
{
    struct rov_can_mode_cmd_t s;
    (void)rov_can_mode_cmd_unpack(&s, d, dlc);
    switch (s.requested_mode) {
    case ROV_CAN_MODE_CMD_REQUESTED_MODE_DISARMED_CHOICE:
        disarm(n);
        return NODE_OK;
    case ROV_CAN_MODE_CMD_REQUESTED_MODE_ARMED_CHOICE:
        if (!is_active(n->mode)) {
            return NODE_EREFUSED;
        }
        app_stop(&n->app);
        n->mode = NODE_MODE_ARMED;
        n->track_end_s = -1.0f;
        return NODE_OK;
    case ROV_CAN_MODE_CMD_REQUESTED_MODE_TRACKING_CHOICE:
        if (!is_active(n->mode)) {
            return NODE_EREFUSED;
        }
        return start_traj(n, &n->params.traj, NODE_MODE_TRACKING, 0.0f);
    case ROV_CAN_MODE_CMD_REQUESTED_MODE_HOLD_CHOICE:
        if (!is_active(n->mode)) {
            return NODE_EREFUSED;
        }
        return hold_here(n);
    default:
        return NODE_EREFUSED; /* FAILSAFE is entered by the board only */
    }
}

static int on_controller(node_t *n, const uint8_t *d, uint8_t dlc)
{
    struct rov_can_controller_sel_t s;
    (void)rov_can_controller_sel_unpack(&s, d, dlc);
    if (n->mode != NODE_MODE_DISARMED || s.controller > (uint8_t)CTRL_PID) {
        return NODE_EREFUSED;
    }
    return app_set_controller(&n->app, (ctrl_kind)s.controller) == 0 ? NODE_OK : NODE_EREFUSED;
}

static int on_traj(node_t *n, const uint8_t *d, uint8_t dlc)
{
    struct rov_can_traj_start_t s;
    (void)rov_can_traj_start_unpack(&s, d, dlc);
    if (!is_active(n->mode)) {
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
        return hold_here(n);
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
    return start_traj(n, c, NODE_MODE_TRACKING, duration);
}

static int on_param_set(node_t *n, const uint8_t *d, uint8_t dlc)
{
    struct rov_can_param_set_t s;
    (void)rov_can_param_set_unpack(&s, d, dlc);
    float now = 0.0f;
    const uint32_t st = node_param_write(n, s.table, s.index, s.value, &now);
    queue_reply(n, s.table, st, s.index, now);
    return NODE_OK;
}

static int on_param_get(node_t *n, const uint8_t *d, uint8_t dlc)
{
    struct rov_can_param_get_t s;
    (void)rov_can_param_get_unpack(&s, d, dlc);
    float v = 0.0f;
    const uint32_t st = node_param_info(n, s.table, s.index, NULL, NULL, &v, NULL, NULL);
    queue_reply(n, s.table, st, s.index, v);
    return NODE_OK;
}

static int on_motor(node_t *n, int i, const uint8_t *d, uint8_t dlc, float t_s)
{
    uint8_t index = 0u;
    uint8_t faults = 0u;
    /* Four messages with one layout: each through its own generated unpack. */
#define NODE_MS_UNPACK(N)                                                                    \
    do {                                                                                     \
        struct rov_can_motor_status##N##_t m_;                                               \
        (void)rov_can_motor_status##N##_unpack(&m_, d, dlc);                                 \
        index = m_.index;                                                                    \
        faults = m_.fault_flags;                                                             \
    } while (0)
    switch (i) {
    case 0: NODE_MS_UNPACK(1); break;
    case 1: NODE_MS_UNPACK(2); break;
    case 2: NODE_MS_UNPACK(3); break;
    default: NODE_MS_UNPACK(4); break;
    }
#undef NODE_MS_UNPACK
    if (index != (uint8_t)(i + 1)) {
        sat_inc(&n->diag.rx_invalid); /* a driver claiming another's slot is not trusted */
        return NODE_OK;
    }
    n->t_motor[i] = t_s;
    n->have_motor[i] = true;
    n->motor_faults[i] = faults;
    if (faults != 0u) {
        n->motor_fault_seen = (uint8_t)(n->motor_fault_seen | (1u << i));
    }
    return NODE_OK;
}

/* Common receive checks. Returns NODE_OK with the receiver index in *k, NODE_IGNORED or a
 * negative NODE_E* code. */
static int rx_check(node_t *n, uint32_t id, const uint8_t *data, uint8_t dlc, int *k_out)
{
    sat_inc(&n->diag.rx_frames);
    const can_codec_msg_info *m = can_codec_lookup(id);
    if (m == NULL) {
        sat_inc(&n->diag.rx_unknown_id);
        sat_inc(&n->diag.rx_dropped);
        return NODE_EUNKNOWN;
    }
    if (dlc != m->dlc) {
        sat_inc(&n->diag.rx_bad_dlc);
        sat_inc(&n->diag.rx_dropped);
        return NODE_EDLC;
    }
    const int k = rx_index(id);
    if (k < 0) {
        sat_inc(&n->diag.rx_ignored);
        return NODE_IGNORED;
    }
    if (!e2e_accepted(e2e_check(&n->rx[k], data, dlc))) {
        sat_inc(&n->diag.rx_e2e_errors);
        sat_inc(&n->diag.rx_dropped);
        return NODE_EE2E;
    }
    *k_out = k;
    return NODE_OK;
}

int node_hil_tick(node_t *n, const uint8_t *data, uint8_t dlc, uint32_t *tick)
{
    if (n == NULL || tick == NULL || (dlc > 0u && data == NULL)) {
        return NODE_EARG;
    }
    int k = -1;
    const int rc = rx_check(n, ROV_CAN_HIL_TICK_FRAME_ID, data, dlc, &k);
    if (rc != NODE_OK) {
        return rc;
    }
    struct rov_can_hil_tick_t s;
    (void)rov_can_hil_tick_unpack(&s, data, dlc);
    *tick = s.tick_counter;
    sat_inc(&n->diag.rx_used);
    return NODE_OK;
}

int node_ingest(node_t *n, uint32_t id, const uint8_t *data, uint8_t dlc, float t_s)
{
    if (n == NULL || (dlc > 0u && data == NULL)) {
        return NODE_EARG;
    }
    int k = -1;
    int rc = rx_check(n, id, data, dlc, &k);
    if (rc != NODE_OK) {
        return rc;
    }
    n->t_now = t_s;
    switch (k) {
    case RX_ARM: rc = on_arm(n, data, dlc); break;
    case RX_MS1:
    case RX_MS2:
    case RX_MS3:
    case RX_MS4: rc = on_motor(n, k - RX_MS1, data, dlc, t_s); break;
    case RX_ACC: {
        struct rov_can_hil_imu_accel_t s;
        (void)rov_can_hil_imu_accel_unpack(&s, data, dlc);
        if (s.valid == 0u) {
            sat_inc(&n->diag.rx_invalid);
            break;
        }
        n->acc_mps2[0] = rov_can_hil_imu_accel_acc_x_decode(s.acc_x);
        n->acc_mps2[1] = rov_can_hil_imu_accel_acc_y_decode(s.acc_y);
        n->acc_mps2[2] = rov_can_hil_imu_accel_acc_z_decode(s.acc_z);
        n->acc_pending = true;
        try_push_imu(n, t_s);
        break;
    }
    case RX_GYRO: {
        struct rov_can_hil_imu_gyro_t s;
        (void)rov_can_hil_imu_gyro_unpack(&s, data, dlc);
        if (s.valid == 0u) {
            sat_inc(&n->diag.rx_invalid);
            break;
        }
        n->gyro_rps[0] = rov_can_hil_imu_gyro_gyro_x_decode(s.gyro_x);
        n->gyro_rps[1] = rov_can_hil_imu_gyro_gyro_y_decode(s.gyro_y);
        n->gyro_rps[2] = rov_can_hil_imu_gyro_gyro_z_decode(s.gyro_z);
        n->gyro_pending = true;
        try_push_imu(n, t_s);
        break;
    }
    case RX_DVL: {
        struct rov_can_hil_dvl_t s;
        (void)rov_can_hil_dvl_unpack(&s, data, dlc);
        const float v[3] = {rov_can_hil_dvl_vel_x_decode(s.vel_x),
                            rov_can_hil_dvl_vel_y_decode(s.vel_y),
                            rov_can_hil_dvl_vel_z_decode(s.vel_z)};
        node_push_dvl(n, v, s.valid != 0u, t_s);
        break;
    }
    case RX_DEPTH: {
        struct rov_can_hil_depth_t s;
        (void)rov_can_hil_depth_unpack(&s, data, dlc);
        if (s.valid == 0u) {
            sat_inc(&n->diag.rx_invalid);
            break;
        }
        node_push_depth(n, rov_can_hil_depth_depth_decode(s.depth), t_s);
        break;
    }
    case RX_HEADING: {
        struct rov_can_hil_heading_t s;
        (void)rov_can_hil_heading_unpack(&s, data, dlc);
        if (s.valid == 0u) {
            sat_inc(&n->diag.rx_invalid);
            break;
        }
        node_push_heading(n, rov_can_hil_heading_heading_decode(s.heading), t_s);
        break;
    }
    case RX_TICK: break; /* real time: ticks carry no information; lockstep: node_hil_tick() */
    case RX_HB:
        n->t_host = t_s;
        n->have_host = true;
        break;
    case RX_MODE: rc = on_mode(n, data, dlc); break;
    case RX_CSEL: rc = on_controller(n, data, dlc); break;
    case RX_TRAJ: rc = on_traj(n, data, dlc); break;
    case RX_PSET: rc = on_param_set(n, data, dlc); break;
    case RX_PGET: rc = on_param_get(n, data, dlc); break;
    default: rc = NODE_EREFUSED; break;
    }
    if (rc == NODE_EREFUSED) {
        sat_inc(&n->diag.cmd_refused);
    } else {
        sat_inc(&n->diag.rx_used);
    }
    return rc;
}

/* ---- cycle ---- */

/* The first failsafe condition that holds while active, or NONE. */
static node_cause failsafe_check(node_t *n, float t_s)
{
    if (!isfinite(t_s) || n->pending_cause != NODE_CAUSE_NONE) {
        return NODE_CAUSE_NON_FINITE;
    }
    if (n->app.mode == APP_MODE_FAULT) {
        if ((n->app.faults & APP_FAULT_NONFINITE) != 0u) {
            return NODE_CAUSE_NON_FINITE;
        }
        if ((n->app.faults & APP_FAULT_IMU_TIMEOUT) != 0u) {
            return NODE_CAUSE_SENSOR_TIMEOUT;
        }
        return NODE_CAUSE_INTERNAL;
    }
    node_health h;
    node_get_health(n, &h);
    if (!h.host_ok) {
        return NODE_CAUSE_HOST_HEARTBEAT_TIMEOUT;
    }
    if (!h.sensors_ok) {
        return NODE_CAUSE_SENSOR_TIMEOUT;
    }
    if (n->cfg.require_motors) {
        bool fault = n->motor_fault_seen != 0u;
        bool silent = false;
        for (int i = 0; i < 4; ++i) {
            fault = fault || n->motor_faults[i] != 0u;
            silent = silent ||
                     !fresh(n->have_motor[i], n->t_motor[i], t_s, n->cfg.motor_timeout_s);
        }
        if (fault) {
            return NODE_CAUSE_MOTOR_FAULT;
        }
        if (silent) {
            return NODE_CAUSE_MOTOR_SILENT;
        }
    }
    if (!ins_healthy(&n->app.ins)) {
        return NODE_CAUSE_INS_UNHEALTHY;
    }
    if ((n->app.faults & APP_FAULT_CTRL) != 0u) {
        return NODE_CAUSE_INTERNAL;
    }
    if (!all_finite(n->out.volts, 4)) {
        return NODE_CAUSE_NON_FINITE;
    }
    if ((n->mode == NODE_MODE_TRACKING || n->mode == NODE_MODE_HOLD) &&
        n->app.mode != APP_MODE_TRACKING) {
        return NODE_CAUSE_INTERNAL; /* the app stopped under us */
    }
    return NODE_CAUSE_NONE;
}

void node_cycle(node_t *n, float t_s)
{
    if (n == NULL) {
        return;
    }
    sat_inc(&n->diag.cycles);
    n->t_now = t_s;
    for (uint8_t i = n->txq_cycle_pos; i < n->txq_cycle_len; ++i) {
        sat_inc(&n->diag.tx_overflow); /* the port did not drain the previous cycle */
    }
    n->txq_cycle_len = 0u;
    n->txq_cycle_pos = 0u;

    const bool host_ok = fresh(n->have_host, n->t_host, t_s, n->cfg.host_timeout_s);
    if (n->host_was_ok && !host_ok) {
        rx_resync_all(n); /* the host may come back with new counters */
    }
    n->host_was_ok = host_ok;

    if (n->params_ok && isfinite(t_s)) {
        app_cycle(&n->app, t_s, &n->out);
    } else {
        memset(&n->out, 0, sizeof n->out);
    }
    if (is_active(n->mode)) {
        const node_cause c = failsafe_check(n, t_s);
        if (c != NODE_CAUSE_NONE) {
            enter_failsafe(n, c);
        }
    }
    n->pending_cause = NODE_CAUSE_NONE;
    n->motor_fault_seen = 0u;
    if (n->mode == NODE_MODE_DISARMED && n->app.mode == APP_MODE_FAULT) {
        app_restart(n); /* e.g. the sensors paused while disarmed: align again */
    }
    if (n->mode == NODE_MODE_TRACKING && n->track_end_s >= 0.0f &&
        t_s + NODE_TIME_EPS_S >= n->track_end_s) {
        if (hold_here(n) != NODE_OK) {
            enter_failsafe(n, NODE_CAUSE_INTERNAL);
        }
    }

    const bool drive = n->mode == NODE_MODE_TRACKING || n->mode == NODE_MODE_HOLD;
    const float zero[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    node_frame f;
    thruster_frame(n, drive, drive ? n->out.volts : zero, &f);
    queue_cycle(n, f.id, f.data, f.dlc);
    if (n->cfg.heartbeat_decim > 0u && n->cycle_index % n->cfg.heartbeat_decim == 0u) {
        queue_heartbeat(n);
    }
    if (n->cfg.telemetry_decim > 0u && n->cycle_index % n->cfg.telemetry_decim == 0u) {
        queue_telemetry(n);
    }
    ++n->cycle_index;
}

void node_cycle_tick(node_t *n, uint32_t tick)
{
    if (n == NULL) {
        return;
    }
    n->cycle_index = tick;
    node_cycle(n, (float)tick / n->cfg.rate_hz);
}

/* ---- queries ---- */

node_mode node_get_mode(const node_t *n)
{
    return n != NULL ? n->mode : NODE_MODE_DISARMED;
}

node_cause node_get_cause(const node_t *n)
{
    return n != NULL ? n->cause : NODE_CAUSE_NONE;
}

const node_diag *node_get_diag(const node_t *n)
{
    return n != NULL ? &n->diag : NULL;
}

void node_get_volts(const node_t *n, float volts[4])
{
    if (n == NULL || volts == NULL) {
        return;
    }
    const bool drive = n->mode == NODE_MODE_TRACKING || n->mode == NODE_MODE_HOLD;
    for (int i = 0; i < 4; ++i) {
        volts[i] = drive ? sat(n->out.volts[i], -LIM_VOLT, LIM_VOLT) : 0.0f;
    }
}
