/* Generated C codec against cantools (Python) on the vectors of codec_vectors.h: pack and unpack
 * bit-exact, float32 encode rounds like Python, decode within float32 precision, short buffers
 * refused, message table consistent with the generated header. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>

#include "codec_vectors.h"
#include "proto/can_codec.h"
#include "proto/e2e.h"

static void test_codec_pack_of_python_raw_values_gives_python_bytes(void **state)
{
    (void)state;
    for (size_t v = 0; v < CV_N_VECTORS; v++) {
        const cv_vector *vec = &cv_vectors[v];
        const cv_message *m = &cv_messages[vec->message];
        uint8_t out[8];
        memset(out, 0xA5, sizeof out);
        const int n = m->pack_raw(vec->raw, out, m->dlc);
        if ((n != (int)m->dlc) || (memcmp(out, vec->data, m->dlc) != 0)) {
            fail_msg("%s: pack gave %d bytes, differs from cantools", vec->label, n);
        }
    }
}

static void test_codec_unpack_of_python_bytes_gives_python_raw_values(void **state)
{
    (void)state;
    for (size_t v = 0; v < CV_N_VECTORS; v++) {
        const cv_vector *vec = &cv_vectors[v];
        const cv_message *m = &cv_messages[vec->message];
        int64_t raw[CV_MAX_SIGNALS] = {0};
        assert_int_equal(m->unpack_raw(vec->data, m->dlc, raw), 0);
        for (size_t s = 0; s < m->n_signals; s++) {
            if (raw[s] != vec->raw[s]) {
                fail_msg("%s.%s: raw %lld, cantools %lld", vec->label, m->signals[s],
                         (long long)raw[s], (long long)vec->raw[s]);
            }
        }
    }
}

static void test_codec_encode_rounds_like_python(void **state)
{
    (void)state;
    size_t checked = 0;
    for (size_t v = 0; v < CV_N_VECTORS; v++) {
        const cv_vector *vec = &cv_vectors[v];
        const cv_message *m = &cv_messages[vec->message];
        int64_t raw[CV_MAX_SIGNALS] = {0};
        m->encode(vec->phys_in, raw);
        for (size_t s = 0; s < m->n_signals; s++) {
            if (!vec->encode_exact[s]) {
                continue;
            }
            checked++;
            if (raw[s] != vec->raw[s]) {
                fail_msg("%s.%s: C encodes %.9g to %lld, cantools to %lld", vec->label,
                         m->signals[s], (double)vec->phys_in[s], (long long)raw[s],
                         (long long)vec->raw[s]);
            }
        }
    }
    assert_true(checked > 500u);
}

static void test_codec_decode_matches_python(void **state)
{
    (void)state;
    for (size_t v = 0; v < CV_N_VECTORS; v++) {
        const cv_vector *vec = &cv_vectors[v];
        const cv_message *m = &cv_messages[vec->message];
        float phys[CV_MAX_SIGNALS] = {0};
        m->decode(vec->raw, phys);
        for (size_t s = 0; s < m->n_signals; s++) {
            const double want = (double)vec->phys_out[s];
            /* float32 arithmetic: relative 1e-6 (a few ulp), absolute 1e-6 for values near 0 */
            const double tol = 1e-6 * fabs(want) + 1e-6;
            if (!(fabs((double)phys[s] - want) <= tol)) {
                fail_msg("%s.%s: C decodes %.9g, cantools %.9g", vec->label, m->signals[s],
                         (double)phys[s], want);
            }
        }
    }
}

static void test_codec_unpack_and_pack_refuse_short_buffers(void **state)
{
    (void)state;
    for (size_t i = 0; i < CV_N_MESSAGES; i++) {
        const cv_message *m = &cv_messages[i];
        uint8_t buf[8] = {0};
        int64_t raw[CV_MAX_SIGNALS] = {0};
        assert_true(m->unpack_raw(buf, (size_t)m->dlc - 1u, raw) < 0);
        assert_true(m->pack_raw(raw, buf, (size_t)m->dlc - 1u) < 0);
    }
}

