/* The board's CAN node through its public API: frames in (generated codec + E2E, like the
 * host), frames out (decoded with the generated codec). E2E drops and counters, arming,
 * failsafes with their cause codes and 0 V within one cycle, the parameter service, the
 * lockstep frame order. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "../store/flash_model.h"
#include "node/node.h"
#include "proto/can_codec.h"
#include "store/pstore_params.h"

#define G 9.81f
#define DT 0.005f

static node_t s_node;

/* ---- host side: one E2E sender per message ---- */

static e2e_tx s_tx[ROV_CAN_MESSAGE_COUNT];

static void host_reset(void)
{
    for (size_t i = 0; i < can_codec_count(); ++i) {
        e2e_tx_init(&s_tx[i], can_codec_at(i)->data_id);
    }
}

static e2e_tx *tx_for(uint32_t id)
{
    for (size_t i = 0; i < can_codec_count(); ++i) {
        if (can_codec_at(i)->frame_id == id) {
            return &s_tx[i];
        }
    }
    fail_msg("no message 0x%x", (unsigned)id);
    return NULL;
}

/* Protects the packed frame d and pushes it into the node; returns node_ingest's result. */
static int put(uint32_t id, uint8_t d[8], float t)
{
    const can_codec_msg_info *m = can_codec_lookup(id);
    assert_non_null(m);
    assert_true(e2e_protect(tx_for(id), d, m->dlc) >= 0);
    return node_ingest(&s_node, id, d, m->dlc, t);
}

static int send_heartbeat(float t)
{
    struct rov_can_host_heartbeat_t s = {0};
    s.host_state = 1u;
    uint8_t d[8] = {0};
    (void)rov_can_host_heartbeat_pack(d, &s, sizeof d);
    return put(ROV_CAN_HOST_HEARTBEAT_FRAME_ID, d, t);
}

static void send_imu(float t)
{
    uint8_t d[8] = {0};
    struct rov_can_hil_imu_accel_t a = {0};
    a.valid = 1u;
    a.acc_z = rov_can_hil_imu_accel_acc_z_encode(-G);
    (void)rov_can_hil_imu_accel_pack(d, &a, sizeof d);
    assert_int_equal(put(ROV_CAN_HIL_IMU_ACCEL_FRAME_ID, d, t), NODE_OK);
    struct rov_can_hil_imu_gyro_t g = {0};
    g.valid = 1u;
    memset(d, 0, sizeof d);
    (void)rov_can_hil_imu_gyro_pack(d, &g, sizeof d);
    assert_int_equal(put(ROV_CAN_HIL_IMU_GYRO_FRAME_ID, d, t), NODE_OK);
}

/* skip: 1 = no DVL, 2 = no heading */
static void send_aiding_but(float t, unsigned skip)
{
    uint8_t d[8] = {0};
    if ((skip & 1u) == 0u) {
        struct rov_can_hil_dvl_t v = {0};
        v.valid = 1u;
        (void)rov_can_hil_dvl_pack(d, &v, sizeof d);
        assert_int_equal(put(ROV_CAN_HIL_DVL_FRAME_ID, d, t), NODE_OK);
    }
    struct rov_can_hil_depth_t z = {0};
    z.valid = 1u;
    z.depth = rov_can_hil_depth_depth_encode(2.0f);
    memset(d, 0, sizeof d);
    (void)rov_can_hil_depth_pack(d, &z, sizeof d);
    assert_int_equal(put(ROV_CAN_HIL_DEPTH_FRAME_ID, d, t), NODE_OK);
    if ((skip & 2u) != 0u) {
        return;
    }
    struct rov_can_hil_heading_t h = {0};
    h.valid = 1u;
    h.heading = rov_can_hil_heading_heading_encode(0.3f);
    memset(d, 0, sizeof d);
    (void)rov_can_hil_heading_pack(d, &h, sizeof d);
    assert_int_equal(put(ROV_CAN_HIL_HEADING_FRAME_ID, d, t), NODE_OK);
}

static void send_aiding(float t) { send_aiding_but(t, 0u); }

/* MotorStatus of driver i+1 (0..7). MotorStatus1..8 share one layout (test_protocol.py checks
 * the DBC), so MotorStatus1's generated pack serves all, as in the node. */
static void send_motor(int i, uint8_t faults, float t)
{
    uint8_t d[8] = {0};
    struct rov_can_motor_status1_t s = {0};
    s.index = (uint8_t)(i + 1);
    s.fault_flags = faults;
    (void)rov_can_motor_status1_pack(d, &s, sizeof d);
    assert_int_equal(put((uint32_t)ROV_CAN_MOTOR_STATUS1_FRAME_ID + (uint32_t)i, d, t), NODE_OK);
}

static int send_arm(uint8_t request, bool corrupt, float t)
{
    struct rov_can_arm_cmd_t s = {0};
    s.arm_request = request;
    uint8_t d[8] = {0};
    (void)rov_can_arm_cmd_pack(d, &s, sizeof d);
    assert_true(e2e_protect(tx_for(ROV_CAN_ARM_CMD_FRAME_ID), d, ROV_CAN_ARM_CMD_LENGTH) >= 0);
    if (corrupt) {
        d[0] ^= 0x01u;
    }
    return node_ingest(&s_node, ROV_CAN_ARM_CMD_FRAME_ID, d, ROV_CAN_ARM_CMD_LENGTH, t);
}

static int send_mode(uint8_t mode, float t)
{
    struct rov_can_mode_cmd_t s = {0};
    s.requested_mode = mode;
    uint8_t d[8] = {0};
    (void)rov_can_mode_cmd_pack(d, &s, sizeof d);
    return put(ROV_CAN_MODE_CMD_FRAME_ID, d, t);
}

static void param_get_frame(uint8_t table, uint8_t index, uint8_t d[8])
{
    struct rov_can_param_get_t s = {0};
    s.table = table;
    s.index = index;
    memset(d, 0, 8);
    (void)rov_can_param_get_pack(d, &s, 8);
}

static int send_param_set(uint8_t table, uint8_t index, float value, float t)
{
    struct rov_can_param_set_t s = {0};
    s.table = table;
    s.index = index;
    s.value = value;
    uint8_t d[8] = {0};
    (void)rov_can_param_set_pack(d, &s, sizeof d);
    return put(ROV_CAN_PARAM_SET_FRAME_ID, d, t);
}

/* ---- board side: what came out of the last cycle ---- */

typedef struct {
    bool have_cmd;
    struct rov_can_thruster_cmd_t cmd;
    bool have_cmd2;
    struct rov_can_thruster_cmd2_t cmd2;
    uint8_t cmd2_raw[8];
    bool have_est;
    struct rov_can_est_innov_t est;
    uint8_t est_raw[8];
    bool have_refused;
    struct rov_can_arm_refused_t refused;
    bool have_hb;
    struct rov_can_board_heartbeat_t hb;
    int n_param;
    struct rov_can_param_value_t param[8];
    uint32_t ids[32];
    int n;
} outputs;

static void drain(outputs *o)
{
    memset(o, 0, sizeof *o);
    node_frame f;
    while (node_drain(&s_node, &f)) {
        if (o->n < 32) {
            o->ids[o->n++] = f.id;
        }
        if (f.id == ROV_CAN_THRUSTER_CMD_FRAME_ID) {
            o->have_cmd = true;
            assert_int_equal(rov_can_thruster_cmd_unpack(&o->cmd, f.data, f.dlc), 0);
        } else if (f.id == ROV_CAN_THRUSTER_CMD2_FRAME_ID) {
            o->have_cmd2 = true;
            memcpy(o->cmd2_raw, f.data, sizeof o->cmd2_raw);
            assert_int_equal(rov_can_thruster_cmd2_unpack(&o->cmd2, f.data, f.dlc), 0);
        } else if (f.id == ROV_CAN_EST_INNOV_FRAME_ID) {
            o->have_est = true;
            memcpy(o->est_raw, f.data, sizeof o->est_raw);
            assert_int_equal(rov_can_est_innov_unpack(&o->est, f.data, f.dlc), 0);
        } else if (f.id == ROV_CAN_ARM_REFUSED_FRAME_ID) {
            o->have_refused = true;
            assert_int_equal(f.dlc, ROV_CAN_ARM_REFUSED_LENGTH);
            assert_int_equal(rov_can_arm_refused_unpack(&o->refused, f.data, f.dlc), 0);
        } else if (f.id == ROV_CAN_BOARD_HEARTBEAT_FRAME_ID) {
            o->have_hb = true;
            assert_int_equal(rov_can_board_heartbeat_unpack(&o->hb, f.data, f.dlc), 0);
        } else if (f.id == ROV_CAN_PARAM_VALUE_FRAME_ID && o->n_param < 8) {
            assert_int_equal(rov_can_param_value_unpack(&o->param[o->n_param++], f.data, f.dlc),
                             0);
        }
    }
}

static bool zero_volts(const outputs *o)
{
    return o->have_cmd && o->cmd.enable == 0u && o->cmd.t1_voltage == 0 &&
           o->cmd.t2_voltage == 0 && o->cmd.t3_voltage == 0 && o->cmd.t4_voltage == 0;
}

/* ---- a simulated bus around the node ---- */

#define W_HOST 1u
#define W_IMU 2u
#define W_AIDING 4u
#define W_MOTORS 8u
#define W_ALL (W_HOST | W_IMU | W_AIDING | W_MOTORS)

typedef struct {
    float t;
    uint32_t k;
} world;

/* Motor drivers on the simulated bus: 1..s_drivers (0: the vehicle's count). */
static int s_drivers;

static void step(world *w, unsigned what, outputs *o)
{
    if ((what & W_HOST) != 0u) {
        assert_true(send_heartbeat(w->t) >= 0);
    }
    if ((what & W_IMU) != 0u) {
        send_imu(w->t);
    }
    if ((what & W_AIDING) != 0u) {
        send_aiding(w->t);
    }
    if ((what & W_MOTORS) != 0u) {
        const int drivers = s_drivers > 0 ? s_drivers : (int)node_thruster_count(&s_node);
        for (int i = 0; i < drivers; ++i) {
            send_motor(i, 0u, w->t);
        }
    }
    node_cycle(&s_node, w->t);
    drain(o);
    assert_true(o->have_cmd);
    w->t = (float)(++w->k) * DT;
}

/* The node on p (the test's settings applied), identity frames drained. */
static void node_setup_params(app_params *p);

static void node_setup(void)
{
    app_params p;
    app_params_default(&p);
    node_setup_params(&p);
}

