/**
 * @file app.h
 * @brief The firmware application: one control cycle from sensor samples to four armature
 *        voltages (paper Figs. 2 and 5): INS + KF -> trajectory -> controller -> thrust
 *        allocation -> voltage map.
 *
 * Port-independent: a port (SIL, Linux board, STM32) pushes sensor samples as they arrive,
 * calls app_cycle() at the control rate with its clock, and writes the voltages out. A cycle is
 * two steps, app_navigate() (INS, time-outs, alignment) then app_control() (trajectory,
 * controller, allocation, voltages) on a given state; app_cycle() gives the control step the
 * estimate. A caller may give it another state (the SIL's truth-feedback ablation composes
 * the two steps itself); the app itself only sees what a board sees.
 *
 * Start-up: the app aligns the INS from a static period (levelling from the accelerometer,
 * heading from the magnetometer, depth from the pressure sensor; at least app.align_s and
 * ins.align_samples IMU samples) with the thrusters at 0 V, then waits in APP_MODE_READY for
 * app_start() or app_start_at(): on the board a command from the host (core/node), in the
 * SIL the port's own call as soon as the app is ready.
 *
 * Guards (issue 4, item 6): a non-finite value anywhere in a cycle gives 0 V on every thruster
 * and latches APP_FAULT_NONFINITE; the app then stays at 0 V until app_init() again.
 *
 * Storage is the caller's (one app_t, typically the port's single instance). No allocation;
 * app_cycle() is bounded: at most APP_IMU_FIFO INS predictions and one update per aiding sensor.
 */
#ifndef ROV_APP_APP_H
#define ROV_APP_APP_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "control/alloc.h"
#include "control/ctrl.h"
#include "control/thrmap.h"
#include "control/traj.h"
#include "nav/ins.h"
#include "param/param.h"

/** IMU samples buffered between two cycles (the IMU and the loop both run at ~200 Hz). */
#define APP_IMU_FIFO 8

typedef struct {
    float align_s;          /**< app.align_s: static alignment time before tracking, s */
    float sensor_timeout_s; /**< app.sensor_timeout_s: no IMU for this long -> 0 V + fault, s */
    float max_imu_dt_s;     /**< app.max_imu_dt_s: larger IMU gaps are clamped, s */
    float rate_lpf_hz;      /**< app.rate_lpf_hz: first-order low-pass on the body rates the
                                 controller sees (gyro noise would otherwise go straight into
                                 the yaw derivative term); 0 = off, Hz */
    float vel_lpf_hz;       /**< app.vel_lpf_hz: same on the body velocities; 0 = off, Hz */
    float brake_s;          /**< app.brake_s: degraded hold (app_set_horizontal_off): the
                                 horizontal position is still held on the estimate (braking
                                 on the dead-reckoned velocity) until the dead reckoning is
                                 this old, counted from the last valid DVL sample, before the
                                 surge and sway forces go to 0; 0 = at once, s */
} app_config;

/** Every tunable of the firmware, each reachable by its stable name. */
typedef struct {
    app_config app;
    ins_config ins;
    traj_config traj;
    ctrl_config ctrl;
    alloc_config alloc;
    thrmap_config thrmap;
} app_params;

typedef enum {
    APP_MODE_ALIGNING = 0, /**< collecting the static alignment; outputs 0 V */
    APP_MODE_TRACKING = 1, /**< following the trajectory */
    APP_MODE_FAULT = 2,    /**< latched fault; outputs 0 V */
    APP_MODE_READY = 3     /**< aligned, navigating, waiting for app_start(); outputs 0 V */
} app_mode;

/* Error codes: the APP range of err/rov_err.h. app_init() and friends return these or, unchanged,
 * the code of the module that refused (PARAM_ERANGE, CTRL_ERANGE, ...). */
#define APP_ENOTREADY (-1001) /**< app_start*(): the INS is not aligned yet, or APP_MODE_FAULT */
#define APP_ETRACKING (-1002) /**< app_set_params() while APP_MODE_TRACKING */

#define APP_FAULT_NONFINITE 0x1u   /**< a non-finite value in the cycle */
#define APP_FAULT_IMU_TIMEOUT 0x2u /**< no IMU sample for app.sensor_timeout_s */
#define APP_FAULT_INS 0x4u         /**< INS reported unhealthy (informational, not latched) */
#define APP_FAULT_CTRL 0x8u        /**< controller latched its error flag */

