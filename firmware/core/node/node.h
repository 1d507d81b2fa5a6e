/**
 * @file node.h
 * @brief The board's CAN node: frames in, the application (app.h) in the middle, frames out.
 *        Modes (DISARMED / ARMED / TRACKING / HOLD / FAILSAFE), failsafes, the parameter
 *        service and the telemetry schedule of docs/protocol.md ("Board behaviour").
 *
 * No I/O (libcanard style): the port pushes every received frame into node_ingest(), calls
 * node_cycle() (or node_cycle_tick() in lockstep) at the control rate, and drains the frames to
 * send with node_drain() after each cycle. Every layout comes from the generated codec
 * (proto/can_codec.h) and every protected frame goes through proto/e2e.h.
 *
 * Receive path (node_ingest): unknown ID, a DLC other than the DBC's, or an E2E rejection
 * (CRC, repeated, counter jump, counter 15) drops the frame and counts it (node_diag). Commands
 * (ArmCmd, ModeCmd, ControllerSel, TrajStart, ParamSet, ParamGet) accept a counter step of 1
 * only; streams (sensors, MotorStatus, HilTick) up to node_config.stream_max_delta, HostHeartbeat
 * up to max(stream_max_delta, 4) (three lost in a row pass: the 200 ms time-out at 20 Hz).
 * When the host heartbeat goes stale every receiver is resynchronised, so a restarted host's
 * first frames are accepted.
 *
 * Modes (BoardHeartbeat.Mode; node_mode, ROV_CAN_MODE_*):
 *   DISARMED -> ARMED      ArmCmd ARM (valid E2E) while node_arm_ready(): INS aligned and
 *                          healthy, host heartbeat and IMU fresh, the motor drivers heard
 *                          exactly those of the vehicle (drivers 1..N of its N thrusters
 *                          fresh, none beyond N heard) and without fault (unless
 *                          !require_motors); else refused with an ArmRefused reply that says
 *                          why (node_arm_reason(): ArmReason, MotorsMissing, MotorsExtra).
 *   ARMED -> TRACKING      ModeCmd TRACKING (configured traj.* trajectory) or TrajStart
 *                          (the frame's trajectory; HOLD_HERE gives HOLD).
 *   ARMED -> HOLD          ModeCmd HOLD: hold the pose estimated at that moment.
 *   TRACKING/HOLD -> ARMED ModeCmd ARMED (0 V).
 *   any -> DISARMED        ArmCmd DISARM or ModeCmd DISARMED.
 *   ARMED/TRACKING/HOLD -> FAILSAFE on a failsafe check; 0 V in the same cycle; the cause is
 *                          latched (reported until the next successful ARM); FAILSAFE is left
 *                          only by DISARM (then ARM again). Depth lost (isolated or timed out)
 *                          is DEPTH_LOST, an IMU fault IMU_FAULT, any other INS health bit
 *                          INS_UNHEALTHY.
 *   TRACKING/HOLD -> HOLD  degraded (graceful degradation, docs/protocol.md): the DVL or the
 *                          heading isolated or timed out: hold the pose estimated at that
 *                          moment, on all axes while the dead reckoning is younger than
 *                          app.brake_s (braking), then depth and heading only, with no
 *                          surge/sway force (app_set_horizontal_off),
 *                          Cause DVL_LOST / HEADING_LOST; latched
 *                          until DISARM or ModeCmd ARMED; TRACKING and TrajStart refused
 *                          while degraded. A DVL dropout (Valid = 0) shorter than
 *                          ins.dvl_timeout_s is no fault: tracking continues on dead reckoning.
 * Outputs: ThrusterCmd (T1..T4) every cycle, and ThrusterCmd2 (T5..T8) too when the vehicle
 * has more than four thrusters; Enable = 1 and the app's voltages only in TRACKING/HOLD,
 * otherwise Enable = 0 and 0 V on all. ThrusterCmd's Enable is every driver's master enable,
 * so the single ThrusterCmd of node_safe_frame() stops all eight. EstInnov (the INS's
 * innovation statistics per aiding-sensor row, docs/protocol.md) one row per cycle on the
 * cycles half-way between two telemetry bursts (index % telemetry_decim == decim / 2).
 *
 * Storage is the caller's (one node_t, the port's instance): no heap, no globals, no stdio.
 * node_ingest() and node_cycle() are bounded (one app_cycle() and a fixed number of frames).
 */
#ifndef ROV_NODE_NODE_H
#define ROV_NODE_NODE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "app/app.h"
#include "proto/e2e.h"
#include "proto/generated/rov_can_enums.h"
#include "store/pstore.h"