static void node_setup_params(app_params *p)
{
    s_drivers = 0;
    assert_int_equal(app_param_set(p, "app.align_s", 0.1f), PARAM_OK);
    assert_int_equal(app_param_set(p, "ins.align_samples", 20.0f), PARAM_OK);
    /* The simulated bus sends exact, constant samples (ideal sensors): the INS's frozen-output
     * detectors rely on sensor noise and are off for it (docs/nav.md section 10). */
    static const char *const freeze[] = {"ins.fdi.dvl.freeze_n", "ins.fdi.depth.freeze_n",
                                         "ins.fdi.heading.freeze_n", "ins.fdi.imu.freeze_n"};
    for (size_t i = 0; i < sizeof freeze / sizeof freeze[0]; ++i) {
        assert_int_equal(app_param_set(p, freeze[i], 0.0f), PARAM_OK);
    }
    assert_int_equal(node_init(&s_node, p, CTRL_HSMC, NULL), NODE_OK);
    host_reset();
    /* The identity frames every boot sends first (test_node_board_info_*). */
    node_frame f;
    static const uint32_t boot[] = {ROV_CAN_BOARD_INFO_VERSION_FRAME_ID,
                                    ROV_CAN_BOARD_INFO_HASHES_FRAME_ID,
                                    ROV_CAN_BOARD_INFO_NAME_FRAME_ID};
    for (size_t i = 0; i < sizeof boot / sizeof boot[0]; ++i) {
        assert_true(node_drain(&s_node, &f));
        assert_int_equal(f.id, boot[i]);
    }
}

/* Healthy bus until the node is ready to arm (asserts 0 V all along). */
static void until_ready(world *w)
{
    outputs o;
    for (int i = 0; i < 200 && !node_arm_ready(&s_node); ++i) {
        step(w, W_ALL, &o);
        assert_true(zero_volts(&o));
    }
    assert_true(node_arm_ready(&s_node));
}

static void arm_and_hold(world *w)
{
    until_ready(w);
    assert_int_equal(send_arm(ROV_CAN_ARM_CMD_ARM_REQUEST_ARM_CHOICE, false, w->t), NODE_OK);
    assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_ARMED);
    assert_int_equal(send_mode(ROV_CAN_MODE_CMD_REQUESTED_MODE_HOLD_CHOICE, w->t), NODE_OK);
    assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_HOLD);
    outputs o;
    step(w, W_ALL, &o);
    assert_int_equal(o.cmd.enable, 1);
}

/* Runs with `what` until the node leaves HOLD; the first cycle in FAILSAFE must output 0 V.
 * Returns the number of cycles it took. */
static int until_failsafe(world *w, unsigned what)
{
    outputs o;
    for (int i = 1; i <= 100; ++i) {
        step(w, what, &o);
        if (node_get_mode(&s_node) != ROV_CAN_MODE_HOLD) {
            assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_FAILSAFE);
            assert_true(zero_volts(&o));
            return i;
        }
        assert_int_equal(o.cmd.enable, 1);
    }
    fail_msg("no failsafe");
    return -1;
}

/* ---- tests ---- */

static void test_node_drops_repeated_skipped_and_corrupted_commands(void **state)
{
    (void)state;
    node_setup();
    outputs o;
    uint8_t d[8];
    e2e_tx *tx = tx_for(ROV_CAN_PARAM_GET_FRAME_ID);
    const uint8_t dlc = ROV_CAN_PARAM_GET_LENGTH;

    param_get_frame(0u, 0u, d);
    assert_true(e2e_protect(tx, d, dlc) >= 0);
    assert_int_equal(node_ingest(&s_node, ROV_CAN_PARAM_GET_FRAME_ID, d, dlc, 0.0f), NODE_OK);
    /* the same frame again: repeated */
    assert_int_equal(node_ingest(&s_node, ROV_CAN_PARAM_GET_FRAME_ID, d, dlc, 0.0f), NODE_EE2E);
    /* one frame skipped (lost): commands accept a step of 1 only */
    param_get_frame(0u, 1u, d);
    assert_true(e2e_protect(tx, d, dlc) >= 0);
    param_get_frame(0u, 1u, d);
    assert_true(e2e_protect(tx, d, dlc) >= 0);
    assert_int_equal(node_ingest(&s_node, ROV_CAN_PARAM_GET_FRAME_ID, d, dlc, 0.0f), NODE_EE2E);
    /* the receiver resynchronised: the next consecutive frame is accepted */
    param_get_frame(0u, 2u, d);
    assert_true(e2e_protect(tx, d, dlc) >= 0);
    assert_int_equal(node_ingest(&s_node, ROV_CAN_PARAM_GET_FRAME_ID, d, dlc, 0.0f), NODE_OK);
    /* a corrupted payload bit */
    param_get_frame(0u, 3u, d);
    assert_true(e2e_protect(tx, d, dlc) >= 0);
    d[2] ^= 0x04u;
    assert_int_equal(node_ingest(&s_node, ROV_CAN_PARAM_GET_FRAME_ID, d, dlc, 0.0f), NODE_EE2E);
    /* wrong DLC, unknown ID, and the board's own telemetry ID (ignored, not dropped) */
    assert_int_equal(node_ingest(&s_node, ROV_CAN_PARAM_GET_FRAME_ID, d, 4u, 0.0f), NODE_EDLC);
    assert_int_equal(node_ingest(&s_node, 0x7FFu, d, 8u, 0.0f), NODE_EUNKNOWN);
    assert_int_equal(node_ingest(&s_node, ROV_CAN_NAV_POSITION_FRAME_ID, d, 8u, 0.0f),
                     NODE_IGNORED);

    const node_diag *dg = node_get_diag(&s_node);
    assert_int_equal(dg->rx_e2e_errors, 3);
    assert_int_equal(dg->rx_bad_dlc, 1);
    assert_int_equal(dg->rx_unknown_id, 1);
    assert_int_equal(dg->rx_dropped, 5);
    assert_int_equal(dg->rx_ignored, 1);
    assert_int_equal(node_e2e_errors(&s_node), 3);

    /* exactly the two accepted requests were answered, and the heartbeat reports the counts */
    node_cycle(&s_node, 0.0f);
    drain(&o);
    assert_int_equal(o.n_param, 2);
    assert_int_equal(o.param[0].index, 0);
    assert_int_equal(o.param[1].index, 2);
    assert_true(o.have_hb);
    assert_int_equal(o.hb.e2e_errors, 3);
    assert_int_equal(o.hb.dropped_frames, 5);
}

static void test_node_streams_accept_one_lost_frame(void **state)
{
    (void)state;
    node_setup();
    world w = {0.0f, 0u};
    outputs o;
    step(&w, W_HOST, &o);
    (void)e2e_protect(tx_for(ROV_CAN_HOST_HEARTBEAT_FRAME_ID), (uint8_t[8]){0}, 6u); /* lost */
    assert_int_equal(send_heartbeat(w.t), NODE_OK);
    assert_int_equal(node_get_diag(&s_node)->rx_e2e_errors, 0);
}

static void test_node_thrusters_stay_zero_without_a_valid_arm(void **state)
{
    (void)state;
    node_setup();
    world w = {0.0f, 0u};
    outputs o;
    until_ready(&w);
    for (int i = 0; i < 100; ++i) {
        step(&w, W_ALL, &o);
        assert_true(zero_volts(&o));
        assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_DISARMED);
    }
    /* a mode request without arming is refused */
    assert_int_equal(send_mode(ROV_CAN_MODE_CMD_REQUESTED_MODE_TRACKING_CHOICE, w.t),
                     NODE_EREFUSED);
    /* an ARM with a bad CRC is dropped */
    assert_int_equal(send_arm(ROV_CAN_ARM_CMD_ARM_REQUEST_ARM_CHOICE, true, w.t), NODE_EE2E);
    for (int i = 0; i < 50; ++i) {
        step(&w, W_ALL, &o);
        assert_true(zero_volts(&o));
        assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_DISARMED);
    }
    /* a valid ARM: ARMED still holds 0 V (Enable = 0) until a mode request */
    assert_int_equal(send_arm(ROV_CAN_ARM_CMD_ARM_REQUEST_ARM_CHOICE, false, w.t), NODE_OK);
    step(&w, W_ALL, &o);
    assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_ARMED);
    assert_true(zero_volts(&o));
    assert_int_equal(send_mode(ROV_CAN_MODE_CMD_REQUESTED_MODE_TRACKING_CHOICE, w.t), NODE_OK);
    step(&w, W_ALL, &o);
    assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_TRACKING);
    assert_int_equal(o.cmd.enable, 1);
    assert_int_equal(o.hb.mode, 0); /* not a heartbeat cycle: hb zeroed */
    /* back to ARMED, then DISARMED: 0 V again */
    assert_int_equal(send_mode(ROV_CAN_MODE_CMD_REQUESTED_MODE_ARMED_CHOICE, w.t), NODE_OK);
    step(&w, W_ALL, &o);
    assert_true(zero_volts(&o));
    assert_int_equal(send_arm(ROV_CAN_ARM_CMD_ARM_REQUEST_DISARM_CHOICE, false, w.t), NODE_OK);
    step(&w, W_ALL, &o);
    assert_true(zero_volts(&o));
    assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_DISARMED);
}

static void test_node_arm_refused_when_not_healthy(void **state)
{
    (void)state;
    node_setup();
    world w = {0.0f, 0u};
    outputs o;
    /* no motor drivers on the bus: never ready */
    for (int i = 0; i < 100; ++i) {
        step(&w, W_HOST | W_IMU | W_AIDING, &o);
    }
    node_health h;
    node_get_health(&s_node, &h);
    assert_true(h.nav_ready && h.sensors_ok && h.host_ok && h.params_ok);
    assert_false(h.motors_ok);
    assert_int_equal(send_arm(ROV_CAN_ARM_CMD_ARM_REQUEST_ARM_CHOICE, false, w.t), NODE_EREFUSED);
    assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_DISARMED);
    assert_int_equal(node_get_diag(&s_node)->cmd_refused, 1);
}

static void test_node_param_write_refused_while_armed(void **state)
{
    (void)state;
    node_setup();
    world w = {0.0f, 0u};
    outputs o;
    until_ready(&w);
    assert_int_equal(send_arm(ROV_CAN_ARM_CMD_ARM_REQUEST_ARM_CHOICE, false, w.t), NODE_OK);
    assert_int_equal(send_param_set(ROV_CAN_TABLE_HSMC, 0u, 321.0f, w.t), NODE_OK);
    step(&w, W_ALL, &o);
    assert_int_equal(o.n_param, 1);
    assert_int_equal(o.param[0].status, ROV_CAN_STATUS_REFUSED_ARMED);
    assert_float_equal(o.param[0].value, 500.0f, 0.0f);
    float v = 0.0f;
    assert_int_equal(node_param_info(&s_node, ROV_CAN_TABLE_HSMC, 0u, NULL, NULL, &v, NULL, NULL),
                     ROV_CAN_STATUS_OK);
    assert_float_equal(v, 500.0f, 0.0f);
    assert_float_equal(s_node.app.p.ctrl.hsmc_kd[0], 500.0f, 0.0f);
}

