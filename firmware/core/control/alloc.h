/**
 * @file alloc.h
 * @brief Thrust allocation for 1..ROV_MAX_THRUSTERS thrusters of any full-rank geometry
 *        (paper Eq. 9 in its general form): body tau -> thruster forces.
 *
 * Thruster i has a position r_i (m, body frame) and a unit thrust axis a_i; its column of B
 * (6 x n) is [a_i; r_i x a_i], which for the Kaxan layout (T1, T2 surge, T3 sway, T4 heave) is
 * exactly Eq. 9. The count n and the allocated DOFs (dof_mask: X, Y, Z, N, or all six) come
 * from the vehicle (alloc_config_from_vehicle); the DOFs that are not allocated are left to
 * the restoring moment, and whatever they get (and whatever was demanded of them) is reported
 * in alloc_result.unallocated. With Bc the m allocated rows of B (m = 4 or 6) and
 * W = diag(weight):
 *
 * 1. Unsaturated: the weighted minimum-norm solution T = W^-1 Bc^T (Bc W^-1 Bc^T)^-1 tau_c,
 *    precomputed at init as an n x m matrix (square Bc: Bc^-1 whatever the weights). When every
 *    thruster is inside [fmin_i, fmax_i] this is the answer.
 * 2. Saturated: redistribution by priority. T is the solution of the box-constrained weighted
 *    least-squares problem
 *        min  sum_r p_r (Bc T - tau_c)_r^2 + ALLOC_REG_EPS * mean(p) sum_i T_i^2 / weight_i
 *        s.t. fmin_i <= T_i <= fmax_i,
 *    with p_r = ALLOC_PRIO_WEIGHT for heave, roll, pitch and yaw (Z, K, M, N) and 1 for surge
 *    and sway (X, Y): a thruster that saturates is held at its limit and the others take over
 *    what they can, heave and yaw (and the attitude) being served before surge and sway. Solved
 *    exactly by a primal active-set method (at most ALLOC_MAX_ITER steps, from T = 0), each
 *    step one Cholesky factorisation of at most n x n.
 *
 * sat_mask: the DOFs (bit i = eta index i, as in ctrl.h) with a non-zero demand that the
 * result misses by more than 1 % of it (plus 1e-3); scale: 1 unsaturated, else the fraction of
 * tau_c achieved along its own direction, (tau_c . Bc T) / |tau_c|^2 clipped to [0, 1].
 *
 * alloc_solve is O(n m) unsaturated, O(ALLOC_MAX_ITER n^3) saturated; no allocation.
 * A non-finite tau gives zero thrust, error_flags = ALLOC_ERR_INPUT and the full tau (its finite
 * components, 0 otherwise) as unallocated.
 */
#ifndef ROV_CONTROL_ALLOC_H
#define ROV_CONTROL_ALLOC_H

#include <stdint.h>

#include "param/param.h"
#include "vehicle/vehicle.h"

/** Relative weight of the heave, roll, pitch and yaw residual against surge and sway when
 *  thrusters saturate (file comment, step 2). */
#define ALLOC_PRIO_WEIGHT 10000.0f
/** Tikhonov term of the saturated problem, relative to the mean row weight (makes the solution
 *  unique when n > m and keeps the float32 factorisations well conditioned, cond(H) ~ 1e4). */
#define ALLOC_REG_EPS 1e-4f
/** Bound on the active-set steps of the saturated problem (each adds or frees a bound). */
#define ALLOC_MAX_ITER (4 * ROV_MAX_THRUSTERS)

#define ALLOC_OK 0
#define ALLOC_EARG (-801)
/** A value out of range or not finite (weights > 0, fmin < 0 < fmax, axes of unit length). */
#define ALLOC_ERANGE (-802)
/** Bc W^-1 Bc^T is (numerically) singular: the layout cannot produce the allocated DOFs. */
#define ALLOC_ERANK (-803)

#define ALLOC_ERR_INPUT (1u << 0)