/* The DBC's value tables, generated (proto/generated/rov_can_enums.h):
 *   node_mode   = BoardHeartbeat.Mode     ROV_CAN_MODE_DISARMED ... ROV_CAN_MODE_FAILSAFE
 *   node_cause  = BoardHeartbeat.Cause    ROV_CAN_CAUSE_NONE ... ROV_CAN_CAUSE_INTERNAL
 *   node_table  = ParamSet/Get/Value.Table  ROV_CAN_TABLE_HSMC ... (ROV_CAN_TABLE_COUNT tables);
 *                 index i of table t is the i-th app parameter (app_param_info() order) whose
 *                 name starts with node_table_prefix(t), the table's name in lower case + "."
 *   ParamValue.Status (node_param_info/_write): ROV_CAN_STATUS_OK, _NOT_FOUND, _OUT_OF_RANGE,
 *                 _REFUSED_ARMED, _BAD_TABLE */
typedef rov_can_mode node_mode;
typedef rov_can_cause node_cause;
typedef rov_can_table node_table;

/* Results of node_ingest() (>= 0 used, < 0 dropped and counted); the error codes are the NODE
 * range of err/rov_err.h. */
#define NODE_OK 0             /**< frame accepted and used */
#define NODE_IGNORED 1        /**< a known frame the board does not consume (its own telemetry) */
#define NODE_EARG (-1102)     /**< NULL node or data with dlc > 0 (nothing counted) */
#define NODE_EUNKNOWN (-1103) /**< ID not in the DBC */
#define NODE_EDLC (-1104)     /**< DLC differs from the DBC's */
#define NODE_EE2E (-1105)     /**< E2E check rejected the frame */
#define NODE_EREFUSED (-1106) /**< valid command refused in this mode (counted in cmd_refused) */
#define NODE_ECONFIG (-1107)  /**< node_init: node_config out of range */

/** Frames queued for sending per cycle: ThrusterCmd + ThrusterCmd2 + BoardHeartbeat +
 *  5 telemetry (EstInnov goes on other cycles; none with telemetry_decim 1) ... */
#define NODE_TXQ_CYCLE 8u
/** ... and ParamValue replies waiting (a request beyond this gets no reply; tx_overflow). */
#define NODE_TXQ_REPLY 16u

typedef struct {
    uint32_t id;     /**< 11-bit identifier */
    uint8_t dlc;     /**< 0..8 */
    uint8_t data[8];
} node_frame;

typedef struct {
    float rate_hz;            /**< control rate, Hz (lockstep: t = TickCounter / rate_hz); 1..1000 */
    float host_timeout_s;     /**< HostHeartbeat older than this -> HOST_HEARTBEAT_TIMEOUT
                                   (0.2: the heartbeat comes every 50 ms, so one lost or
                                   corrupted frame never trips, and silence trips within
                                   205 ms and shows in the next BoardHeartbeat, < 300 ms) */
    float sensor_timeout_s;   /**< IMU (accel and gyro) older than this -> SENSOR_TIMEOUT (0.1) */
    float motor_timeout_s;    /**< any MotorStatusN older than this -> MOTOR_SILENT (0.1) */
    uint32_t heartbeat_decim; /**< BoardHeartbeat on cycles with index % decim == 0 (20 = 10 Hz);
                                   0 = never */
    uint32_t telemetry_decim; /**< Nav* and Ctrl* frames likewise (4 = 50 Hz), and one EstInnov
                                   row in turn half-way between (each row at 10 Hz; no EstInnov
                                   with 1, which leaves no cycle between); 0 = never */
    uint8_t stream_max_delta; /**< E2E max counter step of streams, 1..14 (2) */
    bool require_motors;      /**< motor-driver checks (arming, fault, silence) on (true) */
    /** The port's parameter store (initialised), for ParamSave / ParamReset; NULL: none (they
     *  are answered NO_STORE). The node never reads it: the port loads the set before
     *  node_init() (pstore_params_load()) and says how in param_source. */
    pstore_t *store;
    uint8_t param_source;     /**< PSTORE_SOURCE_*: BoardHeartbeat.ParamSource (DEFAULTS) */
    /* Identity (BoardInfo*, at node_init() and on BoardInfoReq), the port's build facts. */
    uint32_t fw_version;      /**< major << 16 | minor << 8 | patch (0) */
    uint32_t git_hash;        /**< first 8 hex digits of the commit (0) */
    uint32_t dbc_hash;        /**< first 32 bits of the DBC's SHA-256 (0) */
    const char *vehicle;      /**< vehicle name, up to NODE_VEHICLE_MAX bytes (NULL: "") */
} node_config;