static void test_node_param_read_write_by_table_and_index(void **state)
{
    (void)state;
    node_setup();
    world w = {0.0f, 0u};
    outputs o;
    uint8_t d[8];
    /* read HSMC 0 = hsmc.kd.x over CAN */
    param_get_frame(ROV_CAN_TABLE_HSMC, 0u, d);
    assert_int_equal(put(ROV_CAN_PARAM_GET_FRAME_ID, d, 0.0f), NODE_OK);
    assert_int_equal(send_param_set(ROV_CAN_TABLE_HSMC, 0u, 321.0f, 0.0f), NODE_OK);
    assert_int_equal(send_param_set(ROV_CAN_TABLE_HSMC, 0u, -1.0f, 0.0f), NODE_OK);
    assert_int_equal(send_param_set(ROV_CAN_TABLE_HSMC, 200u, 1.0f, 0.0f), NODE_OK);
    assert_int_equal(send_param_set(9u, 0u, 1.0f, 0.0f), NODE_OK);
    assert_int_equal(send_param_set(ROV_CAN_TABLE_HSMC, 0u, NAN, 0.0f), NODE_OK);
    step(&w, W_ALL, &o);
    assert_int_equal(o.n_param, 6);
    assert_int_equal(o.param[0].status, ROV_CAN_STATUS_OK);
    assert_float_equal(o.param[0].value, 500.0f, 0.0f);
    assert_int_equal(o.param[1].status, ROV_CAN_STATUS_OK);
    assert_float_equal(o.param[1].value, 321.0f, 0.0f);
    assert_int_equal(o.param[2].status, ROV_CAN_STATUS_OUT_OF_RANGE);
    assert_float_equal(o.param[2].value, 321.0f, 0.0f);
    assert_int_equal(o.param[3].status, ROV_CAN_STATUS_NOT_FOUND);
    assert_int_equal(o.param[4].status, ROV_CAN_STATUS_BAD_TABLE);
    assert_int_equal(o.param[5].status, ROV_CAN_STATUS_OUT_OF_RANGE);
    /* the running app uses the new gain */
    assert_float_equal(s_node.app.p.ctrl.hsmc_kd[0], 321.0f, 0.0f);
    /* replies follow the cycle's frames */
    assert_int_equal(o.ids[0], ROV_CAN_THRUSTER_CMD_FRAME_ID);
    assert_int_equal(o.ids[o.n - 1], ROV_CAN_PARAM_VALUE_FRAME_ID);

    /* every app parameter has exactly one (table, index), and the lookup is its inverse */
    size_t listed = 0;
    for (uint32_t t = 0; t < ROV_CAN_TABLE_COUNT; ++t) {
        for (uint32_t i = 0; i < 256u; ++i) {
            const char *name = NULL;
            if (node_param_info(&s_node, t, i, &name, NULL, NULL, NULL, NULL) !=
                ROV_CAN_STATUS_OK) {
                break;
            }
            uint8_t tt = 0xFF, ii = 0xFF;
            assert_int_equal(node_param_lookup(&s_node, name, &tt, &ii), NODE_OK);
            assert_int_equal(tt, t);
            assert_int_equal(ii, i);
            assert_true(strncmp(name, node_table_prefix(t), strlen(node_table_prefix(t))) == 0);
            ++listed;
        }
    }
    assert_int_equal(listed, app_param_count());
    uint8_t tt = 0, ii = 0;
    assert_int_equal(node_param_lookup(&s_node, "hsmc.kd.x", &tt, &ii), NODE_OK);
    assert_int_equal(tt, ROV_CAN_TABLE_HSMC);
    assert_int_equal(ii, 0);
    assert_int_equal(node_param_lookup(&s_node, "no.such", &tt, &ii), NODE_EUNKNOWN);
    /* a value outside the parameter's range is refused; the reply carries the value kept */
    assert_int_equal(node_param_lookup(&s_node, "app.align_s", &tt, &ii), NODE_OK);
    float cur = 0.0f;
    assert_int_equal(node_param_info(&s_node, tt, ii, NULL, NULL, &cur, NULL, NULL),
                     ROV_CAN_STATUS_OK);
    float now = -1.0f;
    assert_int_equal(node_param_write(&s_node, tt, ii, 100.0f, &now),
                     ROV_CAN_STATUS_OUT_OF_RANGE);
    assert_float_equal(now, cur, 0.0f);
    /* an INS parameter restarts the alignment, and the node gets ready again */
    assert_int_equal(node_param_lookup(&s_node, "ins.dvl_sigma_mps", &tt, &ii), NODE_OK);
    assert_int_equal(node_param_write(&s_node, tt, ii, 0.03f, &now), ROV_CAN_STATUS_OK);
    assert_float_equal(s_node.app.p.ins.dvl_sigma_mps, 0.03f, 0.0f);
    until_ready(&w);
}

static void test_node_failsafe_host_heartbeat_timeout(void **state)
{
    (void)state;
    node_setup();
    world w = {0.0f, 0u};
    arm_and_hold(&w);
    const float t_last = w.t - DT;
    const int n = until_failsafe(&w, W_IMU | W_AIDING | W_MOTORS);
    assert_int_equal(node_get_cause(&s_node), ROV_CAN_CAUSE_HOST_HEARTBEAT_TIMEOUT);
    /* 200 ms without a heartbeat is the limit: the first cycle beyond it */
    const float t_fs = t_last + (float)n * DT;
    assert_true(t_fs - t_last > 0.2f);
    assert_true(t_fs - t_last <= 0.2f + DT + 1e-4f);

    /* latched: a healthy bus again does not leave FAILSAFE, ARM is refused */
    outputs o;
    for (int i = 0; i < 20; ++i) {
        step(&w, W_ALL, &o);
        assert_true(zero_volts(&o));
    }
    assert_int_equal(send_arm(ROV_CAN_ARM_CMD_ARM_REQUEST_ARM_CHOICE, false, w.t), NODE_EREFUSED);
    assert_int_equal(send_mode(ROV_CAN_MODE_CMD_REQUESTED_MODE_HOLD_CHOICE, w.t), NODE_EREFUSED);
    assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_FAILSAFE);
    /* DISARM then ARM leaves it; the cause is reported until the re-arm */
    assert_int_equal(send_arm(ROV_CAN_ARM_CMD_ARM_REQUEST_DISARM_CHOICE, false, w.t), NODE_OK);
    assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_DISARMED);
    assert_int_equal(node_get_cause(&s_node), ROV_CAN_CAUSE_HOST_HEARTBEAT_TIMEOUT);
    until_ready(&w);
    assert_int_equal(send_arm(ROV_CAN_ARM_CMD_ARM_REQUEST_ARM_CHOICE, false, w.t), NODE_OK);
    assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_ARMED);
    assert_int_equal(node_get_cause(&s_node), ROV_CAN_CAUSE_NONE);
}

/* The host heartbeat at its DBC rate (every 10 cycles = 50 ms) with every other one lost or
 * corrupted (CRC wrong: rejected) for 10 s: HOLD throughout, the losses counted. */
static void test_node_one_lost_or_corrupted_heartbeat_never_trips(void **state)
{
    (void)state;
    node_setup();
    world w = {0.0f, 0u};
    arm_and_hold(&w);
    outputs o;
    int lost = 0;
    for (int i = 0; i < 2000; ++i) {
        if (i % 10 == 0) {
            const int k = i / 10;
            if (k % 4 == 1) {
                (void)e2e_protect(tx_for(ROV_CAN_HOST_HEARTBEAT_FRAME_ID), (uint8_t[8]){0}, 6u);
                ++lost; /* never sent */
            } else if (k % 4 == 3) {
                uint8_t d[8] = {0};
                struct rov_can_host_heartbeat_t hb = {0};
                hb.host_state = 1u;
                (void)rov_can_host_heartbeat_pack(d, &hb, sizeof d);
                assert_true(e2e_protect(tx_for(ROV_CAN_HOST_HEARTBEAT_FRAME_ID), d, 6u) >= 0);
                d[3] ^= 0x10u; /* a bit error on the bus: the CRC fails */
                assert_true(node_ingest(&s_node, ROV_CAN_HOST_HEARTBEAT_FRAME_ID, d, 6u, w.t) < 0);
            } else {
                assert_true(send_heartbeat(w.t) >= 0);
            }
        }
        step(&w, W_IMU | W_AIDING | W_MOTORS, &o);
        assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_HOLD);
        assert_int_equal(o.cmd.enable, 1);
    }
    assert_int_equal(lost, 50);
    assert_true(node_get_diag(&s_node)->rx_e2e_errors >= 50);
}

/* Three heartbeats in a row lost (a 200 ms gap: the counter jumps by 4, still accepted) pass;
 * silence after that trips within 300 ms of the last heartbeat. */
static void test_node_heartbeat_silence_trips_within_300_ms(void **state)
{
    (void)state;
    node_setup();
    world w = {0.0f, 0u};
    arm_and_hold(&w);
    outputs o;
    for (int i = 0; i < 40; ++i) {
        if (i == 0 || i == 39) {
            assert_true(send_heartbeat(w.t) >= 0); /* the three between them lost */
        }
        step(&w, W_IMU | W_AIDING | W_MOTORS, &o);
        assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_HOLD);
    }
    assert_int_equal(node_get_diag(&s_node)->rx_e2e_errors, 0);
    const int n = until_failsafe(&w, W_IMU | W_AIDING | W_MOTORS);
    assert_int_equal(node_get_cause(&s_node), ROV_CAN_CAUSE_HOST_HEARTBEAT_TIMEOUT);
    assert_true((float)n * DT > 0.2f - DT);
    assert_true((float)n * DT <= 0.3f);
}

static void test_node_failsafe_sensor_timeout(void **state)
{
    (void)state;
    node_setup();
    world w = {0.0f, 0u};
    arm_and_hold(&w);
    (void)until_failsafe(&w, W_HOST | W_MOTORS);
    assert_int_equal(node_get_cause(&s_node), ROV_CAN_CAUSE_SENSOR_TIMEOUT);
    /* the heartbeat reports it */
    outputs o;
    do {
        step(&w, W_HOST | W_MOTORS, &o);
    } while (!o.have_hb);
    assert_int_equal(o.hb.mode, ROV_CAN_MODE_FAILSAFE);
    assert_int_equal(o.hb.cause, ROV_CAN_CAUSE_SENSOR_TIMEOUT);
    assert_int_equal(o.hb.sensors_ok, 0);
}

static void test_node_failsafe_nan_sensor_sample(void **state)
{
    (void)state;
    node_setup();
    world w = {0.0f, 0u};
    arm_and_hold(&w);
    node_push_depth(&s_node, NAN, w.t);
    outputs o;
    step(&w, W_ALL, &o);
    assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_FAILSAFE);
    assert_int_equal(node_get_cause(&s_node), ROV_CAN_CAUSE_NON_FINITE);
    assert_true(zero_volts(&o));
    assert_int_equal(node_get_diag(&s_node)->nonfinite, 1);

    /* the same while disarmed is counted and dropped, no failsafe */
    node_setup();
    w.t = 0.0f;
    w.k = 0u;
    const float bad[3] = {0.0f, INFINITY, 0.0f};
    const float acc[3] = {0.0f, 0.0f, -G};
    node_push_imu(&s_node, bad, acc, 0.0f);
    step(&w, W_ALL, &o);
    assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_DISARMED);
    assert_int_equal(node_get_diag(&s_node)->nonfinite, 1);
}

static void test_node_failsafe_motor_fault(void **state)
{
    (void)state;
    node_setup();
    world w = {0.0f, 0u};
    arm_and_hold(&w);
    send_motor(1, 0x01u, w.t); /* driver 2: overcurrent */
    outputs o;
    step(&w, W_HOST | W_IMU | W_AIDING, &o);
    assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_FAILSAFE);
    assert_int_equal(node_get_cause(&s_node), ROV_CAN_CAUSE_MOTOR_FAULT);
    assert_true(zero_volts(&o));
}

