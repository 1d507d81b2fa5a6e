/**
 * @file can_timing.h
 * @brief bxCAN bit timing (RM0090 32.7.7): one bit = 1 + BS1 + BS2 time quanta,
 *        tq = BRP / f_pclk; sample point at (1 + BS1) / (1 + BS1 + BS2).
 *
 * Portable C99, no register access: the on-target tests check it directly.
 */
#ifndef ROV_CAN_TIMING_H
#define ROV_CAN_TIMING_H

#include <stdint.h>

typedef struct {
    uint32_t brp; /**< prescaler, 1..1024 */
    uint32_t bs1; /**< tq, 1..16 */
    uint32_t bs2; /**< tq, 1..8 */
    uint32_t sjw; /**< tq, 1..4 (min(4, bs2)) */
    uint32_t sample_permille; /**< sample point, 1/1000 of the bit */
} can_timing;

#define CAN_TIMING_OK 0
#define CAN_TIMING_EARG (-2)    /**< NULL, zero clock or rate, rate above 1 Mbit/s */
#define CAN_TIMING_ENOEXACT (-3) /**< no exact divider of pclk gives this rate */

/**
 * The exact timing for bitrate at pclk_hz whose sample point is nearest 875 permille (CiA 301's
 * recommendation; ties go to more quanta per bit). 42 MHz, 1 Mbit/s: BRP 3, BS1 11, BS2 2,
 * sample point 857 permille. O(25) iterations.
 */
int can_timing_compute(uint32_t pclk_hz, uint32_t bitrate, can_timing *out);

/** The BTR register value of t (SJW, TS2, TS1, BRP fields; no loopback/silent bits). */
uint32_t can_timing_btr(const can_timing *t);

#endif /* ROV_CAN_TIMING_H */
