/**
 * @file node_internal.h
 * @brief Private to core/node: what the node's files share. node.c holds set-up, the control
 *        cycle and the queries; node_rx.c the receive path (checks, sensors, motor status);
 *        node_modes.c the modes, arming, commands and failsafe checks; node_params.c the
 *        parameter service; node_tx.c the frames sent; node_lockstep.c the port glue (ID
 *        mapping, lockstep buffer). The API is node.h; nothing here is.
 */
#ifndef ROV_NODE_NODE_INTERNAL_H
#define ROV_NODE_NODE_INTERNAL_H

#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "math/clampf.h"
#include "math/finite.h"
#include "node/node.h"

static inline void node_sat_inc(uint32_t *c)
{
    if (*c < UINT32_MAX) {
        ++*c;
    }
}

/* v clamped to [lo, hi]; a non-finite v gives 0. */
static inline float node_sat(float v, float lo, float hi)
{
    if (!isfinite(v)) {
        return 0.0f;
    }
    return clampf(v, lo, hi);
}

/* Float rounding margin of the time-outs: ages are differences of float times (t = k / 200
 * in lockstep), so exactly 100 ms can come out a few ulp above 0.1 s. Well below one cycle. */
#define NODE_TIME_EPS_S 1e-3f

/* Fresh when seen and at most timeout old; NaN ages (non-finite clocks) are stale. */
static inline bool node_fresh(bool have, float t_last, float now, float timeout)
{
    return have && (now - t_last) <= timeout + NODE_TIME_EPS_S;
}

/* The HostHeartbeat receiver's smallest counter step accepted: three heartbeats lost in a row
 * (the 200 ms host time-out at 20 Hz) still let the fourth through. The heartbeat carries no
 * data to put in sequence; the counter only has to prove the host is alive and not repeating. */
#define NODE_HB_MAX_DELTA 4u

/* node_rx.c */
/** The receivers of the consumed messages, from the codec's table (node_init). */
void node_rx_setup(node_t *n);
/** Every receiver accepts its next frame (the host heartbeat went stale). */
void node_rx_resync_all(node_t *n);

/* node_modes.c */
bool node_mode_active(node_mode m); /**< ARMED, TRACKING or HOLD */
/** Enters FAILSAFE with cause c (latched) unless already there; the app stops. */
void node_enter_failsafe(node_t *n, node_cause c);
/** To DISARMED; a faulted app is restarted (the INS aligns again). */
void node_disarm(node_t *n);
/** (Re)starts the app on n->params; ParamsOk follows the result. */
void node_app_restart(node_t *n);
/** HOLD at the pose estimated now. @return NODE_OK or NODE_EREFUSED. */
int node_hold_here(node_t *n);
/* Command frames (E2E already checked): NODE_OK or NODE_EREFUSED. */
int node_on_arm(node_t *n, const uint8_t *d, uint8_t dlc);
int node_on_mode(node_t *n, const uint8_t *d, uint8_t dlc);
int node_on_controller(node_t *n, const uint8_t *d, uint8_t dlc);
int node_on_traj(node_t *n, const uint8_t *d, uint8_t dlc);
/** The first failsafe condition that holds while active, or ROV_CAN_CAUSE_NONE. */
node_cause node_failsafe_check(node_t *n, float t_s);
/** DVL_LOST or HEADING_LOST when the INS has isolated or timed out that sensor, else NONE. */
node_cause node_degrade_check(const node_t *n);
/** Enters the degraded hold (node.h "Modes") with cause c; FAILSAFE INTERNAL if the hold
 *  cannot start. */
void node_degrade(node_t *n, node_cause c);

/* node_params.c: ParamSet / ParamGet, each queues a ParamValue reply; NODE_OK. */
int node_on_param_set(node_t *n, const uint8_t *d, uint8_t dlc);
int node_on_param_get(node_t *n, const uint8_t *d, uint8_t dlc);

/* node_tx.c */
/** Appends a frame to this cycle's queue (full: counted in tx_overflow). */
void node_queue_cycle(node_t *n, uint32_t id, const uint8_t *data, uint8_t dlc);
/** Appends a ParamValue reply (full: counted in tx_overflow). */
void node_queue_reply(node_t *n, uint32_t table, uint32_t status, uint32_t index, float value);
/* Any reply frame (ParamValue, ParamStoreResult) into the reply queue. */
void node_queue_reply_frame(node_t *n, uint32_t id, const uint8_t *data, uint8_t dlc);
/* node_store.c: ParamSave / ParamReset, each answered by ParamStoreResult; NODE_OK or
 * NODE_EREFUSED (not DISARMED). */
int node_on_param_save(node_t *n);
int node_on_param_reset(node_t *n);
/* node_store.c: BoardInfoVersion, BoardInfoHashes, BoardInfoName pages into the reply queue. */
void node_queue_board_info(node_t *n);
/** Frame k of the thruster commands, E2E-protected, voltages saturated to the DBC range:
 *  k = 0 ThrusterCmd (volts[0..3]), k = 1 ThrusterCmd2 (volts[4..7]). */
void node_thruster_frame(node_t *n, unsigned k, bool enable,
                         const float volts[ROV_MAX_THRUSTERS], node_frame *f);
/** This cycle's thruster commands: ThrusterCmd, and ThrusterCmd2 for more than four. */
void node_queue_thrusters(node_t *n, bool enable, const float volts[ROV_MAX_THRUSTERS]);
/** The next EstInnov row (ROV_CAN_EST_ROW_*, in turn) from ins_get_sensor_status(). */
void node_queue_est(node_t *n);
/** An ArmRefused reply (node_arm_reason()) into the reply queue. */
void node_queue_arm_refused(node_t *n, rov_can_arm_reason reason, uint8_t missing,
                            uint8_t extra);
void node_queue_heartbeat(node_t *n);
/** NavPosition, NavAttitude, NavVelocity, CtrlTrackErr, CtrlSurface of the last output. */
void node_queue_telemetry(node_t *n);

#endif /* ROV_NODE_NODE_INTERNAL_H */
