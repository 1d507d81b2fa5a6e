/* libFuzzer target: the SLCAN line parser and stream reader (firmware/core/proto/slcan.h).
 * Invariants checked (a violation traps, so libFuzzer records the input):
 *  - the reader never holds more than SLCAN_MAX_LINE - 1 characters;
 *  - a parsed frame re-encodes to a line that parses back to the same frame;
 *  - a rejected line leaves the output zeroed.
 * Built by tools/fuzz.sh; also compiled into tests/c/proto/test_fuzz_regressions.c with
 * FUZZ_NO_ENTRY defined, which replays tests/fuzz/regressions/slcan/. */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "proto/slcan.h"

static void fuzz_slcan_check(bool ok)
{
    if (!ok) {
        __builtin_trap();
    }
}

static void fuzz_slcan_frame_round_trip(const slcan_frame *f)
{
    char line[SLCAN_MAX_LINE];
    const int n = slcan_encode(f, line, sizeof line);
    fuzz_slcan_check((n > 0) && ((size_t)n <= sizeof line));
    slcan_cmd back;
    fuzz_slcan_check(slcan_parse(line, (size_t)n, &back) == SLCAN_OK);
    fuzz_slcan_check(back.kind == SLCAN_CMD_FRAME);
    fuzz_slcan_check((back.frame.id == f->id) && (back.frame.dlc == f->dlc) &&
                     (back.frame.extended == f->extended) && (back.frame.rtr == f->rtr));
    fuzz_slcan_check(memcmp(back.frame.data, f->data, sizeof f->data) == 0);
}

int fuzz_slcan_one(const uint8_t *data, size_t size);

int fuzz_slcan_one(const uint8_t *data, size_t size)
{
    static const slcan_cmd zero; /* all-zero reference */
    slcan_cmd cmd;
    /* the whole input as one line */
    const int rc = slcan_parse((const char *)data, size, &cmd);
    if (rc == SLCAN_OK) {
        if (cmd.kind == SLCAN_CMD_FRAME) {
            fuzz_slcan_frame_round_trip(&cmd.frame);
        }
    } else {
        fuzz_slcan_check(rc < 0);
        fuzz_slcan_check(memcmp(&cmd, &zero, sizeof cmd) == 0);
    }
    /* the input as a byte stream */
    slcan_reader r;
    slcan_reader_init(&r);
    for (size_t i = 0; i < size; i++) {
        const int k = slcan_reader_push(&r, (char)data[i], &cmd);
        fuzz_slcan_check(r.len < SLCAN_MAX_LINE);
        if ((k == 1) && (cmd.kind == SLCAN_CMD_FRAME)) {
            fuzz_slcan_frame_round_trip(&cmd.frame);
        }
        fuzz_slcan_check(k <= 1);
    }
    return 0;
}

#ifndef FUZZ_NO_ENTRY
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return fuzz_slcan_one(data, size);
}
#endif
