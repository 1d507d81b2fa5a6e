/**
 * @file can_codec.h
 * @brief The ROV bus codec: the cantools-generated pack/unpack/encode/decode functions of every
 *        message of firmware/core/proto/rov_can.dbc, plus a message table (ID, DLC, E2E).
 *
 * Generated API (proto/generated/rov_can.h, prefix rov_can_): per message
 *   struct rov_can_<msg>_t                raw signal values
 *   rov_can_<msg>_pack(dst, src, size)    -> bytes written or -EINVAL if size < DLC
 *   rov_can_<msg>_unpack(dst, src, size)  -> 0 or -EINVAL if size < DLC
 *   rov_can_<msg>_<sig>_encode(float)     physical -> raw (rounds, like cantools in Python)
 *   rov_can_<msg>_<sig>_decode(raw)       raw -> physical (float32)
 *   rov_can_<msg>_<sig>_is_in_range(raw)
 *   ROV_CAN_<MSG>_FRAME_ID, _LENGTH, ROV_CAN_<MSG>_<SIG>_<CHOICE>_CHOICE (value tables)
 * _encode does not clamp: check _is_in_phys_range (or clamp) first, a float outside the raw
 * type's range is undefined behaviour in the cast.
 * E2E-protected messages: pack, then e2e_protect() (proto/e2e.h) with
 * ROV_CAN_<MSG>_E2E_DATA_ID; on receipt e2e_check() before unpacking.
 *
 * Regenerate after editing the DBC: tools/gen_can_codec.sh (a test fails on stale files).
 */
#ifndef ROV_PROTO_CAN_CODEC_H
#define ROV_PROTO_CAN_CODEC_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "proto/generated/rov_can.h"
#include "proto/generated/rov_can_meta.h"

typedef struct {
    uint16_t frame_id; /**< 11-bit identifier */
    uint8_t dlc;       /**< the only accepted DLC */
    bool e2e;          /**< carries E2eCrc + E2eCounter */
    uint16_t data_id;  /**< E2E data ID (0 when !e2e) */
} can_codec_msg_info;

/** Number of messages in the DBC. */
size_t can_codec_count(void);

/** The i-th message by ascending frame ID, or NULL when i >= can_codec_count(). */
const can_codec_msg_info *can_codec_at(size_t i);

/** The message with this frame ID, or NULL when the DBC has none. O(can_codec_count()). */
const can_codec_msg_info *can_codec_lookup(uint32_t frame_id);

#endif /* ROV_PROTO_CAN_CODEC_H */