static void test_node_failsafe_motor_silent(void **state)
{
    (void)state;
    node_setup();
    world w = {0.0f, 0u};
    arm_and_hold(&w);
    outputs o;
    for (int i = 1; i <= 100; ++i) {
        step(&w, W_HOST | W_IMU | W_AIDING, &o);
        for (int m = 0; m < 4; ++m) {
            if (m != 2) {
                send_motor(m, 0u, w.t); /* driver 3 went silent */
            }
        }
        if (node_get_mode(&s_node) != ROV_CAN_MODE_HOLD) {
            break;
        }
    }
    assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_FAILSAFE);
    assert_int_equal(node_get_cause(&s_node), ROV_CAN_CAUSE_MOTOR_SILENT);
    assert_true(zero_volts(&o));
}

static void set_param(const char *name, float v)
{
    float now = 0.0f;
    uint8_t t = 0, i = 0;
    assert_int_equal(node_param_lookup(&s_node, name, &t, &i), NODE_OK);
    assert_int_equal(node_param_write(&s_node, t, i, v, &now), ROV_CAN_STATUS_OK);
}

/* Depth lost (timed out here; isolated works the same) -> FAILSAFE DEPTH_LOST, 0 V. */
static void test_node_failsafe_depth_lost(void **state)
{
    (void)state;
    node_setup();
    set_param("ins.depth_timeout_s", 0.05f);
    world w = {0.0f, 0u};
    arm_and_hold(&w);
    (void)until_failsafe(&w, W_HOST | W_IMU | W_MOTORS); /* no DVL, depth, heading */
    assert_int_equal(node_get_cause(&s_node), ROV_CAN_CAUSE_DEPTH_LOST);
}

/* DVL or heading lost -> the degraded HOLD: still driving (Enable 1), the reference frozen at
 * the pose of the transition (a HOLD: no motion, the trajectory clock stopped), the horizontal
 * position still held (braking) until app.brake_s after the dead reckoning began (the DVL's
 * last sample when it timed out; the transition when the heading did), then no surge/sway force;
 * the cause in BoardHeartbeat with Mode HOLD, TRACKING refused; ModeCmd ARMED leaves it
 * without a failsafe. */
static void test_node_dvl_or_heading_lost_degrades_to_hold(void **state)
{
    (void)state;
    const char *timeouts[2] = {"ins.dvl_timeout_s", "ins.heading_timeout_s"};
    const node_cause causes[2] = {ROV_CAN_CAUSE_DVL_LOST, ROV_CAN_CAUSE_HEADING_LOST};
    const float brake_s = 0.2f;
    for (unsigned k = 0; k < 2u; ++k) {
        node_setup();
        set_param(timeouts[k], 0.05f);
        set_param("app.brake_s", brake_s);
        world w = {0.0f, 0u};
        arm_and_hold(&w);
        float t_dvl = w.t - DT; /* the last DVL sample (arm_and_hold's last step) */
        outputs o;
        bool hb_seen = false;
        float t_deg = -1.0f, t0 = -1.0f;
        traj_ref held;
        memset(&held, 0, sizeof held);
        int braking = 0, zeroed = 0;
        for (int i = 0; i < 100; ++i) {
            if ((w.k % 20u) == 0u) {
                send_aiding_but(w.t, 1u << k);
                t_dvl = (k == 1u) ? w.t : t_dvl;
            }
            const float t = w.t;
            step(&w, W_HOST | W_IMU | W_MOTORS, &o);
            assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_HOLD);
            assert_int_equal(o.cmd.enable, 1);
            if (t_deg < 0.0f && node_get_diag(&s_node)->degradations == 1u) {
                t_deg = t; /* this cycle's degrade started the new hold: its reference */
                t0 = t_dvl; /* DVL at 10 Hz here: its last sample is up to 0.1 s old */
                held = s_node.out.ref;
                continue;
            }
            if (t_deg < 0.0f) {
                assert_false(app_horizontal_zeroed(&s_node.app, t));
                continue;
            }
            const traj_ref *r = &s_node.out.ref;
            for (int j = 0; j < 6; ++j) { /* frozen: the held pose, at rest */
                assert_float_equal(r->eta[j], held.eta[j], 1e-6f);
                assert_float_equal(r->eta_dot[j], 0.0f, 0.0f);
            }
            if (t - t0 < brake_s - 1e-4f) {
                assert_false(app_horizontal_zeroed(&s_node.app, t));
                ++braking;
            } else if (t - t0 > brake_s + 1e-4f) {
                assert_true(app_horizontal_zeroed(&s_node.app, t));
                assert_float_equal(s_node.out.ctrl.tau[0], 0.0f, 0.0f);
                assert_float_equal(s_node.out.ctrl.tau[1], 0.0f, 0.0f);
                ++zeroed;
            }
            if (i > 30 && o.have_hb) {
                hb_seen = true;
                assert_int_equal(o.hb.mode, ROV_CAN_MODE_HOLD);
                assert_int_equal(o.hb.cause, causes[k]);
            }
        }
        assert_true(t_deg > 0.0f);
        /* 40 cycles of 5 ms from the last DVL sample: after the DVL's 50 ms time-out 28 are
         * left, after the heading's the DVL sample was up to 20 cycles before */
        assert_true(braking >= 20 && zeroed >= 10);
        assert_true(hb_seen);
        assert_int_equal(node_get_cause(&s_node), causes[k]);
        assert_int_equal(node_get_diag(&s_node)->degradations, 1);
        assert_true(s_node.app.horiz_off);
        assert_int_equal(send_mode(ROV_CAN_MODE_CMD_REQUESTED_MODE_TRACKING_CHOICE, w.t),
                         NODE_EREFUSED);
        /* HOLD again: a new hold here, without a new braking phase (the dead reckoning is no
         * younger than it was) */
        assert_int_equal(send_mode(ROV_CAN_MODE_CMD_REQUESTED_MODE_HOLD_CHOICE, w.t), NODE_OK);
        assert_true(app_horizontal_zeroed(&s_node.app, w.t));
        assert_int_equal(send_mode(ROV_CAN_MODE_CMD_REQUESTED_MODE_ARMED_CHOICE, w.t), NODE_OK);
        for (int i = 0; i < 40; ++i) {
            step(&w, W_HOST | W_IMU | W_MOTORS, &o);
            assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_ARMED);
            assert_true(zero_volts(&o));
        }
        assert_false(s_node.app.horiz_off);
    }
}

static void test_node_lockstep_frame_order(void **state)
{
    (void)state;
    node_setup();
    outputs o;
    for (uint32_t tick = 0; tick < 41u; ++tick) {
        node_cycle_tick(&s_node, tick);
        drain(&o);
        int k = 0;
        assert_int_equal(o.ids[k++], ROV_CAN_THRUSTER_CMD_FRAME_ID);
        if (tick % 20u == 0u) {
            assert_int_equal(o.ids[k++], ROV_CAN_BOARD_HEARTBEAT_FRAME_ID);
        }
        if (tick % 4u == 0u) {
            assert_int_equal(o.ids[k++], ROV_CAN_NAV_POSITION_FRAME_ID);
            assert_int_equal(o.ids[k++], ROV_CAN_NAV_ATTITUDE_FRAME_ID);
            assert_int_equal(o.ids[k++], ROV_CAN_NAV_VELOCITY_FRAME_ID);
            assert_int_equal(o.ids[k++], ROV_CAN_CTRL_TRACK_ERR_FRAME_ID);
            assert_int_equal(o.ids[k++], ROV_CAN_CTRL_SURFACE_FRAME_ID);
        }
        if (tick % 4u == 2u) { /* half-way between two telemetry bursts */
            assert_int_equal(o.ids[k++], ROV_CAN_EST_INNOV_FRAME_ID);
        }
        assert_int_equal(o.n, k);
        assert_true(zero_volts(&o));
    }
    /* an undrained cycle is replaced and counted */
    node_cycle_tick(&s_node, 41u);
    node_cycle_tick(&s_node, 42u);
    assert_int_equal(node_get_diag(&s_node)->tx_overflow, 1);
}

static void test_node_safe_frame_disarms(void **state)
{
    (void)state;
    node_setup();
    world w = {0.0f, 0u};
    arm_and_hold(&w);
    node_frame f;
    node_safe_frame(&s_node, &f);
    assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_DISARMED);
    struct rov_can_thruster_cmd_t c;
    assert_int_equal(rov_can_thruster_cmd_unpack(&c, f.data, f.dlc), 0);
    assert_int_equal(c.enable, 0);
    assert_int_equal(c.t1_voltage, 0);
    e2e_rx rx;
    e2e_rx_init(&rx, ROV_CAN_THRUSTER_CMD_E2E_DATA_ID, ROV_CAN_THRUSTER_CMD_LENGTH, 1u);
    assert_true(e2e_accepted(e2e_check(&rx, f.data, f.dlc)));
}


static int send_traj(uint8_t type, float size, float period, float vz, float duration, float t)
{
    struct rov_can_traj_start_t s = {0};
    s.traj_type = type;
    s.size = rov_can_traj_start_size_encode(size);
    s.period = rov_can_traj_start_period_encode(period);
    s.descent_rate = rov_can_traj_start_descent_rate_encode(vz);
    s.duration = rov_can_traj_start_duration_encode(duration);
    uint8_t d[8] = {0};
    (void)rov_can_traj_start_pack(d, &s, sizeof d);
    return put(ROV_CAN_TRAJ_START_FRAME_ID, d, t);
}

static int send_controller(uint8_t c, float t)
{
    struct rov_can_controller_sel_t s = {0};
    s.controller = c;
    uint8_t d[8] = {0};
    (void)rov_can_controller_sel_pack(d, &s, sizeof d);
    return put(ROV_CAN_CONTROLLER_SEL_FRAME_ID, d, t);
}

static void test_node_traj_start_parameters_and_duration(void **state)
{
    (void)state;
    node_setup();
    world w = {0.0f, 0u};
    outputs o;
    /* refused while disarmed */
    assert_int_equal(send_traj(ROV_CAN_TRAJ_START_TRAJ_TYPE_HELIX_CHOICE, 1.5f, 30.0f, 0.1f,
                               0.0f, w.t),
                     NODE_EREFUSED);
    until_ready(&w);
    assert_int_equal(send_arm(ROV_CAN_ARM_CMD_ARM_REQUEST_ARM_CHOICE, false, w.t), NODE_OK);
    assert_int_equal(send_traj(ROV_CAN_TRAJ_START_TRAJ_TYPE_HELIX_CHOICE, 1.5f, 30.0f, 0.1f,
                               0.1f, w.t),
                     NODE_OK);
    assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_TRACKING);
    assert_float_equal(s_node.app.p.traj.kind, (float)TRAJ_HELIX, 0.0f);
    assert_float_equal(s_node.app.p.traj.helix_radius_m, 1.5f, 1e-6f);
    assert_float_equal(s_node.app.p.traj.helix_period_s, 30.0f, 1e-5f);
    assert_float_equal(s_node.app.p.traj.helix_vz_mps, 0.1f, 1e-6f);
    /* the configured trajectory (node parameters) is not changed by a TrajStart */
    float r = 0.0f;
    uint8_t t = 0, i = 0;
    assert_int_equal(node_param_lookup(&s_node, "traj.helix.radius", &t, &i), NODE_OK);
    assert_int_equal(node_param_info(&s_node, t, i, NULL, NULL, &r, NULL, NULL), ROV_CAN_STATUS_OK);
    assert_true(fabsf(r - 1.5f) > 1e-3f);
    /* Duration 0.1 s: TRACKING for 0.1 s, then HOLD */
    int cycles = 0;
    while (node_get_mode(&s_node) == ROV_CAN_MODE_TRACKING && cycles < 100) {
        step(&w, W_ALL, &o);
        ++cycles;
    }
    assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_HOLD);
    assert_in_range(cycles, 20, 21);
    assert_float_equal(s_node.app.p.traj.kind, (float)TRAJ_HOLD, 0.0f);
    step(&w, W_ALL, &o);
    assert_int_equal(o.cmd.enable, 1);
    /* an unknown trajectory type is refused and changes nothing */
    assert_int_equal(send_traj(9u, 1.0f, 1.0f, 0.0f, 0.0f, w.t), NODE_EREFUSED);
    assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_HOLD);
}

