/**
 * @file e2e.h
 * @brief End-to-end protection of classic CAN frames after AUTOSAR E2E profile 11.
 *
 * Layout (profile 11 defaults, DataIDMode BOTH; the DBC declares it as the signals E2eCrc and
 * E2eCounter, and tools/gen_can_meta.py, run by tools/gen_can_codec.sh, refuses a DBC that
 * puts them elsewhere):
 *   byte 0        CRC-8 SAE J1850 (poly 0x1D, init 0xFF, xorout 0xFF) over
 *                 [data ID low byte, data ID high byte, payload bytes 1 .. dlc-1]
 *   byte 1 [3:0]  alive counter 0..14, +1 per sent frame, 14 wraps to 0 (15 is never sent)
 * The 16-bit data ID is implicit (never on the bus); each message has its own, so a frame of one
 * message cannot pass for another. The IDs live in the DBC (attribute E2EDataID) and reach C
 * through the generated proto/generated/rov_can_meta.h (ROV_CAN_<MSG>_E2E_DATA_ID, written by
 * tools/gen_can_meta.py).
 *
 * Receiver (per message, one e2e_rx each): a frame is accepted when its CRC matches and its
 * counter advanced by 1..max_delta since the last accepted frame (the first frame after init or
 * after a resync is accepted on its CRC alone). Rejected: wrong CRC (corrupted, or wrong message),
 * counter 15, counter unchanged (repeated), counter jump > max_delta (lost frames / wrong
 * sequence; the receiver resynchronises to it, so the next consecutive frame is accepted).
 * With max_delta = 1 every loss makes the frame after it rejected; larger values accept it and
 * count the lost frames.
 *
 * Portable C99: no heap, no I/O, no globals. All functions are O(dlc).
 */
#ifndef ROV_PROTO_E2E_H
#define ROV_PROTO_E2E_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define E2E_COUNTER_MAX 14u
/** Smallest frame that can carry the header (CRC byte + counter nibble). */
#define E2E_MIN_DLC 2u
#define E2E_MAX_DLC 8u

/* Results of e2e_check(): >= 0 accepted, < 0 rejected (and counted). */
#define E2E_OK 0            /**< counter advanced by exactly 1 */
#define E2E_OK_SOME_LOST 1  /**< counter advanced by 2..max_delta: accepted, losses counted */
#define E2E_OK_INITIAL 2    /**< first frame after init or resync */
#define E2E_EARG (-302)     /**< NULL pointer (nothing counted) */
#define E2E_ELENGTH (-303)  /**< dlc outside [E2E_MIN_DLC, E2E_MAX_DLC] or not the expected one */
#define E2E_ECRC (-304)     /**< CRC mismatch: corrupted frame or foreign data ID */
#define E2E_ECOUNTER (-305) /**< counter value 15 (never sent) */
#define E2E_EREPEATED (-306) /**< same counter as the last accepted frame */
#define E2E_ESEQUENCE (-307) /**< counter jumped by more than max_delta: resynchronised */

/** Sender state: one per transmitted message. */
typedef struct {
    uint16_t data_id;
    uint8_t counter; /**< counter the next protected frame carries, 0..14 */
} e2e_tx;

/** Failure and success counts of one receiver; all saturate at UINT32_MAX. */
typedef struct {
    uint32_t ok;             /**< accepted frames (all three accepting results) */
    uint32_t lost;           /**< frames inferred lost from counter gaps (accepted or not) */
    uint32_t crc_errors;
    uint32_t length_errors;
    uint32_t counter_errors; /**< counter value 15 */
    uint32_t repeated;
    uint32_t wrong_sequence;
} e2e_counters;

/** Receiver state: one per received message. */
typedef struct {
    uint16_t data_id;
    uint8_t dlc;       /**< expected DLC (2..8) */
    uint8_t max_delta; /**< largest accepted counter step, 1..14 */
    uint8_t last_counter;
    bool synced;       /**< false until the first frame with a good CRC */
    e2e_counters counters;
} e2e_rx;

/**
 * CRC-8 SAE J1850 of len bytes (init 0xFF, xorout 0xFF; check value of "123456789" is 0x4B).
 * data may be NULL only when len is 0. Cannot fail.
 */
uint8_t e2e_crc8_sae_j1850(const uint8_t *data, size_t len);

/**
 * The profile 11 CRC of a frame: over the data ID (low, high byte) and frame[1 .. dlc-1].
 * frame must hold dlc bytes; dlc < 1 gives the CRC of the data ID alone.
 */
uint8_t e2e_frame_crc(uint16_t data_id, const uint8_t *frame, size_t dlc);

/** Sets up a sender whose first frame carries counter 0. NULL tx: nothing happens. */
void e2e_tx_init(e2e_tx *tx, uint16_t data_id);

/**
 * Protects a packed frame in place: writes the counter into the low nibble of frame[1] (the high
 * nibble, payload, is kept), then the CRC into frame[0], then advances the counter.
 * Call it after packing the payload with the generated codec.
 * @return the counter written (0..14), E2E_EARG on NULL, E2E_ELENGTH if dlc is outside 2..8
 *         (the frame and the state are then unchanged).
 */
int e2e_protect(e2e_tx *tx, uint8_t *frame, size_t dlc);

/**
 * Sets up a receiver. max_delta is clamped to 1..14. NULL rx: nothing happens.
 * dlc is the message's DLC from the DBC; frames of any other length are rejected.
 */
void e2e_rx_init(e2e_rx *rx, uint16_t data_id, uint8_t dlc, uint8_t max_delta);

/**
 * Checks a received frame and updates the receiver (see the file comment).
 * @return E2E_OK, E2E_OK_SOME_LOST, E2E_OK_INITIAL (accept) or a negative E2E_E* (drop).
 *         E2E_EARG on NULL rx or frame, without counting.
 */
int e2e_check(e2e_rx *rx, const uint8_t *frame, size_t dlc);

/** True for the results that mean "use this frame". */
bool e2e_accepted(int result);

/** Forget the sequence (e.g. after a bus-off): the next frame with a good CRC is accepted. */
void e2e_rx_resync(e2e_rx *rx);

#endif /* ROV_PROTO_E2E_H */
