/* SLCAN (Lawicel) line codec: every command an adapter receives, encode/parse round trip,
 * malformed lines rejected with their error code, the stream reader never overruns. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <string.h>

#include "proto/slcan.h"

static int parse(const char *s, slcan_cmd *cmd)
{
    return slcan_parse(s, strlen(s), cmd);
}

static void test_slcan_parses_adapter_commands(void **state)
{
    (void)state;
    slcan_cmd c;
    assert_int_equal(parse("O\r", &c), SLCAN_OK);
    assert_int_equal(c.kind, SLCAN_CMD_OPEN);
    assert_int_equal(parse("L", &c), SLCAN_OK);
    assert_int_equal(c.kind, SLCAN_CMD_LISTEN);
    assert_int_equal(parse("C\r", &c), SLCAN_OK);
    assert_int_equal(c.kind, SLCAN_CMD_CLOSE);
    assert_int_equal(parse("S6\r", &c), SLCAN_OK);
    assert_int_equal(c.kind, SLCAN_CMD_BITRATE);
    assert_int_equal(c.arg, 6);
    assert_int_equal(parse("S8", &c), SLCAN_OK);
    assert_int_equal(c.arg, 8);
    assert_int_equal(parse("V\r", &c), SLCAN_OK);
    assert_int_equal(c.kind, SLCAN_CMD_VERSION);
    assert_int_equal(parse("N\r", &c), SLCAN_OK);
    assert_int_equal(c.kind, SLCAN_CMD_SERIAL);
    assert_int_equal(parse("F\r", &c), SLCAN_OK);
    assert_int_equal(c.kind, SLCAN_CMD_STATUS);
    assert_int_equal(parse("Z1\r", &c), SLCAN_OK);
    assert_int_equal(c.kind, SLCAN_CMD_TIMESTAMP);
    assert_int_equal(c.arg, 1);
    assert_int_equal(parse("\r", &c), SLCAN_OK); /* python-can sends one after "S6" */
    assert_int_equal(c.kind, SLCAN_CMD_EMPTY);
    assert_int_equal(slcan_parse(NULL, 0, &c), SLCAN_OK);
}

static void test_slcan_parses_standard_extended_and_remote_frames(void **state)
{
    (void)state;
    slcan_cmd c;
    assert_int_equal(parse("t01083412bc000011223\r", &c), SLCAN_ELENGTH);
    assert_int_equal(parse("t0108341200bCdE0F1000\r", &c), SLCAN_OK);
    assert_int_equal(c.kind, SLCAN_CMD_FRAME);
    assert_int_equal(c.frame.id, 0x010u);
    assert_int_equal(c.frame.dlc, 8);
    assert_false(c.frame.extended);
    assert_false(c.frame.rtr);
    const uint8_t want[8] = {0x34, 0x12, 0x00, 0xBC, 0xDE, 0x0F, 0x10, 0x00};
    assert_memory_equal(c.frame.data, want, 8);
    assert_false(c.has_timestamp);

    assert_int_equal(parse("t7FF0\r", &c), SLCAN_OK);
    assert_int_equal(c.frame.id, 0x7FFu);
    assert_int_equal(c.frame.dlc, 0);
    assert_int_equal(parse("t12320102ABCD\r", &c), SLCAN_OK); /* with timestamp */
    assert_true(c.has_timestamp);
    assert_int_equal(c.timestamp, 0xABCDu);
    assert_int_equal(parse("T1FFFFFFF401020304\r", &c), SLCAN_OK);
    assert_true(c.frame.extended);
    assert_int_equal(c.frame.id, 0x1FFFFFFFu);
    assert_int_equal(c.frame.data[3], 0x04);
    assert_int_equal(parse("r1238\r", &c), SLCAN_OK);
    assert_true(c.frame.rtr);
    assert_int_equal(c.frame.dlc, 8);
    assert_int_equal(parse("R000000012\r", &c), SLCAN_OK);
    assert_true(c.frame.rtr && c.frame.extended);
}

static void test_slcan_rejects_malformed_lines(void **state)
{
    (void)state;
    static const struct {
        const char *line;
        int rc;
    } cases[] = {
        {"X\r", SLCAN_ECOMMAND},
        {"o\r", SLCAN_ECOMMAND},
        {"\n", SLCAN_ECOMMAND},
        {"OO\r", SLCAN_ELENGTH},
        {"S\r", SLCAN_ELENGTH},
        {"S9\r", SLCAN_EARGUMENT},
        {"S60\r", SLCAN_ELENGTH},
        {"Z2\r", SLCAN_EARGUMENT},
        {"t\r", SLCAN_ELENGTH},
        {"t01\r", SLCAN_ELENGTH},
        {"t8000\r", SLCAN_EID},
        {"T2000000000\r", SLCAN_EID},
        {"t0G00\r", SLCAN_EHEX},
        {"t0109\r", SLCAN_EDLC},
        {"t010A\r", SLCAN_EDLC},
        {"t0102AA\r", SLCAN_ELENGTH},     /* one byte short */
        {"t0101AABB\r", SLCAN_ELENGTH},   /* one byte long, not a timestamp */
        {"t0101AZ\r", SLCAN_EHEX},
        {"t0101AA12G4\r", SLCAN_EHEX},    /* bad timestamp */
        {"t010 \r", SLCAN_EDLC},
        {"r12381\r", SLCAN_ELENGTH},
        {"T1FFFFFFF80102030405060708ABCDE\r", SLCAN_ELENGTH},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        slcan_cmd c;
        memset(&c, 0x5A, sizeof c);
        const int rc = parse(cases[i].line, &c);
        if (rc != cases[i].rc) {
            fail_msg("\"%s\": got %d, want %d", cases[i].line, rc, cases[i].rc);
        }
        assert_int_equal(c.kind, SLCAN_CMD_EMPTY); /* zeroed on error */
    }
    assert_int_equal(slcan_parse("O", 1, NULL), SLCAN_EARG);
    slcan_cmd c;
    assert_int_equal(slcan_parse(NULL, 3, &c), SLCAN_EARG);
    /* an embedded NUL is just a bad character */
    assert_int_equal(slcan_parse("t01\0" "0", 5, &c), SLCAN_EHEX);
}