static void test_node_controller_selection_only_while_disarmed(void **state)
{
    (void)state;
    node_setup();
    world w = {0.0f, 0u};
    outputs o;
    assert_int_equal(send_controller(ROV_CAN_CONTROLLER_SEL_CONTROLLER_PID_CHOICE, 0.0f), NODE_OK);
    assert_int_equal(s_node.app.kind, CTRL_PID);
    assert_int_equal(send_controller(7u, 0.0f), NODE_EREFUSED);
    until_ready(&w);
    assert_int_equal(send_arm(ROV_CAN_ARM_CMD_ARM_REQUEST_ARM_CHOICE, false, w.t), NODE_OK);
    assert_int_equal(send_controller(ROV_CAN_CONTROLLER_SEL_CONTROLLER_STA_CHOICE, w.t),
                     NODE_EREFUSED);
    assert_int_equal(s_node.app.kind, CTRL_PID);
    do {
        step(&w, W_ALL, &o);
    } while (!o.have_hb);
    assert_int_equal(o.hb.controller, ROV_CAN_BOARD_HEARTBEAT_CONTROLLER_PID_CHOICE);
    assert_int_equal(o.hb.mode, ROV_CAN_MODE_ARMED);
    assert_int_equal(o.hb.ins_ok & o.hb.sensors_ok & o.hb.host_ok & o.hb.motors_ok & o.hb.params_ok,
                     1);
}

static void test_node_telemetry_carries_the_estimate(void **state)
{
    (void)state;
    node_setup();
    world w = {0.0f, 0u};
    until_ready(&w);
    /* the next telemetry cycle: the INS aligned at depth 2 m, heading 0.3 rad */
    bool seen = false;
    for (int k = 0; k < 8 && !seen; ++k) {
        send_heartbeat(w.t);
        send_imu(w.t);
        send_aiding(w.t);
        for (int m = 0; m < 4; ++m) {
            send_motor(m, 0u, w.t);
        }
        node_cycle(&s_node, w.t);
        w.t = (float)(++w.k) * DT;
        node_frame f;
        while (node_drain(&s_node, &f)) {
            if (f.id == ROV_CAN_NAV_POSITION_FRAME_ID) {
                struct rov_can_nav_position_t p;
                assert_int_equal(rov_can_nav_position_unpack(&p, f.data, f.dlc), 0);
                assert_float_equal(rov_can_nav_position_pos_z_decode(p.pos_z), 2.0f, 0.05f);
                assert_float_equal(rov_can_nav_position_pos_x_decode(p.pos_x), 0.0f, 0.05f);
                seen = true;
            } else if (f.id == ROV_CAN_NAV_ATTITUDE_FRAME_ID) {
                struct rov_can_nav_attitude_t a;
                assert_int_equal(rov_can_nav_attitude_unpack(&a, f.data, f.dlc), 0);
                assert_float_equal(rov_can_nav_attitude_yaw_decode(a.yaw), 0.3f, 0.02f);
                assert_float_equal(rov_can_nav_attitude_roll_decode(a.roll), 0.0f, 0.02f);
            }
        }
    }
    assert_true(seen);
}

/* Lower-case copy of a DBC choice name (ASCII). */
static void lower_name(const char *name, char *out, size_t size)
{
    size_t j = 0;
    for (; name[j] != '\0' && j + 1 < size; ++j) {
        const char c = name[j];
        out[j] = (c >= 'A' && c <= 'Z') ? (char)(c - 'A' + 'a') : c;
    }
    out[j] = '\0';
}

/* The hand-written prefix table stays in step with the DBC's Table values: each prefix is
 * the value's name in lower case + ".", one per value, and none beyond. */
/* One entry of a generated value table, by its X-macro. */
typedef struct {
    const char *name;
    unsigned value;
} test_named_value;
#define TEST_NAME_ENTRY(NAME, VALUE) {#NAME, VALUE},
static void test_node_table_prefixes_follow_the_dbc_table_names(void **state)
{
    (void)state;
    static const test_named_value k[] = {ROV_CAN_TABLE_VALUES(TEST_NAME_ENTRY)};
    assert_int_equal(sizeof k / sizeof k[0], ROV_CAN_TABLE_COUNT);
    for (size_t i = 0; i < sizeof k / sizeof k[0]; ++i) {
        char want[32];
        lower_name(k[i].name, want, sizeof want - 1u);
        strcat(want, ".");
        assert_non_null(node_table_prefix(k[i].value));
        assert_string_equal(node_table_prefix(k[i].value), want);
    }
    assert_null(node_table_prefix(ROV_CAN_TABLE_COUNT));
}

/* The controller names of the command line (ctrl_kind_from_name) are the DBC's Controller
 * names in lower case, with the same values (ControllerSel carries a ctrl_kind as it is). */
static void test_node_controller_names_follow_the_dbc(void **state)
{
    (void)state;
    static const test_named_value k[] = {ROV_CAN_CONTROLLER_VALUES(TEST_NAME_ENTRY)};
    for (size_t i = 0; i < sizeof k / sizeof k[0]; ++i) {
        char name[32];
        lower_name(k[i].name, name, sizeof name);
        assert_int_equal(ctrl_kind_from_name(name), (int)k[i].value);
    }
    assert_int_equal(ctrl_kind_from_name("HSMC"), CTRL_EKIND);
}


/* The board loads its parameters in place (node_glue.c: node_init(&s_node, &s_node.params, ..)
 * so that no second app_params sits in static RAM): the same node as from a separate copy. */
static node_t s_ref;
static void test_node_init_accepts_its_own_params_in_place(void **state)
{
    (void)state;
    app_params p;
    app_params_default(&p);
    assert_int_equal(app_param_set(&p, "app.align_s", 0.25f), PARAM_OK);
    /* Both in s_node: the node holds pointers into itself. */
    assert_int_equal(node_init(&s_node, &p, CTRL_STA, NULL), NODE_OK);
    memcpy(&s_ref, &s_node, sizeof s_ref);
    memset(&s_node, 0xa5, sizeof s_node);
    s_node.params = p;
    assert_int_equal(node_init(&s_node, &s_node.params, CTRL_STA, NULL), NODE_OK);
    assert_memory_equal(&s_node, &s_ref, sizeof s_node);
}

/* node_init hands app_init's refusal up unchanged (and keeps a node that sends 0 V); a bad
 * node_config is the node's own NODE_ECONFIG. Both are named for messages. */
static void test_node_init_passes_app_errors_through(void **state)
{
    (void)state;
    app_params p;
    app_params_default(&p);
    assert_int_equal(app_param_set(&p, "thrmap.vmax", 3.0f), PARAM_OK);
    const int rc = node_init(&s_node, &p, CTRL_HSMC, NULL);
    assert_int_equal(rc, THRMAP_ERANGE);
    assert_string_equal(node_error_name(rc), "THRMAP_ERANGE");
    node_health h;
    node_get_health(&s_node, &h);
    assert_false(h.params_ok);
    assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_DISARMED);
    app_params_default(&p);
    node_config cfg;
    node_config_default(&cfg);
    cfg.rate_hz = 0.0f;
    assert_int_equal(node_init(&s_node, &p, CTRL_HSMC, &cfg), NODE_ECONFIG);
    assert_string_equal(node_error_name(NODE_ECONFIG), "NODE_ECONFIG");
    assert_string_equal(node_error_name(NODE_EE2E), "NODE_EE2E");
    assert_string_equal(node_error_name(NODE_OK), "OK");
}

/* The fault path's frame: Enable = 0 and 0 V with the next E2E counter, the mode untouched. */
static void test_node_zero_frame_keeps_the_mode(void **state)
{
    (void)state;
    node_setup();
    world w = {0.0f, 0u};
    arm_and_hold(&w);
    const node_mode before = node_get_mode(&s_node);
    assert_int_equal(before, ROV_CAN_MODE_HOLD);
    e2e_rx rx;
    e2e_rx_init(&rx, ROV_CAN_THRUSTER_CMD_E2E_DATA_ID, ROV_CAN_THRUSTER_CMD_LENGTH, 1u);
    for (int k = 0; k < 3; ++k) {
        node_frame f;
        node_zero_frame(&s_node, &f);
        assert_int_equal(f.id, ROV_CAN_THRUSTER_CMD_FRAME_ID);
        assert_int_equal(f.dlc, ROV_CAN_THRUSTER_CMD_LENGTH);
        /* every signal raw 0 (Enable, T1..T4): only the CRC byte and the counter nibble set */
        assert_int_equal(f.data[1] & 0xF0u, 0);
        for (int i = 2; i < 8; ++i) {
            assert_int_equal(f.data[i], 0);
        }
        const int rc = e2e_check(&rx, f.data, f.dlc);
        assert_int_equal(rc, k == 0 ? E2E_OK_INITIAL : E2E_OK);
    }
    assert_int_equal(node_get_mode(&s_node), before);
}

static void hil_tick_frame(uint32_t tick, uint8_t d[8])
{
    struct rov_can_hil_tick_t s = {0};
    s.tick_counter = tick;
    memset(d, 0, 8);
    (void)rov_can_hil_tick_pack(d, &s, 8);
    assert_true(e2e_protect(tx_for(ROV_CAN_HIL_TICK_FRAME_ID), d, ROV_CAN_HIL_TICK_LENGTH) >= 0);
}

/* Lockstep: frames wait for the next HilTick and are ingested at its time, then one cycle runs;
 * a bad tick runs none; a full buffer ingests at once at the last tick's time. */