static void test_codec_table_lists_every_message_with_its_dlc(void **state)
{
    (void)state;
    assert_int_equal(can_codec_count(), CV_N_MESSAGES);
    for (size_t i = 0; i < CV_N_MESSAGES; i++) {
        const can_codec_msg_info *info = can_codec_lookup(cv_messages[i].frame_id);
        assert_non_null(info);
        assert_int_equal(info->dlc, cv_messages[i].dlc);
        assert_ptr_equal(info, can_codec_at(i));
    }
    assert_null(can_codec_at(CV_N_MESSAGES));
    assert_null(can_codec_lookup(0x7FFu));
    assert_null(can_codec_lookup(0x000u));
    assert_int_equal(can_codec_lookup(ROV_CAN_THRUSTER_CMD_FRAME_ID)->dlc,
                     ROV_CAN_THRUSTER_CMD_LENGTH);
    assert_true(can_codec_lookup(ROV_CAN_THRUSTER_CMD_FRAME_ID)->e2e);
    assert_int_equal(can_codec_lookup(ROV_CAN_THRUSTER_CMD_FRAME_ID)->data_id,
                     ROV_CAN_THRUSTER_CMD_E2E_DATA_ID);
    assert_false(can_codec_lookup(ROV_CAN_BOARD_HEARTBEAT_FRAME_ID)->e2e);
}

/* can_codec_lookup is a binary search: the table must be sorted by identifier (strictly: no
 * duplicate), and every 11-bit identifier must give what a linear scan of the table gives
 * (its row, or NULL for the 2,009 identifiers between and around the rows). */
static void test_codec_lookup_is_a_scan_of_the_sorted_table(void **state)
{
    (void)state;
    for (size_t i = 1; i < can_codec_count(); i++) {
        assert_true(can_codec_at(i - 1u)->frame_id < can_codec_at(i)->frame_id);
    }
    size_t found = 0;
    for (uint32_t id = 0; id <= 0x7FFu; id++) {
        const can_codec_msg_info *scan = NULL;
        for (size_t i = 0; i < can_codec_count(); i++) {
            if (can_codec_at(i)->frame_id == id) {
                scan = can_codec_at(i);
            }
        }
        assert_ptr_equal(can_codec_lookup(id), scan);
        found += (scan != NULL) ? 1u : 0u;
    }
    assert_int_equal(found, can_codec_count());
    assert_null(can_codec_lookup(0xFFFFFFFFu));
}

/* A frame protected by rovhil.protocol is accepted by e2e_check, in sequence. */
static void test_e2e_python_protected_frames_accepted_by_c(void **state)
{
    (void)state;
    assert_int_equal(CV_N_E2E_VECTORS, ROV_CAN_E2E_MESSAGE_COUNT);
    for (size_t i = 0; i < CV_N_E2E_VECTORS; i++) {
        const cv_e2e_vector *ev = &cv_e2e_vectors[i];
        const cv_message *m = &cv_messages[ev->message];
        const can_codec_msg_info *info = can_codec_lookup(m->frame_id);
        assert_non_null(info);
        assert_int_equal(info->data_id, ev->data_id);
        e2e_rx rx;
        e2e_rx_init(&rx, info->data_id, info->dlc, 1u);
        assert_int_equal(e2e_check(&rx, ev->frames[0], m->dlc), E2E_OK_INITIAL);
        assert_int_equal(e2e_check(&rx, ev->frames[1], m->dlc), E2E_OK);
        assert_int_equal(e2e_check(&rx, ev->frames[2], m->dlc), E2E_OK);
        assert_int_equal(rx.counters.ok, 3u);
    }
}

/* e2e_protect on the same payload writes the same CRC and counter as Python. */
static void test_e2e_c_protect_matches_python(void **state)
{
    (void)state;
    for (size_t i = 0; i < CV_N_E2E_VECTORS; i++) {
        const cv_e2e_vector *ev = &cv_e2e_vectors[i];
        const cv_message *m = &cv_messages[ev->message];
        e2e_tx tx;
        e2e_tx_init(&tx, ev->data_id);
        for (size_t k = 0; k < 3u; k++) {
            uint8_t frame[8];
            memcpy(frame, ev->frames[k], sizeof frame);
            frame[0] = 0;
            frame[1] = (uint8_t)(frame[1] & 0xF0u);
            assert_int_equal(e2e_protect(&tx, frame, m->dlc), (int)k);
            if (memcmp(frame, ev->frames[k], m->dlc) != 0) {
                fail_msg("%s frame %zu: C protection differs from Python", m->name, k);
            }
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_codec_pack_of_python_raw_values_gives_python_bytes),
        cmocka_unit_test(test_codec_unpack_of_python_bytes_gives_python_raw_values),
        cmocka_unit_test(test_codec_encode_rounds_like_python),
        cmocka_unit_test(test_codec_decode_matches_python),
        cmocka_unit_test(test_codec_unpack_and_pack_refuse_short_buffers),
        cmocka_unit_test(test_codec_table_lists_every_message_with_its_dlc),
        cmocka_unit_test(test_codec_lookup_is_a_scan_of_the_sorted_table),
        cmocka_unit_test(test_e2e_python_protected_frames_accepted_by_c),
        cmocka_unit_test(test_e2e_c_protect_matches_python),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