/** Slots 0..n_thrusters-1 are used (and validated); the others are ignored. */
typedef struct {
    float pos_m[ROV_MAX_THRUSTERS][3]; /**< positions, body frame, m: "alloc.t1.x" .. "alloc.t8.z" */
    float fmax_n[ROV_MAX_THRUSTERS];   /**< largest forward thrust, N: "alloc.t1.fmax" */
    float fmin_n[ROV_MAX_THRUSTERS];   /**< largest reverse thrust (negative), N: "alloc.t1.fmin" */
    float weight[ROV_MAX_THRUSTERS];   /**< cost weight (> 0): "alloc.t1.weight" */
    float axis[ROV_MAX_THRUSTERS][3];  /**< unit thrust axes: "alloc.t1.ax" .. "alloc.t8.az" */
    uint32_t n_thrusters; /**< 1..ROV_MAX_THRUSTERS, the vehicle's (not a named parameter) */
    uint32_t dof_mask;    /**< allocated DOFs, bit i = eta index i: X Y Z N (0x27) or all (0x3f) */
} alloc_config;

/** Precomputed allocator. Caller-owned; treat members as private. */
typedef struct {
    alloc_config cfg;
    uint32_t m;                          /**< allocated rows (4 or 6) */
    int rows[6];                         /**< their indices in tau */
    float b[6][ROV_MAX_THRUSTERS];       /**< B (Eq. 9) */
    float pinv[ROV_MAX_THRUSTERS][6];    /**< weighted pseudo-inverse on the allocated rows */
    /* Scratch of the saturated problem (here, not on the stack: the board's stack budget). */
    float qp_f[ROV_MAX_THRUSTERS * ROV_MAX_THRUSTERS];
    float qp_g[ROV_MAX_THRUSTERS];
    float qp_p[6];
    float qp_reg;
    /* The QP's H, which depends on the configuration only: formed once by alloc_init (forming
     * its entries from b when needed was ~3.5k of the 8-thruster board cycle's instructions). */
    float qp_hm[ROV_MAX_THRUSTERS][ROV_MAX_THRUSTERS];
} alloc_t;

typedef struct {
    float thrust_n[ROV_MAX_THRUSTERS]; /**< per thruster, N (0 beyond n_thrusters) */
    float unallocated[6];    /**< tau - B thrust, N and N m */
    float scale;             /**< 1 when feasible; the applied factor (0, 1) when saturated */
    uint32_t sat_mask;       /**< DOF bits (eta indices) with a non-zero demand that was missed */
    uint32_t error_flags;    /**< ALLOC_ERR_* for this call */
} alloc_result;

/** "alloc.*" table. Never NULL. */
const param_table *alloc_param_table(void);
/** The image's vehicle (vehicle_default(), Kaxan unless built with ROV_VEHICLE): its thruster
 *  positions, axes and steady-state thrust limits, weights 1 (alloc_config_from_vehicle).
 *  NULL c: nothing. */
void alloc_config_default(alloc_config *c);
/** c = vehicle v's layout (count, positions, unit axes, fmax/fmin of the file's actuator,
 *  controlled DOFs), weights 1; unused slots get harmless in-range values. ALLOC_OK;
 *  ALLOC_EARG for NULL; ALLOC_ERANGE for a count outside 1..ROV_MAX_THRUSTERS (c unchanged). */
int alloc_config_from_vehicle(alloc_config *c, const vehicle_desc *v);
/** Validates (the used slots against the table ranges, unit axes, the count, dof_mask one of
 *  the two sets, n >= m), builds B and the pseudo-inverse. ALLOC_OK, ALLOC_EARG, ALLOC_ERANGE,
 *  ALLOC_ERANK (a left unchanged on error). */
int alloc_init(alloc_t *a, const alloc_config *c);
/** Allocates tau (body frame, 6) into out. Never fails; see the file comment for bad input.
 *  Uses a's scratch: one call at a time per allocator. */
void alloc_solve(alloc_t *a, const float tau[6], alloc_result *out);
/** tau_out = B thrust (6) from the n_thrusters values of thrust_n, for tests and diagnostics. */
void alloc_forward(const alloc_t *a, const float *thrust_n, float tau_out[6]);
/** Number of thrusters of an initialised allocator (0 for NULL). */
uint32_t alloc_thruster_count(const alloc_t *a);
/**
 * A note for a parameter that is accepted but has no effect with the image's vehicle
 * (vehicle_default()), NULL otherwise (also for NULL): "alloc.tN.*" of a slot beyond its
 * thruster count, and, while its allocation is square (as many thrusters as allocated DOFs),
 * every "alloc.tN.weight" (the weighted pseudo-inverse of an invertible square Bc is Bc^-1
 * whatever W). Listings (rov_sil / rov_board --list-params) print it next to the name.
 */
const char *alloc_param_note(const char *name);

#endif /* ROV_CONTROL_ALLOC_H */
