/* SLCAN transport (slcan_link.h) over a fake UART: adapter semantics python-can relies on. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "slcan_link.h"

int main(void);

typedef struct {
    char out[256];
    size_t len;
} fake_uart;

static void fake_write(void *user, const char *buf, size_t len)
{
    fake_uart *u = (fake_uart *)user;
    assert_true(u->len + len < sizeof u->out);
    memcpy(&u->out[u->len], buf, len);
    u->len += len;
    u->out[u->len] = '\0';
}

/* Pushes a string; returns the number of frames it completed (the last one in *last). */
static int push_str(slink_t *l, const char *s, slcan_frame *last)
{
    int frames = 0;
    for (; *s != '\0'; ++s) {
        slcan_frame f;
        const int rc = slink_push(l, *s, &f);
        assert_true(rc == 0 || rc == 1);
        if (rc == 1) {
            *last = f;
            ++frames;
        }
    }
    return frames;
}

static void test_slink_frames_flow_only_after_open(void **state)
{
    (void)state;
    fake_uart u = {{0}, 0};
    slink_t l;
    assert_int_equal(slink_init(&l, fake_write, &u, false), SLINK_OK);
    slcan_frame f;
    memset(&f, 0, sizeof f);
    f.id = 0x10u;
    f.dlc = 2u;
    f.data[0] = 0xABu;
    f.data[1] = 0x01u;
    assert_int_equal(slink_send(&l, &f), SLINK_ECLOSED);
    assert_int_equal(u.len, 0);
    /* python-can's open sequence: close, bit rate, open. */
    slcan_frame got;
    assert_int_equal(push_str(&l, "C\rS8\rO\r", &got), 0);
    assert_string_equal(u.out, "\r\r\r");
    u.len = 0;
    assert_int_equal(slink_send(&l, &f), SLINK_OK);
    assert_string_equal(u.out, "t0102AB01\r");
    assert_int_equal(l.stats.tx_frames, 1);
    assert_int_equal(l.stats.tx_closed, 1);
}

static void test_slink_decodes_host_frames_and_rejects_garbage(void **state)
{
    (void)state;
    fake_uart u = {{0}, 0};
    slink_t l;
    assert_int_equal(slink_init(&l, fake_write, &u, true), SLINK_OK);
    slcan_frame got;
    memset(&got, 0, sizeof got);
    assert_int_equal(push_str(&l, "t3213112233\r", &got), 1);
    assert_int_equal(got.id, 0x321);
    assert_int_equal(got.dlc, 3);
    assert_false(got.extended);
    assert_int_equal(got.data[2], 0x33);
    assert_int_equal(push_str(&l, "T1ABCDEF00\r", &got), 1);
    assert_true(got.extended);
    assert_int_equal(got.id, 0x1ABCDEF0u);
    assert_int_equal(u.len, 0); /* frames are not acknowledged */
    /* Garbage, and an over-long line, are answered with BEL and counted. */
    assert_int_equal(push_str(&l, "tXYZ\r", &got), 0);
    assert_int_equal(push_str(&l, "t1238001122334455667788990011223344\r", &got), 0);
    assert_string_equal(u.out, "\a\a");
    assert_int_equal(l.stats.rx_errors, 2);
    assert_int_equal(l.stats.rx_frames, 2);
}

static void test_slink_answers_queries(void **state)
{
    (void)state;
    fake_uart u = {{0}, 0};
    slink_t l;
    assert_int_equal(slink_init(&l, fake_write, &u, false), SLINK_OK);
    slcan_frame got;
    assert_int_equal(push_str(&l, "V\rN\rF\rZ1\r", &got), 0);
    assert_string_equal(u.out, "V1013\rNROV1\rF00\r\r");
    assert_true(l.timestamps);
    /* A frame from the host while closed is refused. */
    u.len = 0;
    assert_int_equal(push_str(&l, "t1230\r", &got), 0);
    assert_string_equal(u.out, "\a");
    assert_int_equal(l.stats.rx_closed, 1);
    /* Listen-only: bus frames still go to the host, the host may not send. */
    u.len = 0;
    assert_int_equal(push_str(&l, "L\rt1230\r", &got), 0);
    assert_string_equal(u.out, "\r\a");
}

static void test_slink_rejects_null_and_invalid_frames(void **state)
{
    (void)state;
    fake_uart u = {{0}, 0};
    slink_t l;
    assert_int_equal(slink_init(NULL, fake_write, &u, true), SLINK_EARG);
    assert_int_equal(slink_init(&l, NULL, &u, true), SLINK_EARG);
    assert_int_equal(slink_init(&l, fake_write, &u, true), SLINK_OK);
    slcan_frame f;
    memset(&f, 0, sizeof f);
    f.id = 0x800u; /* above 11 bits */
    assert_int_equal(slink_send(&l, &f), SLINK_EFRAME);
    assert_int_equal(slink_send(&l, NULL), SLINK_EARG);
    assert_int_equal(slink_push(&l, 'x', NULL), SLINK_EARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_slink_frames_flow_only_after_open),
        cmocka_unit_test(test_slink_decodes_host_frames_and_rejects_garbage),
        cmocka_unit_test(test_slink_answers_queries),
        cmocka_unit_test(test_slink_rejects_null_and_invalid_frames),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
