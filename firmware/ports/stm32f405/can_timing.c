/* bxCAN bit timing: see can_timing.h. */
#include "can_timing.h"

#include <stdbool.h>
#include <stddef.h>

#define TARGET_SP_PERMILLE 875u

static uint32_t abs_diff(uint32_t a, uint32_t b)
{
    return (a > b) ? a - b : b - a;
}

int can_timing_compute(uint32_t pclk_hz, uint32_t bitrate, can_timing *out)
{
    if (out == NULL || pclk_hz == 0u || bitrate == 0u || bitrate > 1000000u) {
        return CAN_TIMING_EARG;
    }
    bool found = false;
    can_timing best = {0u, 0u, 0u, 0u, 0u};
    for (uint32_t ntq = 25u; ntq >= 8u; --ntq) {
        const uint32_t per_bit = bitrate * ntq; /* <= 25e6: no 64-bit division */
        if (pclk_hz % per_bit != 0u) {
            continue;
        }
        const uint32_t brp = pclk_hz / per_bit;
        if (brp < 1u || brp > 1024u) {
            continue;
        }
        /* bs2 nearest the target, then clamped to the register ranges. */
        uint32_t bs2 = (ntq * (1000u - TARGET_SP_PERMILLE) + 500u) / 1000u;
        if (bs2 < 1u) {
            bs2 = 1u;
        }
        if (bs2 > 8u) {
            bs2 = 8u;
        }
        uint32_t bs1 = ntq - 1u - bs2;
        if (bs1 > 16u) {
            bs1 = 16u;
            bs2 = ntq - 1u - bs1;
        }
        if (bs1 < 1u || bs2 < 1u || bs2 > 8u) {
            continue;
        }
        const uint32_t sp = (1000u * (1u + bs1)) / ntq;
        if (!found || abs_diff(sp, TARGET_SP_PERMILLE) <
                          abs_diff(best.sample_permille, TARGET_SP_PERMILLE)) {
            best.brp = brp;
            best.bs1 = bs1;
            best.bs2 = bs2;
            best.sjw = (bs2 < 4u) ? bs2 : 4u;
            best.sample_permille = sp;
            found = true;
        }
    }
    if (!found) {
        return CAN_TIMING_ENOEXACT;
    }
    *out = best;
    return CAN_TIMING_OK;
}

uint32_t can_timing_btr(const can_timing *t)
{
    return ((t->sjw - 1u) << 24) | ((t->bs2 - 1u) << 20) | ((t->bs1 - 1u) << 16) |
           (t->brp - 1u);
}
