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

const can_codec_msg_info *can_codec_lookup(uint32_t frame_id)
{
    for (size_t i = 0; i < CAN_CODEC_N; i++) {
        if (can_codec_table[i].frame_id == frame_id) {
            return &can_codec_table[i];
        }
    }
    return NULL;
}
