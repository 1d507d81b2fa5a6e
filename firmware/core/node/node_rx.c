/* The node's receive path: frame checks (ID, DLC, E2E), sensor frames to the app, motor
 * status, and the dispatch of commands to node_modes.c and node_params.c (node.h). */
#include <math.h>
#include <string.h>

#include "node/node_internal.h"
#include "proto/can_codec.h"

/* Receivers of the consumed E2E messages. */
enum {
    RX_ARM = 0,
    RX_MS1, /* MotorStatus1..8: RX_MS1 + i */
    RX_MS8 = RX_MS1 + ROV_MAX_THRUSTERS - 1,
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
    RX_PSAVE,
    RX_PRESET,
    RX_INFO,
    RX_COUNT
};

typedef char node_rx_count_matches[(RX_COUNT == (int)NODE_N_RX) ? 1 : -1];

/* MotorStatus1..8 have consecutive IDs (one per driver, the DBC's order). */
typedef char node_motor_ids_consecutive[(ROV_CAN_MOTOR_STATUS8_FRAME_ID -
                                             ROV_CAN_MOTOR_STATUS1_FRAME_ID ==
                                         ROV_MAX_THRUSTERS - 1)
                                            ? 1
                                            : -1];

static int rx_index(uint32_t id)
{
    if (id >= ROV_CAN_MOTOR_STATUS1_FRAME_ID && id <= ROV_CAN_MOTOR_STATUS8_FRAME_ID) {
        return RX_MS1 + (int)(id - ROV_CAN_MOTOR_STATUS1_FRAME_ID);
    }
    switch (id) {
    case ROV_CAN_ARM_CMD_FRAME_ID: return RX_ARM;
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
    case ROV_CAN_PARAM_SAVE_FRAME_ID: return RX_PSAVE;
    case ROV_CAN_PARAM_RESET_FRAME_ID: return RX_PRESET;
    case ROV_CAN_BOARD_INFO_REQ_FRAME_ID: return RX_INFO;
    default: return -1;
    }
}

static bool is_command(int k)
{
    return k == RX_ARM || k == RX_MODE || k == RX_CSEL || k == RX_TRAJ || k == RX_PSET ||
           k == RX_PGET || k == RX_PSAVE || k == RX_PRESET || k == RX_INFO;
}

void node_rx_setup(node_t *n)
{
    for (size_t i = 0; i < can_codec_count(); ++i) {
        const can_codec_msg_info *m = can_codec_at(i);
        const int k = (m != NULL) ? rx_index(m->frame_id) : -1;
        if (k >= 0) {
            uint8_t delta = is_command(k) ? 1u : n->cfg.stream_max_delta;
            if (k == RX_HB && delta < NODE_HB_MAX_DELTA) {
                delta = NODE_HB_MAX_DELTA;
            }
            e2e_rx_init(&n->rx[k], m->data_id, m->dlc, delta);
        }
    }
}

void node_rx_resync_all(node_t *n)
{
    for (size_t k = 0; k < NODE_N_RX; ++k) {
        e2e_rx_resync(&n->rx[k]);
    }
}