static void test_node_lockstep_holds_frames_until_the_tick(void **state)
{
    (void)state;
    node_setup();
    static node_lockstep ls;
    node_lockstep_init(&ls);
    struct rov_can_host_heartbeat_t hb = {0};
    hb.host_state = 1u;
    uint8_t d[8] = {0};
    (void)rov_can_host_heartbeat_pack(d, &hb, sizeof d);
    assert_true(e2e_protect(tx_for(ROV_CAN_HOST_HEARTBEAT_FRAME_ID), d,
                            ROV_CAN_HOST_HEARTBEAT_LENGTH) >= 0);
    assert_int_equal(node_lockstep_frame(&s_node, &ls, ROV_CAN_HOST_HEARTBEAT_FRAME_ID, d,
                                         ROV_CAN_HOST_HEARTBEAT_LENGTH),
                     NODE_OK);
    assert_int_equal(node_get_diag(&s_node)->rx_frames, 0); /* held, not ingested */
    uint8_t t[8];
    hil_tick_frame(40u, t);
    t[0] ^= 0x01u; /* a corrupted tick: no cycle, the heartbeat still waits */
    assert_int_equal(node_lockstep_frame(&s_node, &ls, ROV_CAN_HIL_TICK_FRAME_ID, t,
                                         ROV_CAN_HIL_TICK_LENGTH),
                     NODE_EE2E);
    assert_int_equal(node_get_diag(&s_node)->cycles, 0);
    assert_int_equal(ls.n_pending, 1);
    hil_tick_frame(40u, t);
    assert_int_equal(node_lockstep_frame(&s_node, &ls, ROV_CAN_HIL_TICK_FRAME_ID, t,
                                         ROV_CAN_HIL_TICK_LENGTH),
                     NODE_LOCKSTEP_CYCLE);
    assert_int_equal(node_get_diag(&s_node)->cycles, 1);
    assert_int_equal(ls.ticks, 1);
    assert_float_equal(ls.t_last_tick, 40.0f / 200.0f, 0.0f);
    node_health h;
    node_get_health(&s_node, &h);
    assert_true(h.host_ok); /* ingested at the tick's time, 0.2 s: fresh at the cycle */
    outputs o;
    drain(&o);
    assert_int_equal(o.ids[0], ROV_CAN_THRUSTER_CMD_FRAME_ID);
    assert_int_equal(o.ids[1], ROV_CAN_BOARD_HEARTBEAT_FRAME_ID); /* tick 40: 40 % 20 == 0 */
    /* A full buffer: the frame beyond NODE_LOCKSTEP_MAX is ingested at once. */
    const uint8_t foreign[8] = {0};
    const uint32_t ext = node_rx_id(0x123u, true, false);
    assert_int_not_equal(ext, 0x123u);
    for (uint32_t i = 0; i < NODE_LOCKSTEP_MAX; ++i) {
        assert_int_equal(node_lockstep_frame(&s_node, &ls, ext, foreign, 8u), NODE_OK);
    }
    const uint32_t unknown_before = node_get_diag(&s_node)->rx_unknown_id;
    assert_int_equal(node_lockstep_frame(&s_node, &ls, ext, foreign, 8u), NODE_OK);
    assert_int_equal(ls.overflow, 1);
    assert_int_equal(node_get_diag(&s_node)->rx_unknown_id, unknown_before + 1u);
    assert_int_equal(node_rx_id(0x123u, false, false), 0x123u);
    const uint32_t rtr = node_rx_id(ROV_CAN_ARM_CMD_FRAME_ID, false, true);
    assert_int_equal(node_ingest(&s_node, rtr, foreign, ROV_CAN_ARM_CMD_LENGTH, 0.2f),
                     NODE_EUNKNOWN); /* a remote frame is none of the DBC's */
}

/* FAILSAFE is latched whatever its cause: with the bus healthy again ARM and every mode request
 * are refused, 0 V goes out and the heartbeat reports the cause, until DISARM; then the node
 * gets ready, ARM is accepted and the cause is cleared. One case per cause the board raises
 * from the bus (host, IMU, motor fault, motor silence, INS health, a non-finite sample). */
enum { FS_HOST, FS_SENSOR, FS_NAN, FS_MOTOR_FAULT, FS_MOTOR_SILENT, FS_INS, FS_N };

static node_cause trigger_failsafe(world *w, int which)
{
    outputs o;
    switch (which) {
    case FS_HOST:
        (void)until_failsafe(w, W_IMU | W_AIDING | W_MOTORS);
        return ROV_CAN_CAUSE_HOST_HEARTBEAT_TIMEOUT;
    case FS_SENSOR:
        (void)until_failsafe(w, W_HOST | W_MOTORS);
        return ROV_CAN_CAUSE_SENSOR_TIMEOUT;
    case FS_NAN:
        node_push_depth(&s_node, NAN, w->t);
        step(w, W_ALL, &o);
        return ROV_CAN_CAUSE_NON_FINITE;
    case FS_MOTOR_FAULT:
        send_motor(3, 0x02u, w->t);
        step(w, W_HOST | W_IMU | W_AIDING, &o);
        return ROV_CAN_CAUSE_MOTOR_FAULT;
    case FS_MOTOR_SILENT:
        for (int i = 0; i < 100 && node_get_mode(&s_node) == ROV_CAN_MODE_HOLD; ++i) {
            step(w, W_HOST | W_IMU | W_AIDING, &o);
            for (int m = 0; m < 3; ++m) {
                send_motor(m, 0u, w->t); /* driver 4 went silent */
            }
        }
        return ROV_CAN_CAUSE_MOTOR_SILENT;
    case FS_INS:
    default:
        (void)until_failsafe(w, W_HOST | W_IMU | W_MOTORS); /* no DVL, depth, heading */
        return ROV_CAN_CAUSE_DEPTH_LOST;
    }
}

static void test_node_arm_refused_in_failsafe_for_every_cause(void **state)
{
    (void)state;
    for (int which = 0; which < FS_N; ++which) {
        node_setup();
        if (which == FS_INS) {
            set_param("ins.depth_timeout_s", 0.05f);
        }
        world w = {0.0f, 0u};
        arm_and_hold(&w);
        const node_cause cause = trigger_failsafe(&w, which);
        assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_FAILSAFE);
        assert_int_equal(node_get_cause(&s_node), cause);
        outputs o;
        bool hb = false;
        for (int i = 0; i < 40; ++i) {
            step(&w, W_ALL, &o);
            assert_true(zero_volts(&o));
            if (o.have_hb) {
                hb = true;
                assert_int_equal(o.hb.mode, ROV_CAN_MODE_FAILSAFE);
                assert_int_equal(o.hb.cause, cause);
            }
        }
        assert_true(hb);
        const uint32_t refused = node_get_diag(&s_node)->cmd_refused;
        assert_int_equal(send_arm(ROV_CAN_ARM_CMD_ARM_REQUEST_ARM_CHOICE, false, w.t),
                         NODE_EREFUSED);
        assert_int_equal(send_mode(ROV_CAN_MODE_CMD_REQUESTED_MODE_HOLD_CHOICE, w.t),
                         NODE_EREFUSED);
        assert_int_equal(send_mode(ROV_CAN_MODE_CMD_REQUESTED_MODE_TRACKING_CHOICE, w.t),
                         NODE_EREFUSED);
        assert_int_equal(send_mode(ROV_CAN_MODE_CMD_REQUESTED_MODE_ARMED_CHOICE, w.t),
                         NODE_EREFUSED);
        assert_int_equal(node_get_diag(&s_node)->cmd_refused, refused + 4u);
        assert_false(node_arm_ready(&s_node));
        step(&w, W_ALL, &o);
        assert_true(zero_volts(&o));
        assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_FAILSAFE);
        assert_int_equal(node_get_cause(&s_node), cause);
        /* DISARM leaves it; the cause stays reported until the next ARM */
        assert_int_equal(send_arm(ROV_CAN_ARM_CMD_ARM_REQUEST_DISARM_CHOICE, false, w.t), NODE_OK);
        assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_DISARMED);
        assert_int_equal(node_get_cause(&s_node), cause);
        until_ready(&w);
        assert_int_equal(send_arm(ROV_CAN_ARM_CMD_ARM_REQUEST_ARM_CHOICE, false, w.t), NODE_OK);
        assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_ARMED);
        assert_int_equal(node_get_cause(&s_node), ROV_CAN_CAUSE_NONE);
    }
}

/* ---- the parameter store commands (node_store.c) ---- */

static flash_model s_flash;
static pstore_t s_store;

static void node_setup_store(pstore_t *store, uint8_t source)
{
    app_params p;
    app_params_default(&p);
    assert_int_equal(app_param_set(&p, "app.align_s", 0.1f), PARAM_OK);
    assert_int_equal(app_param_set(&p, "ins.align_samples", 20.0f), PARAM_OK);
    node_config cfg;
    node_config_default(&cfg);
    cfg.store = store;
    cfg.param_source = source;
    assert_int_equal(node_init(&s_node, &p, CTRL_HSMC, &cfg), NODE_OK);
    host_reset();
    node_frame f;
    while (node_drain(&s_node, &f)) { /* the boot identity frames */
    }
}

static int send_store_cmd(uint32_t id, float t)
{
    uint8_t d[8] = {0};
    return put(id, d, t);
}

/* The one ParamStoreResult waiting in the node's queue (other frames are skipped). */
static struct rov_can_param_store_result_t take_store_result(void)
{
    struct rov_can_param_store_result_t r;
    memset(&r, 0, sizeof r);
    int found = 0;
    node_frame f;
    while (node_drain(&s_node, &f)) {
        if (f.id == ROV_CAN_PARAM_STORE_RESULT_FRAME_ID) {
            assert_int_equal(rov_can_param_store_result_unpack(&r, f.data, f.dlc), 0);
            ++found;
        }
    }
    assert_int_equal(found, 1);
    return r;
}

/* What a board booting on this flash would run with. */
static uint32_t boot_load(app_params *p)
{
    pstore_t st;
    memset(&st, 0, sizeof st);
    assert_int_equal(pstore_init(&st, &s_flash.flash), PSTORE_OK);
    app_params_default(p);
    return pstore_params_load(&st, p);
}

static void test_node_param_save_persists_and_reset_restores_defaults(void **state)
{
    (void)state;
    fm_init(&s_flash, 2u * 256u); /* two records of the 248-parameter set per sector */
    memset(&s_store, 0, sizeof s_store);
    assert_int_equal(pstore_init(&s_store, &s_flash.flash), PSTORE_OK);
    node_setup_store(&s_store, PSTORE_SOURCE_DEFAULTS);
    assert_int_equal(send_param_set(ROV_CAN_TABLE_HSMC, 0u, 321.0f, 0.0f), NODE_OK);
    assert_int_equal(send_store_cmd(ROV_CAN_PARAM_SAVE_FRAME_ID, 0.0f), NODE_OK);
    struct rov_can_param_store_result_t r = take_store_result();
    assert_int_equal(r.store_action, ROV_CAN_PARAM_STORE_RESULT_STORE_ACTION_SAVE_CHOICE);
    assert_int_equal(r.store_result, ROV_CAN_PARAM_STORE_RESULT_STORE_RESULT_OK_CHOICE);
    assert_int_equal(r.store_sequence, 1);
    app_params p;
    assert_int_equal(boot_load(&p), PSTORE_SOURCE_STORED);
    assert_float_equal(p.ctrl.hsmc_kd[0], 321.0f, 0.0f); /* hsmc.kd.x, HSMC index 0 */
    assert_float_equal(p.app.align_s, 0.1f, 0.0f);       /* the whole running set */

    assert_int_equal(send_store_cmd(ROV_CAN_PARAM_RESET_FRAME_ID, 0.0f), NODE_OK);
    r = take_store_result();
    assert_int_equal(r.store_action, ROV_CAN_PARAM_STORE_RESULT_STORE_ACTION_RESET_CHOICE);
    assert_int_equal(r.store_result, ROV_CAN_PARAM_STORE_RESULT_STORE_RESULT_OK_CHOICE);
    float v = 0.0f;
    assert_int_equal(node_param_info(&s_node, ROV_CAN_TABLE_HSMC, 0u, NULL, NULL, &v, NULL, NULL),
                     ROV_CAN_STATUS_OK);
    assert_float_equal(v, 500.0f, 0.0f);
    assert_float_equal(s_node.app.p.ctrl.hsmc_kd[0], 500.0f, 0.0f); /* the app runs them */
    assert_int_equal(boot_load(&p), PSTORE_SOURCE_DEFAULTS); /* and the next boot too */
    assert_int_equal(s_flash.reprogram_ones, 0);
}