/** Longest vehicle name BoardInfoName carries (3 pages of 6 bytes: "bluerov2_heavy"). */
#define NODE_VEHICLE_MAX 18u

/** Counters; all saturate at UINT32_MAX. */
typedef struct {
    uint32_t rx_frames;      /**< frames pushed into node_ingest() */
    uint32_t rx_used;        /**< accepted and used */
    uint32_t rx_ignored;     /**< known IDs the board does not consume */
    uint32_t rx_unknown_id;
    uint32_t rx_bad_dlc;
    uint32_t rx_e2e_errors;  /**< E2E rejections (all kinds) */
    uint32_t rx_dropped;     /**< unknown ID + bad DLC + E2E rejections */
    uint32_t rx_invalid;     /**< sensor frames with Valid = 0 (accepted, not fed) */
    uint32_t nonfinite;      /**< non-finite samples pushed by the port (node_push_*) */
    uint32_t cmd_refused;    /**< valid commands refused (arm not ready, wrong mode, ...) */
    uint32_t tx_frames;      /**< frames handed out by node_drain() */
    uint32_t tx_overflow;    /**< frames not queued because a TX queue was full */
    uint32_t cycles;
    uint32_t failsafes;      /**< entries into FAILSAFE */
    uint32_t degradations;   /**< entries into the degraded hold (DVL_LOST, HEADING_LOST) */
} node_diag;

/** Health summary, as reported in BoardHeartbeat. */
typedef struct {
    bool nav_ready;  /**< InsOk: INS aligned (app READY or TRACKING) and healthy */
    bool sensors_ok; /**< SensorsOk: IMU accel and gyro fresh */
    bool host_ok;    /**< HostOk: HostHeartbeat fresh */
    bool motors_ok;  /**< MotorsOk: the vehicle's drivers fresh with FaultFlags 0 and no other
                          driver heard (or not required) */
    bool params_ok;  /**< ParamsOk: the app runs on validated parameters */
} node_health;

/* One receiver per consumed E2E message (order private to node_rx.c). */
#define NODE_N_RX 24u

typedef struct {
    node_config cfg;
    app_params params; /**< the parameters the app runs on */
    app_t app;
    app_output out;    /**< the last cycle's app output */
    node_mode mode;
    node_cause cause;
    bool params_ok;
    e2e_rx rx[NODE_N_RX];
    e2e_tx tx_cmd;     /**< ThrusterCmd sender */
    e2e_tx tx_cmd2;    /**< ThrusterCmd2 sender (vehicles of more than four thrusters) */
    e2e_tx tx_est;     /**< EstInnov sender */
    uint8_t est_row;   /**< the next EstInnov row (ROV_CAN_EST_ROW_*) */
    /* freshness, on the port's clock */
    float t_now;
    float t_host, t_imu;
    bool have_host, have_imu;
    bool host_was_ok;
    float t_motor[ROV_MAX_THRUSTERS];    /**< last MotorStatusN of driver i+1, any driver id */
    bool have_motor[ROV_MAX_THRUSTERS];
    uint8_t motor_faults[ROV_MAX_THRUSTERS];
    uint8_t motor_fault_seen; /**< bit i: driver i+1 reported a fault since the last cycle */
    /* IMU halves waiting for each other */
    float acc_mps2[3], gyro_rps[3];
    bool acc_pending, gyro_pending;
    /* pending failsafe from the receive path, applied by the next cycle (and at once) */
    node_cause pending_cause;
    /* graceful degradation: DVL_LOST or HEADING_LOST while in the degraded HOLD, else NONE */
    node_cause degraded;
    /* trajectory bookkeeping */
    float track_end_s; /**< TrajStart.Duration: switch to HOLD at this time; < 0: never */
    uint32_t cycle_index;
    uint8_t hb_sequence;
    /* TX queues */
    node_frame txq_cycle[NODE_TXQ_CYCLE];
    uint8_t txq_cycle_len, txq_cycle_pos;
    node_frame txq_reply[NODE_TXQ_REPLY];
    uint8_t txq_reply_len, txq_reply_pos;
    node_diag diag;
    /* Trajectory commands are assembled here, not on the stack (a traj_config is ~400 B and
     * sits on the board's deepest call path: CAN frame -> TrajStart -> app). */
    traj_config traj_scratch;
} node_t;

/** Defaults: 200 Hz, host heartbeat time-out 200 ms, sensor and motor time-outs 100 ms,
 *  BoardHeartbeat every 20 cycles, telemetry every 4,
 *  stream_max_delta 2, motors required. NULL: nothing. */
