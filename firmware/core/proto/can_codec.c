/**
 * @file can_codec.c
 * @brief Compiles the cantools-generated codec into rov_proto, and the message table.
 *
 * firmware/CMakeLists.txt builds rov_proto from the .c files of proto/ only, so the generated source (in
 * the subdirectory generated/) is compiled through this file. It passes the project's full
 * warning set unchanged on gcc 12 and arm-none-eabi-gcc 12, so no diagnostic is suppressed
 * here; if a future cantools version needs one, add a #pragma GCC diagnostic push/ignored
 * around the #include with the reason.
 */
#include "proto/can_codec.h"

/* Deviation: a .c include, on purpose (see above). */
#include "generated/rov_can.c" /* NOLINT(bugprone-suspicious-include) */

#define CAN_CODEC_ROW(name, id, len, is_e2e, did) {(id), (len), ((is_e2e) != 0), (did)},

static const can_codec_msg_info can_codec_table[] = {ROV_CAN_MESSAGES(CAN_CODEC_ROW)};

#define CAN_CODEC_N (sizeof can_codec_table / sizeof can_codec_table[0])

/* The table and the generated header must agree on the message count. */
typedef char can_codec_count_check[(CAN_CODEC_N == ROV_CAN_MESSAGE_COUNT) ? 1 : -1];

size_t can_codec_count(void)
{
    return CAN_CODEC_N;
}

const can_codec_msg_info *can_codec_at(size_t i)
{
    return (i < CAN_CODEC_N) ? &can_codec_table[i] : NULL;
}

/* Binary search: every frame on the bus is looked up (ten a control cycle for Kaxan), and a
 * linear scan of the 39 rows cost ~90 instructions a frame on the Cortex-M4. The table is
 * sorted by identifier: tools/gen_can_meta.py writes ROV_CAN_MESSAGES in that order and
 * tests/c/proto/test_can_codec.c checks it (and finds every row, and no identifier between). */
const can_codec_msg_info *can_codec_lookup(uint32_t frame_id)
{
    size_t lo = 0u, hi = CAN_CODEC_N; /* the row, if any, is in [lo, hi) */
    while (lo < hi) {
        const size_t mid = lo + (hi - lo) / 2u;
        const uint32_t id = can_codec_table[mid].frame_id;
        if (id == frame_id) {
            return &can_codec_table[mid];
        }
        if (id < frame_id) {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    return NULL;
}