static void test_node_param_save_refused_unless_disarmed_or_without_store(void **state)
{
    (void)state;
    fm_init(&s_flash, 2u * 256u);
    memset(&s_store, 0, sizeof s_store);
    assert_int_equal(pstore_init(&s_store, &s_flash.flash), PSTORE_OK);
    node_setup_store(&s_store, PSTORE_SOURCE_DEFAULTS);
    world w = {0.0f, 0u};
    until_ready(&w);
    assert_int_equal(send_arm(ROV_CAN_ARM_CMD_ARM_REQUEST_ARM_CHOICE, false, w.t), NODE_OK);
    (void)node_drain(&s_node, &(node_frame){0});
    for (uint32_t id = ROV_CAN_PARAM_SAVE_FRAME_ID; id <= ROV_CAN_PARAM_RESET_FRAME_ID; ++id) {
        assert_int_equal(send_store_cmd(id, w.t), NODE_EREFUSED);
        const struct rov_can_param_store_result_t r = take_store_result();
        assert_int_equal(r.store_result, ROV_CAN_PARAM_STORE_RESULT_STORE_RESULT_REFUSED_ARMED_CHOICE);
    }
    assert_int_equal(s_flash.programs, 0); /* nothing written while armed */
    assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_ARMED);

    node_setup(); /* no store */
    assert_int_equal(send_store_cmd(ROV_CAN_PARAM_SAVE_FRAME_ID, 0.0f), NODE_EREFUSED);
    const struct rov_can_param_store_result_t r = take_store_result();
    assert_int_equal(r.store_result, ROV_CAN_PARAM_STORE_RESULT_STORE_RESULT_NO_STORE_CHOICE);
}

static void test_node_heartbeat_reports_where_the_parameters_came_from(void **state)
{
    (void)state;
    static const uint8_t sources[] = {PSTORE_SOURCE_DEFAULTS, PSTORE_SOURCE_STORED,
                                      PSTORE_SOURCE_FALLBACK};
    for (size_t i = 0; i < sizeof sources; ++i) {
        node_setup_store(NULL, sources[i]);
        world w = {0.0f, 0u};
        outputs o;
        step(&w, W_ALL, &o); /* cycle 0 carries a heartbeat */
        assert_true(o.have_hb);
        assert_int_equal(o.hb.param_source, sources[i]);
    }
    /* A set stored under another parameter map is not loaded: defaults, reported FALLBACK. */
    fm_init(&s_flash, 2u * 256u);
    memset(&s_store, 0, sizeof s_store);
    assert_int_equal(pstore_init(&s_store, &s_flash.flash), PSTORE_OK);
    uint32_t words[4] = {1u, 2u, 3u, 4u};
    app_params d;
    app_params_default(&d);
    assert_int_equal(pstore_save(&s_store, pstore_param_map_hash(&d) ^ 1u, words, 4u), PSTORE_OK);
    app_params p;
    assert_int_equal(boot_load(&p), PSTORE_SOURCE_FALLBACK);
    assert_memory_equal(&p, &d, sizeof p);
}

/* ---- identity (BoardInfo*) ---- */

typedef struct {
    struct rov_can_board_info_version_t ver;
    struct rov_can_board_info_hashes_t hashes;
    char name[32];
    int n_ver, n_hashes, n_name;
} board_info;

static board_info take_board_info(void)
{
    board_info bi;
    memset(&bi, 0, sizeof bi);
    node_frame f;
    while (node_drain(&s_node, &f)) {
        if (f.id == ROV_CAN_BOARD_INFO_VERSION_FRAME_ID) {
            assert_int_equal(rov_can_board_info_version_unpack(&bi.ver, f.data, f.dlc), 0);
            ++bi.n_ver;
        } else if (f.id == ROV_CAN_BOARD_INFO_HASHES_FRAME_ID) {
            assert_int_equal(rov_can_board_info_hashes_unpack(&bi.hashes, f.data, f.dlc), 0);
            ++bi.n_hashes;
        } else if (f.id == ROV_CAN_BOARD_INFO_NAME_FRAME_ID) {
            struct rov_can_board_info_name_t nm;
            assert_int_equal(rov_can_board_info_name_unpack(&nm, f.data, f.dlc), 0);
            for (unsigned i = 0; i < 6u; ++i) {
                bi.name[6u * nm.page + i] = (char)((nm.text >> (8u * i)) & 0xFFu);
            }
            assert_int_equal(nm.page, bi.n_name);
            ++bi.n_name;
        }
    }
    return bi;
}

static void test_node_board_info_at_boot_and_on_request(void **state)
{
    (void)state;
    app_params p;
    app_params_default(&p);
    node_config cfg;
    node_config_default(&cfg);
    cfg.fw_version = (1u << 16) | (2u << 8) | 3u;
    cfg.git_hash = 0xC0FFEE42u;
    cfg.dbc_hash = 0x819505D0u;
    cfg.vehicle = "rov-test-9"; /* 10 bytes: two pages of 6 */
    assert_int_equal(node_init(&s_node, &p, CTRL_HSMC, &cfg), NODE_OK);
    host_reset();
    for (int round = 0; round < 2; ++round) {
        const board_info bi = take_board_info();
        assert_int_equal(bi.n_ver, 1);
        assert_int_equal(bi.n_hashes, 1);
        assert_int_equal(bi.n_name, 2);
        assert_int_equal(bi.ver.version_major, 1);
        assert_int_equal(bi.ver.version_minor, 2);
        assert_int_equal(bi.ver.version_patch, 3);
        assert_int_equal(bi.ver.git_hash, 0xC0FFEE42u);
        assert_int_equal(bi.hashes.dbc_hash, 0x819505D0u);
        assert_int_equal(bi.hashes.param_map_hash, pstore_param_map_hash(&p));
        assert_string_equal(bi.name, "rov-test-9");
        /* then on request */
        uint8_t d[8] = {0};
        assert_int_equal(put(ROV_CAN_BOARD_INFO_REQ_FRAME_ID, d, 0.0f), NODE_OK);
    }
    /* The map hash is the map's, not the values': a changed gain keeps it, as it must (the
     * host checks the map before it writes values). */
    const uint32_t h0 = pstore_param_map_hash(&p);
    assert_int_equal(app_param_set(&p, "hsmc.kd.x", 123.0f), PARAM_OK);
    assert_int_equal(pstore_param_map_hash(&p), h0);
    assert_int_not_equal(h0, 0u);
}

/* A motor driver that reports any fault bit keeps the node from arming; once it reports none
 * again, ARM is accepted. */
static void test_node_arm_refused_while_a_driver_reports_a_fault(void **state)
{
    (void)state;
    const uint8_t faults[3] = {0x01u, 0x02u, 0x80u};
    for (int f = 0; f < 3; ++f) {
        node_setup();
        world w = {0.0f, 0u};
        until_ready(&w);
        outputs o;
        for (int i = 0; i < 5; ++i) {
            step(&w, W_HOST | W_IMU | W_AIDING, &o);
            for (int m = 0; m < 4; ++m) {
                send_motor(m, (m == 2) ? faults[f] : 0u, w.t);
            }
        }
        node_health h;
        node_get_health(&s_node, &h);
        assert_false(h.motors_ok);
        assert_false(node_arm_ready(&s_node));
        assert_int_equal(send_arm(ROV_CAN_ARM_CMD_ARM_REQUEST_ARM_CHOICE, false, w.t),
                         NODE_EREFUSED);
        assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_DISARMED);
        step(&w, W_ALL, &o);
        assert_true(node_arm_ready(&s_node));
        assert_int_equal(send_arm(ROV_CAN_ARM_CMD_ARM_REQUEST_ARM_CHOICE, false, w.t), NODE_OK);
    }
}


/* Kaxan's four thrusters and four more: 1..4 copied 0.3 m aft, so the layout keeps its rank.
 * Enough to check the node's N-thruster side without a second vehicle file. */
static void eight_thruster_params(app_params *p)
{
    vehicle_desc v = *vehicle_default();
    assert_int_equal(v.n_thrusters, 4);
    for (int i = 0; i < 4; ++i) {
        v.thr[4 + i] = v.thr[i];
        v.thr[4 + i].pos_m[0] -= 0.3f;
    }
    v.n_thrusters = 8u;
    app_params_default(p);
    assert_int_equal(app_params_from_vehicle(p, &v), PARAM_OK);
}

/* Runs the healthy bus (with s_drivers drivers) long enough for the INS to align. */
static void align(world *w)
{
    outputs o;
    for (int i = 0; i < 120; ++i) {
        step(w, W_ALL, &o);
    }
}

static void expect_refused(world *w, rov_can_arm_reason why, uint8_t missing, uint8_t extra)
{
    uint8_t mi = 0xFFu, ex = 0xFFu;
    assert_int_equal(node_arm_reason(&s_node, &mi, &ex), why);
    assert_int_equal(mi, missing);
    assert_int_equal(ex, extra);
    node_health h;
    node_get_health(&s_node, &h);
    assert_false(h.motors_ok);
    assert_int_equal(send_arm(ROV_CAN_ARM_CMD_ARM_REQUEST_ARM_CHOICE, false, w->t),
                     NODE_EREFUSED);
    outputs o;
    step(w, W_ALL, &o);
    assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_DISARMED);
    assert_true(o.have_refused);
    assert_int_equal(o.refused.arm_reason, why);
    assert_int_equal(o.refused.motors_missing, missing);
    assert_int_equal(o.refused.motors_extra, extra);
    assert_true(zero_volts(&o));
}

static void test_node_arm_refused_when_the_drivers_do_not_match_the_vehicle(void **state)
{
    (void)state;
    node_setup(); /* Kaxan: four thrusters */
    world w = {0.0f, 0u};
    s_drivers = 3; /* driver 4 missing */
    align(&w);
    expect_refused(&w, ROV_CAN_ARM_REASON_MOTORS_MISSING, 0x08u, 0x00u);
    s_drivers = 6; /* drivers 5 and 6 the vehicle does not have */
    outputs o;
    step(&w, W_ALL, &o);
    expect_refused(&w, ROV_CAN_ARM_REASON_MOTORS_EXTRA, 0x00u, 0x30u);
    assert_int_equal(o.hb.motors_ok, 0);
    /* the extra drivers fall silent: after the motor time-out the vehicle matches */
    s_drivers = 4;
    for (int i = 0; i < 19; ++i) {
        step(&w, W_ALL, &o);
        assert_false(node_arm_ready(&s_node));
    }
    for (int i = 0; i < 3; ++i) {
        step(&w, W_ALL, &o);
    }
    assert_int_equal(node_arm_reason(&s_node, NULL, NULL), ROV_CAN_ARM_REASON_NONE);
    assert_int_equal(send_arm(ROV_CAN_ARM_CMD_ARM_REQUEST_ARM_CHOICE, false, w.t), NODE_OK);
    step(&w, W_ALL, &o);
    assert_false(o.have_refused);
    assert_int_equal(node_get_mode(&s_node), ROV_CAN_MODE_ARMED);
}