static void test_slcan_encode_then_parse_round_trips(void **state)
{
    (void)state;
    slcan_frame f = {0x010u, 8, false, false, {0x34, 0x12, 0x00, 0xBC, 0xDE, 0x0F, 0x10, 0xFF}};
    char buf[SLCAN_MAX_LINE];
    int n = slcan_encode(&f, buf, sizeof buf);
    assert_int_equal(n, 22);
    assert_memory_equal(buf, "t0108341200BCDE0F10FF\r", 22);
    slcan_cmd c;
    assert_int_equal(slcan_parse(buf, (size_t)n, &c), SLCAN_OK);
    assert_int_equal(c.frame.id, f.id);
    assert_memory_equal(c.frame.data, f.data, 8);

    slcan_frame e = {0x1ABCDEF0u, 2, true, false, {0xA5, 0x5A}};
    n = slcan_encode(&e, buf, sizeof buf);
    assert_int_equal(n, 15);
    assert_memory_equal(buf, "T1ABCDEF02A55A\r", 15);
    slcan_frame r = {0x123u, 3, false, true, {0}};
    assert_int_equal(slcan_encode(&r, buf, sizeof buf), 6);
    assert_memory_equal(buf, "r1233\r", 6);
    slcan_frame z = {0x7FFu, 0, false, false, {0}};
    assert_int_equal(slcan_encode(&z, buf, sizeof buf), 6);
    assert_memory_equal(buf, "t7FF0\r", 6);
}

static void test_slcan_encode_refuses_bad_frames_and_small_buffers(void **state)
{
    (void)state;
    char buf[SLCAN_MAX_LINE];
    slcan_frame f = {0x800u, 0, false, false, {0}};
    assert_int_equal(slcan_encode(&f, buf, sizeof buf), SLCAN_EID);
    f.id = 0x20000000u;
    f.extended = true;
    assert_int_equal(slcan_encode(&f, buf, sizeof buf), SLCAN_EID);
    f.id = 1;
    f.dlc = 9;
    assert_int_equal(slcan_encode(&f, buf, sizeof buf), SLCAN_EDLC);
    f.extended = false;
    f.dlc = 8;
    memset(buf, '#', sizeof buf);
    assert_int_equal(slcan_encode(&f, buf, 21), SLCAN_ENOSPACE);
    assert_int_equal(buf[0], '#'); /* nothing written */
    assert_int_equal(slcan_encode(&f, buf, 22), 22);
    assert_int_equal(slcan_encode(NULL, buf, 22), SLCAN_EARG);
    assert_int_equal(slcan_encode(&f, NULL, 22), SLCAN_EARG);
}

static void test_slcan_reader_splits_stream_and_survives_long_lines(void **state)
{
    (void)state;
    slcan_reader r;
    slcan_reader_init(&r);
    slcan_cmd c;
    const char *stream = "S6\r\nO\rt0102AABB\rXYZ\r";
    int results[8];
    size_t n = 0;
    for (const char *p = stream; *p != '\0'; p++) {
        const int rc = slcan_reader_push(&r, *p, &c);
        if (rc != 0) {
            results[n++] = rc;
            if (rc == 1 && c.kind == SLCAN_CMD_FRAME) {
                assert_int_equal(c.frame.data[1], 0xBB);
            }
        }
    }
    assert_int_equal(n, 4);
    assert_int_equal(results[0], 1);
    assert_int_equal(results[1], 1);
    assert_int_equal(results[2], 1);
    assert_int_equal(results[3], SLCAN_ECOMMAND);

    /* 1000 characters without '\r': no overrun, one error at the end, then back in step */
    for (int i = 0; i < 1000; i++) {
        assert_int_equal(slcan_reader_push(&r, 't', &c), 0);
        assert_true(r.len < SLCAN_MAX_LINE);
    }
    assert_int_equal(slcan_reader_push(&r, '\r', &c), SLCAN_ELENGTH);
    const char *ok = "t1230\r";
    int last = 0;
    for (const char *p = ok; *p != '\0'; p++) {
        last = slcan_reader_push(&r, *p, &c);
    }
    assert_int_equal(last, 1);
    assert_int_equal(c.frame.id, 0x123u);
    /* the longest valid line fits exactly */
    const char *longest = "T1FFFFFFF80102030405060708ABCD\r";
    for (const char *p = longest; *p != '\0'; p++) {
        last = slcan_reader_push(&r, *p, &c);
    }
    assert_int_equal(last, 1);
    assert_true(c.has_timestamp);
    assert_int_equal(slcan_reader_push(NULL, 'x', &c), SLCAN_EARG);
    assert_int_equal(slcan_reader_push(&r, 'x', NULL), SLCAN_EARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_slcan_parses_adapter_commands),
        cmocka_unit_test(test_slcan_parses_standard_extended_and_remote_frames),
        cmocka_unit_test(test_slcan_rejects_malformed_lines),
        cmocka_unit_test(test_slcan_encode_then_parse_round_trips),
        cmocka_unit_test(test_slcan_encode_refuses_bad_frames_and_small_buffers),
        cmocka_unit_test(test_slcan_reader_splits_stream_and_survives_long_lines),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