typedef struct {
    float volts[ROV_MAX_THRUSTERS];    /**< armature voltage commands, V, in [-vmax, vmax];
                                            0 beyond the vehicle's thruster count */
    float thrust_n[ROV_MAX_THRUSTERS]; /**< allocated thrust demands, N (0 beyond the count) */
    float tau[6];       /**< commanded body force (Eq. 35), N and N m */
    traj_ref ref;       /**< reference at this cycle */
    ins_output nav;     /**< navigation estimate at this cycle */
    ctrl_output ctrl;   /**< controller diagnostics (sliding surfaces, flags) */
    alloc_result alloc; /**< allocation result (scale, unallocated force) */
    uint32_t mode;      /**< app_mode */
    uint32_t faults;    /**< APP_FAULT_* bits */
} app_output;

typedef struct {
    app_params p;
    ctrl_kind kind;
    ins_t ins;
    traj_t traj;
    ctrl_t ctrl;
    alloc_t alloc;
    thrmap_t thrmap;
    /* mailboxes filled by the port between cycles */
    ins_imu_sample imu[APP_IMU_FIFO];
    float imu_t[APP_IMU_FIFO];
    uint32_t imu_count;
    uint32_t imu_dropped;
    float dvl[3];
    bool dvl_pending;
    float depth_m;
    bool depth_pending;
    bool have_depth;
    float heading_rad;
    bool heading_pending;
    bool have_heading;
    /* state */
    app_mode mode;
    uint32_t faults;
    float t_first_imu;
    float t_last_imu;
    bool have_imu;
    float t_track0;
    float t_last_cycle;
    bool have_cycle;
    bool aligned;
    float nu_filt[6]; /* controller's low-passed nu (app.rate_lpf_hz, app.vel_lpf_hz) */
    bool nu_filt_init;
    float cycle_dt; /* time since the previous cycle (app_navigate), for app_control */
    float t_last_dvl; /* arrival of the last valid DVL sample (app_push_dvl) */
    bool have_dvl;
    bool horiz_off;    /* app_set_horizontal_off(): the degraded hold is on */
    float t_horiz_off; /* the dead reckoning's start then: surge and sway zeroed app.brake_s
                          later */
} app_t;

/** Defaults of every module (the paper's helix, the documented gains, the image's vehicle and
 *  its [gains]). */
void app_params_default(app_params *p);
/** Replaces the vehicle-derived parts of p (allocation layout, thruster map, controlled DOFs,
 *  the controller gains: compiled defaults, then the vehicle's [gains]) by vehicle v's
 *  (docs/vehicles.md). PARAM_OK; PARAM_EARG for NULL; the ALLOC_ or THRMAP_ code when v does
 *  not fit (p unchanged); the PARAM_ code of a [gains] entry the firmware refuses (p then
 *  holds the entries before it). */
int app_params_from_vehicle(app_params *p, const vehicle_desc *v);
/** Sets a parameter by stable name ("hsmc.kd.x", "ins.dvl_sigma_mps", "app.align_s", ...).
 *  Returns PARAM_OK, PARAM_ENOTFOUND or PARAM_ERANGE (value unchanged). */
int app_param_set(app_params *p, const char *name, float value);
int app_param_get(const app_params *p, const char *name, float *value);
/** Number of named parameters, and the i-th one (name, unit, value); for --list-params and the
 *  CAN parameter service. Returns PARAM_OK or PARAM_ENOTFOUND for i out of range. */
size_t app_param_count(void);
int app_param_info(const app_params *p, size_t i, const char **name, const char **unit,
                   float *value, float *min, float *max);

/** Initialises every module from p (validated); returns 0 or, unchanged, the negative code of
 *  the first module that refused (PARAM_ERANGE for a value outside its table range, then
 *  INS_*, TRAJ_*, CTRL_*, ALLOC_*, THRMAP_* for a combination the module refuses). */
int app_init(app_t *a, const app_params *p, ctrl_kind kind);

/** Sensor samples, as they arrive; t_s is the port's clock at arrival. Non-finite samples are
 *  passed on to the INS, which rejects and counts them. */
void app_push_imu(app_t *a, const ins_imu_sample *imu, float t_s);
void app_push_dvl(app_t *a, const float v_body_mps[3], bool valid, float t_s);
void app_push_depth(app_t *a, float depth_m, float t_s);
void app_push_heading(app_t *a, float psi_rad, float t_s);