static void test_node_eight_thrusters_need_eight_drivers_and_send_two_commands(void **state)
{
    (void)state;
    app_params p;
    eight_thruster_params(&p);
    node_setup_params(&p);
    assert_int_equal(node_thruster_count(&s_node), 8);
    world w = {0.0f, 0u};
    s_drivers = 4; /* a Kaxan's drivers on an eight-thruster board */
    align(&w);
    expect_refused(&w, ROV_CAN_ARM_REASON_MOTORS_MISSING, 0xF0u, 0x00u);
    s_drivers = 0; /* all eight */
    outputs o;
    step(&w, W_ALL, &o);
    assert_true(o.have_cmd2);
    assert_int_equal(o.cmd2.enable, 0);
    arm_and_hold(&w);
    e2e_rx rx;
    e2e_rx_init(&rx, ROV_CAN_THRUSTER_CMD2_E2E_DATA_ID, ROV_CAN_THRUSTER_CMD2_LENGTH, 1u);
    float sum = 0.0f;
    for (int i = 0; i < 40; ++i) {
        step(&w, W_ALL, &o);
        assert_true(o.have_cmd && o.have_cmd2);
        assert_int_equal(o.cmd.enable, 1);
        assert_int_equal(o.cmd2.enable, 1);
        assert_true(e2e_accepted(e2e_check(&rx, o.cmd2_raw, ROV_CAN_THRUSTER_CMD2_LENGTH)));
        float v[ROV_MAX_THRUSTERS];
        node_get_volts(&s_node, v);
        const float got[4] = {rov_can_thruster_cmd2_t5_voltage_decode(o.cmd2.t5_voltage),
                              rov_can_thruster_cmd2_t6_voltage_decode(o.cmd2.t6_voltage),
                              rov_can_thruster_cmd2_t7_voltage_decode(o.cmd2.t7_voltage),
                              rov_can_thruster_cmd2_t8_voltage_decode(o.cmd2.t8_voltage)};
        for (int k = 0; k < 4; ++k) {
            assert_float_equal(got[k], v[4 + k], 0.0051f);
            assert_float_equal(v[4 + k], s_node.out.volts[4 + k], 1e-6f);
            sum += fabsf(v[4 + k]);
        }
    }
    assert_true(sum > 0.1f); /* the hold drives thrusters 5..8 too (buoyancy, heave) */
    /* DISARM: the one ThrusterCmd with Enable = 0 is every driver's master enable; the board
     * keeps sending ThrusterCmd2 with 0 V as well */
    assert_int_equal(send_arm(ROV_CAN_ARM_CMD_ARM_REQUEST_DISARM_CHOICE, false, w.t), NODE_OK);
    step(&w, W_ALL, &o);
    assert_true(zero_volts(&o));
    assert_true(o.have_cmd2);
    assert_int_equal(o.cmd2.enable, 0);
    assert_int_equal(o.cmd2.t5_voltage | o.cmd2.t6_voltage | o.cmd2.t7_voltage |
                         o.cmd2.t8_voltage,
                     0);
}

/* One EstInnov frame against the INS's own status of that row at that moment. */
static void check_est_frame(const outputs *o, e2e_rx *rx, uint8_t want_row)
{
    assert_true(o->have_est);
    assert_true(e2e_accepted(e2e_check(rx, o->est_raw, ROV_CAN_EST_INNOV_LENGTH)));
    assert_int_equal(o->est.est_row, want_row);
    const int sensor = want_row <= ROV_CAN_EST_ROW_DVL_Z ? INS_SENSOR_DVL
                       : want_row == ROV_CAN_EST_ROW_DEPTH ? INS_SENSOR_DEPTH
                                                            : INS_SENSOR_HEADING;
    const int comp = want_row <= ROV_CAN_EST_ROW_DVL_Z ? want_row : 0;
    ins_sensor_status st;
    assert_int_equal(ins_get_sensor_status(&s_node.app.ins, sensor, &st), 0);
    assert_int_equal(o->est.healthy, st.healthy ? 1 : 0);
    assert_int_equal(o->est.isolated, st.isolated ? 1 : 0);
    assert_int_equal(o->est.fault_cause, st.cause);
    assert_float_equal(rov_can_est_innov_innov_decode(o->est.innov), st.innov[comp], 0.00026f);
    assert_float_equal(rov_can_est_innov_innov_var_decode(o->est.innov_var),
                       fminf(st.innov_var[comp], 0.065535f), 0.51e-6f);
    assert_float_equal(rov_can_est_innov_test_ratio_decode(o->est.test_ratio),
                       fminf(st.test_ratio, 40.95f), 0.0051f);
}

static void test_node_est_innov_reports_every_aiding_row_in_turn(void **state)
{
    (void)state;
    node_setup();
    world w = {0.0f, 0u};
    until_ready(&w);
    e2e_rx rx;
    e2e_rx_init(&rx, ROV_CAN_EST_INNOV_E2E_DATA_ID, ROV_CAN_EST_INNOV_LENGTH, 1u);
    outputs o;
    int expected_row = -1;
    float dvl_innov_spread = 0.0f;
    for (int i = 0; i < 200; ++i) {
        /* a DVL that reads a slow drift the IMU does not: distinct innovations per axis */
        uint8_t d[8] = {0};
        struct rov_can_hil_dvl_t v = {0};
        v.valid = 1u;
        v.vel_x = rov_can_hil_dvl_vel_x_encode(0.02f);
        v.vel_y = rov_can_hil_dvl_vel_y_encode(-0.01f);
        (void)rov_can_hil_dvl_pack(d, &v, sizeof d);
        if (w.k % 20u == 0u) {
            assert_int_equal(put(ROV_CAN_HIL_DVL_FRAME_ID, d, w.t), NODE_OK);
        }
        const uint32_t k = w.k;
        step(&w, W_HOST | W_IMU | W_MOTORS, &o);
        send_aiding_but(w.t, 1u); /* depth and heading */
        assert_int_equal(o.have_est, k % 4u == 2u);
        if (!o.have_est) {
            continue;
        }
        if (expected_row < 0) {
            expected_row = o.est.est_row; /* the first one seen starts the sequence */
        }
        check_est_frame(&o, &rx, (uint8_t)expected_row);
        if (expected_row == ROV_CAN_EST_ROW_DVL_Y) {
            dvl_innov_spread += fabsf(rov_can_est_innov_innov_decode(o.est.innov));
        }
        expected_row = (expected_row + 1) % (int)ROV_CAN_EST_ROW_COUNT;
    }
    assert_true(dvl_innov_spread > 0.0f);
    /* the DVL falls silent: after ins.dvl_timeout_s its rows report SILENCE, the others not */
    const float t_silent = w.t;
    bool dvl_silent_seen = false, depth_ok_seen = false;
    while (w.t < t_silent + s_node.params.ins.dvl_timeout_s + 0.5f) {
        const uint32_t k = w.k;
        step(&w, W_HOST | W_IMU | W_MOTORS, &o);
        send_aiding_but(w.t, 1u);
        if (k % 4u != 2u) {
            continue;
        }
        check_est_frame(&o, &rx, (uint8_t)expected_row);
        if (w.t > t_silent + s_node.params.ins.dvl_timeout_s + 0.1f) {
            if (o.est.est_row <= ROV_CAN_EST_ROW_DVL_Z) {
                assert_int_equal(o.est.healthy, 0);
                assert_int_equal(o.est.fault_cause, ROV_CAN_FAULT_CAUSE_SILENCE);
                dvl_silent_seen = true;
            } else if (o.est.est_row == ROV_CAN_EST_ROW_DEPTH) {
                assert_int_equal(o.est.healthy, 1);
                depth_ok_seen = true;
            }
        }
        expected_row = (expected_row + 1) % (int)ROV_CAN_EST_ROW_COUNT;
    }
    assert_true(dvl_silent_seen && depth_ok_seen);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_node_drops_repeated_skipped_and_corrupted_commands),
        cmocka_unit_test(test_node_streams_accept_one_lost_frame),
        cmocka_unit_test(test_node_one_lost_or_corrupted_heartbeat_never_trips),
        cmocka_unit_test(test_node_heartbeat_silence_trips_within_300_ms),
        cmocka_unit_test(test_node_thrusters_stay_zero_without_a_valid_arm),
        cmocka_unit_test(test_node_arm_refused_when_not_healthy),
        cmocka_unit_test(test_node_param_write_refused_while_armed),
        cmocka_unit_test(test_node_param_read_write_by_table_and_index),
        cmocka_unit_test(test_node_failsafe_host_heartbeat_timeout),
        cmocka_unit_test(test_node_failsafe_sensor_timeout),
        cmocka_unit_test(test_node_failsafe_nan_sensor_sample),
        cmocka_unit_test(test_node_failsafe_motor_fault),
        cmocka_unit_test(test_node_failsafe_motor_silent),
        cmocka_unit_test(test_node_failsafe_depth_lost),
        cmocka_unit_test(test_node_dvl_or_heading_lost_degrades_to_hold),
        cmocka_unit_test(test_node_lockstep_frame_order),
        cmocka_unit_test(test_node_safe_frame_disarms),
        cmocka_unit_test(test_node_traj_start_parameters_and_duration),
        cmocka_unit_test(test_node_controller_selection_only_while_disarmed),
        cmocka_unit_test(test_node_telemetry_carries_the_estimate),
        cmocka_unit_test(test_node_table_prefixes_follow_the_dbc_table_names),
        cmocka_unit_test(test_node_controller_names_follow_the_dbc),
        cmocka_unit_test(test_node_init_passes_app_errors_through),
        cmocka_unit_test(test_node_init_accepts_its_own_params_in_place),
        cmocka_unit_test(test_node_zero_frame_keeps_the_mode),
        cmocka_unit_test(test_node_lockstep_holds_frames_until_the_tick),
        cmocka_unit_test(test_node_arm_refused_in_failsafe_for_every_cause),
        cmocka_unit_test(test_node_param_save_persists_and_reset_restores_defaults),
        cmocka_unit_test(test_node_param_save_refused_unless_disarmed_or_without_store),
        cmocka_unit_test(test_node_heartbeat_reports_where_the_parameters_came_from),
        cmocka_unit_test(test_node_board_info_at_boot_and_on_request),
        cmocka_unit_test(test_node_arm_refused_while_a_driver_reports_a_fault),
        cmocka_unit_test(test_node_arm_refused_when_the_drivers_do_not_match_the_vehicle),
        cmocka_unit_test(test_node_eight_thrusters_need_eight_drivers_and_send_two_commands),
        cmocka_unit_test(test_node_est_innov_reports_every_aiding_row_in_turn),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