void node_config_default(node_config *cfg);

/**
 * Sets up the node DISARMED with the app initialised from p (copied; p may be &n->params, the
 * parameters loaded in place, which are then kept) and controller kind; the
 * app tracks only when a host command starts it (node_ingest). cfg NULL = defaults.
 * @return NODE_OK, NODE_EARG (NULL n or p), NODE_ECONFIG (cfg out of range: the defaults are
 *         used), or app_init()'s code unchanged when it refused p (PARAM_ERANGE, CTRL_ERANGE,
 *         ...; see app_error_name()). On NODE_ECONFIG and an app code the node is usable: it
 *         stays DISARMED sending 0 V, ParamsOk = 0 after an app code.
 */
int node_init(node_t *n, const app_params *p, ctrl_kind kind, const node_config *cfg);

/** Name of a code of node_init(), node_ingest(), ... ("NODE_EE2E", app_error_name() for the
 *  app's and its modules' codes, "?" for any other), for messages. */
const char *node_error_name(int rc);

/**
 * One received frame at the port's time t_s (s, the clock of node_cycle; in lockstep the time
 * of the tick the frame belongs to). data holds dlc bytes (may be NULL when dlc is 0).
 * Sensor frames go to the app, MotorStatus to the motor checks, commands act at once (an ARM
 * while not ready, a mode request in the wrong mode, ... are refused), ParamSet/ParamGet queue
 * a ParamValue reply. O(1) except ParamSet/ParamGet (O(number of parameters)).
 * @return NODE_OK, NODE_IGNORED, or a negative NODE_E* code (frame dropped).
 */
int node_ingest(node_t *n, uint32_t id, const uint8_t *data, uint8_t dlc, float t_s);

/**
 * Sensor samples from a board-local source (or the CAN path, which ends here). A non-finite
 * value is counted and dropped; while ARMED/TRACKING/HOLD it is a NON_FINITE failsafe.
 */
void node_push_imu(node_t *n, const float gyro_rps[3], const float accel_mps2[3], float t_s);
void node_push_dvl(node_t *n, const float v_body_mps[3], bool valid, float t_s);
void node_push_depth(node_t *n, float depth_m, float t_s);
void node_push_heading(node_t *n, float psi_rad, float t_s);

/**
 * One control cycle at t_s: failsafe checks, app_cycle(), mode logic, then queues ThrusterCmd
 * and the telemetry due at this cycle's index (which then increments). Replaces the frames of
 * the previous cycle that were not drained (counted in tx_overflow).
 */
void node_cycle(node_t *n, float t_s);

/** Lockstep: node_cycle() at t = tick / rate_hz with the cycle index set to tick, so the
 *  decimations follow the host's TickCounter. */
void node_cycle_tick(node_t *n, uint32_t tick);

/**
 * Checks a HilTick frame (E2E) and decodes its TickCounter; for a lockstep port, which needs
 * the tick before it ingests the frames that precede it. Counts like node_ingest().
 * @return NODE_OK with *tick set, or a negative NODE_E* code.
 */
int node_hil_tick(node_t *n, const uint8_t *data, uint8_t dlc, uint32_t *tick);

/**
 * The node's ID of a received frame: the 11-bit ID as it is, or with bit 29 set for an
 * extended or remote frame (none of the DBC's), so that node_ingest() counts it as unknown.
 */
uint32_t node_rx_id(uint32_t id, bool extended, bool rtr);

/** Frames a lockstep port holds between two HilTicks (more are ingested at once). */
#define NODE_LOCKSTEP_MAX 64u

/** A lockstep port's receive buffer (the port's storage, node_lockstep_init() first). */
typedef struct {
    node_frame pending[NODE_LOCKSTEP_MAX]; /**< received since the last tick, IDs node_rx_id() */
    uint32_t n_pending;
    uint32_t overflow; /**< frames ingested at t_last_tick because the buffer was full */
    uint32_t ticks;    /**< cycles run */
    float t_last_tick; /**< s, time of the last tick (0 before the first) */
} node_lockstep;

void node_lockstep_init(node_lockstep *ls);

/** node_lockstep_frame(): a HilTick ran a cycle; drain the node now. */
#define NODE_LOCKSTEP_CYCLE 2