static bool push_finite_or_fail(node_t *n, bool finite)
{
    if (finite) {
        return true;
    }
    node_sat_inc(&n->diag.nonfinite);
    if (node_mode_active(n->mode)) {
        n->pending_cause = ROV_CAN_CAUSE_NON_FINITE;
        node_enter_failsafe(n, ROV_CAN_CAUSE_NON_FINITE);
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
        node_sat_inc(&n->diag.rx_invalid);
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

/* Driver i+1's MotorStatus (E2E checked). Every driver is heard, also one the vehicle does not
 * have (node_arm_reason() reports it as extra); only the vehicle's can fail the vehicle. */
static int on_motor(node_t *n, int i, const uint8_t *d, uint8_t dlc, float t_s)
{
    /* MotorStatus1..8 share one layout (tests/python/test_protocol.py checks the DBC), so one
     * generated unpack serves all eight: one copy of the code in a nearly full flash. */
    struct rov_can_motor_status1_t m;
    (void)rov_can_motor_status1_unpack(&m, d, dlc);
    if (m.index != (uint8_t)(i + 1)) {
        node_sat_inc(&n->diag.rx_invalid); /* a driver claiming another's slot is not trusted */
        return NODE_OK;
    }
    n->t_motor[i] = t_s;
    n->have_motor[i] = true;
    n->motor_faults[i] = m.fault_flags;
    if (m.fault_flags != 0u && (uint32_t)i < node_thruster_count(n)) {
        n->motor_fault_seen = (uint8_t)(n->motor_fault_seen | (1u << i));
    }
    return NODE_OK;
}

/* Common receive checks. Returns NODE_OK with the receiver index in *k, NODE_IGNORED or a
 * negative NODE_E* code. */
static int rx_check(node_t *n, uint32_t id, const uint8_t *data, uint8_t dlc, int *k_out)
{
    node_sat_inc(&n->diag.rx_frames);
    /* A frame the node receives has its receiver (rx_index), which holds the DBC's DLC
     * (node_rx_setup: e2e_rx_init with the codec row's dlc), so only the other identifiers
     * need the codec table: the same verdicts and counters, without a table search for each
     * of the cycle's frames. */
    const int k = rx_index(id);
    uint8_t want_dlc;
    if (k >= 0) {
        want_dlc = n->rx[k].dlc;
    } else {
        const can_codec_msg_info *m = can_codec_lookup(id);
        if (m == NULL) {
            node_sat_inc(&n->diag.rx_unknown_id);
            node_sat_inc(&n->diag.rx_dropped);
            return NODE_EUNKNOWN;
        }
        want_dlc = m->dlc;
    }
    if (dlc != want_dlc) {
        node_sat_inc(&n->diag.rx_bad_dlc);
        node_sat_inc(&n->diag.rx_dropped);
        return NODE_EDLC;
    }
    if (k < 0) {
        node_sat_inc(&n->diag.rx_ignored);
        return NODE_IGNORED;
    }
    if (!e2e_accepted(e2e_check(&n->rx[k], data, dlc))) {
        node_sat_inc(&n->diag.rx_e2e_errors);
        node_sat_inc(&n->diag.rx_dropped);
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
    node_sat_inc(&n->diag.rx_used);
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
    if (k >= RX_MS1 && k <= RX_MS8) {
        rc = on_motor(n, k - RX_MS1, data, dlc, t_s);
        node_sat_inc(&n->diag.rx_used);
        return rc;
    }
    switch (k) {
    case RX_ARM: rc = node_on_arm(n, data, dlc); break;
    case RX_ACC: {
        struct rov_can_hil_imu_accel_t s;
        (void)rov_can_hil_imu_accel_unpack(&s, data, dlc);
        if (s.valid == 0u) {
            node_sat_inc(&n->diag.rx_invalid);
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
            node_sat_inc(&n->diag.rx_invalid);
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
            node_sat_inc(&n->diag.rx_invalid);
            break;
        }
        node_push_depth(n, rov_can_hil_depth_depth_decode(s.depth), t_s);
        break;
    }
    case RX_HEADING: {
        struct rov_can_hil_heading_t s;
        (void)rov_can_hil_heading_unpack(&s, data, dlc);
        if (s.valid == 0u) {
            node_sat_inc(&n->diag.rx_invalid);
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
    case RX_MODE: rc = node_on_mode(n, data, dlc); break;
    case RX_CSEL: rc = node_on_controller(n, data, dlc); break;
    case RX_TRAJ: rc = node_on_traj(n, data, dlc); break;
    case RX_PSET: rc = node_on_param_set(n, data, dlc); break;
    case RX_PGET: rc = node_on_param_get(n, data, dlc); break;
    case RX_PSAVE: rc = node_on_param_save(n); break;
    case RX_PRESET: rc = node_on_param_reset(n); break;
    case RX_INFO: node_queue_board_info(n); break;
    default: rc = NODE_EREFUSED; break;
    }
    if (rc == NODE_EREFUSED) {
        node_sat_inc(&n->diag.cmd_refused);
    } else {
        node_sat_inc(&n->diag.rx_used);
    }
    return rc;
}