/** Starts (or restarts) the configured trajectory at the current estimate, at time t_s: the
 *  trajectory's t0 and the controller's t0 are re-armed (issue 4: s_d, integrators). Returns 0,
 *  or APP_ENOTREADY if the INS is not aligned yet or the app is in APP_MODE_FAULT. */
int app_start(app_t *a, float t_s);
/** app_start() with the trajectory anchored at pose eta0 (NED m, rad) instead of the estimate,
 *  e.g. the SIL's true pose when the controller runs on truth. */
int app_start_at(app_t *a, float t_s, const float eta0[6]);
/** Replaces the trajectory (e.g. a command from the host) and starts it like app_start().
 *  Returns 0, a traj_init() error (c refused, old trajectory kept), or APP_ENOTREADY as above. */
int app_start_trajectory(app_t *a, const traj_config *c, float t_s);
/** Stops tracking: back to APP_MODE_READY (0 V) if aligned. Never leaves APP_MODE_FAULT.
 *  Clears app_set_horizontal_off(). */
void app_stop(app_t *a);
/** Graceful degradation (the node's DVL_LOST / HEADING_LOST hold, docs/protocol.md): with
 *  off = true at time t_s the controller keeps holding the current reference (the node's HOLD
 *  at the pose of that moment) on all axes, so the vehicle is braked to rest on the estimate
 *  while its dead-reckoned velocity is still good: until app.brake_s after t0 = t_s, or after
 *  the last valid DVL sample when that is older (a DVL that timed out: its dead reckoning
 *  started then; no valid sample ever: no braking). From t0 + app.brake_s on the surge and
 *  sway forces (tau X, Y) are set to 0 before the allocation, so the thrusters hold depth and
 *  heading only and the vehicle does not chase a drifting dead-reckoned horizontal position.
 *  The controller still runs on all axes. A second call with off = true keeps the first t0;
 *  off = false clears it. NULL: nothing. */
void app_set_horizontal_off(app_t *a, bool off, float t_s);
/** True while app_set_horizontal_off() zeroes the surge and sway forces at time t_s (set and
 *  app.brake_s elapsed since its t0). NULL: false. */
bool app_horizontal_zeroed(const app_t *a, float t_s);
/** Replaces the parameters of an app that is not tracking (the board's parameter service).
 *  When the ins.* and app.* sections are unchanged and the app is not in APP_MODE_FAULT, the
 *  trajectory, controller, allocation and voltage map are re-initialised and the INS keeps its
 *  alignment; otherwise the whole app restarts (app_init(), a new alignment). Returns 0,
 *  APP_ETRACKING while APP_MODE_TRACKING (nothing changed), or a module's code as app_init()
 *  (the app then runs on its previous parameters, its trajectory, controller, allocation and
 *  voltage map initialised again from them, as a successful call would have; except after a
 *  failed full restart: call app_init() again). */
int app_set_params(app_t *a, const app_params *p);
/** Selects the controller (takes effect at the next app_start()). Returns 0 or ctrl_init()'s
 *  negative error. */
int app_set_controller(app_t *a, ctrl_kind kind);

/** Name of a code app_init() and friends return ("CTRL_ERANGE", "OK" for 0, "?" for any other),
 *  for messages; err/rov_err.h's rov_err_module() gives its module. */
const char *app_error_name(int rc);

/**
 * Navigation step of a cycle at the port's time t_s: the INS takes the samples pushed since
 * the last cycle, the IMU time-out and the end of alignment (ALIGNING -> READY) are checked.
 * out is cleared and receives the estimate (out->nav), mode and faults; 0 V until
 * app_control().
 */
void app_navigate(app_t *a, float t_s, app_output *out);

/**
 * Control step of the same cycle (after app_navigate() with the same t_s and out), on the
 * state eta (NED m, rad) and nu (body m/s, rad/s): while APP_MODE_TRACKING the reference, the
 * controller (on nu low-passed per app.rate_lpf_hz / app.vel_lpf_hz), the allocation and the
 * voltage map; 0 V otherwise. A non-finite state or output latches APP_FAULT_NONFINITE.
 * Always writes finite voltages to out.
 */
void app_control(app_t *a, float t_s, const float eta[6], const float nu[6], app_output *out);

/** One control cycle: app_navigate(), then app_control() on the estimate out->nav. */
void app_cycle(app_t *a, float t_s, app_output *out);

#endif /* ROV_APP_APP_H */