/**
 * Lockstep (the host's HilTick is the clock): one received frame, id from node_rx_id(). A
 * HilTick (checked by node_hil_tick()) ingests the frames held since the previous tick at its
 * time, tick / rate_hz, then runs node_cycle_tick(). Any other frame is held for the next
 * tick, or, with NODE_LOCKSTEP_MAX held, ingested at once at the last tick's time (counted).
 * @return NODE_LOCKSTEP_CYCLE (drain the cycle's frames), NODE_OK (held or ingested), or
 *         node_hil_tick()'s negative code for a bad tick (no cycle: the held frames wait for
 *         the next one), NODE_EARG for NULL n or ls or NULL data with dlc > 0.
 */
int node_lockstep_frame(node_t *n, node_lockstep *ls, uint32_t id, const uint8_t *data,
                        uint8_t dlc);

/**
 * Next frame to send: this cycle's frames first (ThrusterCmd, BoardHeartbeat, NavPosition,
 * NavAttitude, NavVelocity, CtrlTrackErr, CtrlSurface), then ParamValue replies in request
 * order. @return true with *out written, false when both queues are empty (or NULL).
 */
bool node_drain(node_t *n, node_frame *out);

/** The E2E-protected ThrusterCmd with Enable = 0 and 0 V (advances the sender's counter); for
 *  a port's shutdown path. Also forces the node to DISARMED (which may restart the app). */
void node_safe_frame(node_t *n, node_frame *out);

/** The same frame without touching the mode or the app: only the ThrusterCmd sender's counter
 *  advances. Small and bounded, for a fault handler whose node state may be corrupt. */
void node_zero_frame(node_t *n, node_frame *out);

/* ---- queries ---- */

node_mode node_get_mode(const node_t *n);
/** Latched cause (NONE until a failsafe since the last arm). */
node_cause node_get_cause(const node_t *n);
void node_get_health(const node_t *n, node_health *h);
/** True when an ARM would be accepted now (DISARMED and every health bit set):
 *  node_arm_reason() == ROV_CAN_ARM_REASON_NONE. */
bool node_arm_ready(const node_t *n);
/**
 * Why an ARM would be refused now: the first failing check in the order of the DBC's
 * ArmRefused.ArmReason table (NOT_DISARMED, PARAMS, NAV_NOT_READY, SENSORS, HOST,
 * MOTORS_MISSING, MOTORS_EXTRA, MOTOR_FAULT, APP_FAULT), ROV_CAN_ARM_REASON_NONE when it would
 * be accepted. missing / extra (may be NULL) receive the driver bitmasks of ArmRefused (bit i:
 * driver i+1): the vehicle's drivers not heard within node_config.motor_timeout_s, and drivers
 * heard that the vehicle does not have (both 0 when !require_motors). NULL n: NOT_DISARMED.
 */
rov_can_arm_reason node_arm_reason(const node_t *n, uint8_t *missing, uint8_t *extra);
/** Thrusters of the vehicle the node runs (the app parameters' count, 1..ROV_MAX_THRUSTERS;
 *  0 for NULL). */
uint32_t node_thruster_count(const node_t *n);
const node_diag *node_get_diag(const node_t *n);
/** Sum of the rejections of all receivers (BoardHeartbeat.E2eErrors, before saturation). */
uint32_t node_e2e_errors(const node_t *n);
/** The voltages of the last cycle's ThrusterCmd and ThrusterCmd2 (0 unless TRACKING/HOLD, and
 *  0 beyond the vehicle's count), V; ROV_MAX_THRUSTERS values. */
void node_get_volts(const node_t *n, float volts[ROV_MAX_THRUSTERS]);

/* ---- parameter service (also for a port's --set / --list-params) ---- */

/** Name prefix of a table ("hsmc.", ..., "app."), or NULL for t >= ROV_CAN_TABLE_COUNT. */
const char *node_table_prefix(uint32_t table);
/** Stable name -> (table, index). @return NODE_OK or NODE_EUNKNOWN (no table holds it). */
int node_param_lookup(const node_t *n, const char *name, uint8_t *table, uint8_t *index);
/**
 * (table, index) -> description and current value (any pointer may be NULL).
 * @return ROV_CAN_STATUS_OK, _NOT_FOUND or _BAD_TABLE.
 */
uint32_t node_param_info(const node_t *n, uint32_t table, uint32_t index, const char **name,
                         const char **unit, float *value, float *min, float *max);
/**
 * The write of ParamSet: only while DISARMED, only within range; the app is reconfigured
 * (app_set_params).
 * @return a ROV_CAN_STATUS_* value; *now (if not NULL) receives the value the board now holds.
 */
uint32_t node_param_write(node_t *n, uint32_t table, uint32_t index, float value, float *now);

#endif /* ROV_NODE_NODE_H */
