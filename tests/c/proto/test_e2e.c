/* E2E (profile 11 style): CRC-8 SAE J1850 check values, protect/check round trip, and the
 * receiver detecting repeated, lost, corrupted, foreign and wrong-length frames with counters. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <string.h>

#include "proto/e2e.h"

#define DATA_ID 0x5210u
#define DLC 8u

static void make_frame(e2e_tx *tx, uint8_t frame[8], uint8_t payload)
{
    memset(frame, 0, 8);
    frame[1] = 0x10u; /* payload bits in the high nibble of byte 1 must survive */
    for (size_t i = 2; i < 8u; i++) {
        frame[i] = (uint8_t)(payload + i);
    }
    assert_true(e2e_protect(tx, frame, DLC) >= 0);
}

static void test_e2e_crc8_sae_j1850_check_values(void **state)
{
    (void)state;
    const uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
    assert_int_equal(e2e_crc8_sae_j1850(check, sizeof check), 0x4Bu);
    /* AUTOSAR CRC library examples for CRC8 (SAE J1850) */
    const uint8_t zeros[] = {0x00, 0x00, 0x00, 0x00};
    assert_int_equal(e2e_crc8_sae_j1850(zeros, sizeof zeros), 0x59u);
    const uint8_t v2[] = {0xF2, 0x01, 0x83};
    assert_int_equal(e2e_crc8_sae_j1850(v2, sizeof v2), 0x37u);
    const uint8_t v3[] = {0xFF, 0xFF, 0xFF, 0xFF};
    assert_int_equal(e2e_crc8_sae_j1850(v3, sizeof v3), 0x74u);
    assert_int_equal(e2e_crc8_sae_j1850(NULL, 0), 0x00u);
}

static void test_e2e_frame_crc_covers_data_id_then_bytes_after_crc(void **state)
{
    (void)state;
    const uint8_t frame[4] = {0xEE, 0x03, 0x12, 0x34};
    const uint8_t flat[5] = {0x10, 0x52, 0x03, 0x12, 0x34};
    assert_int_equal(e2e_frame_crc(DATA_ID, frame, sizeof frame), e2e_crc8_sae_j1850(flat, 5));
}

static void test_e2e_counter_counts_0_to_14_and_wraps(void **state)
{
    (void)state;
    e2e_tx tx;
    e2e_tx_init(&tx, DATA_ID);
    uint8_t frame[8] = {0};
    for (int i = 0; i < 40; i++) {
        assert_int_equal(e2e_protect(&tx, frame, DLC), i % 15);
        assert_int_equal(frame[1] & 0x0Fu, i % 15);
    }
    assert_int_equal(e2e_protect(NULL, frame, DLC), E2E_EARG);
    assert_int_equal(e2e_protect(&tx, NULL, DLC), E2E_EARG);
    assert_int_equal(e2e_protect(&tx, frame, 1u), E2E_ELENGTH);
    assert_int_equal(e2e_protect(&tx, frame, 9u), E2E_ELENGTH);
}

static void test_e2e_in_sequence_frames_accepted_across_wrap(void **state)
{
    (void)state;
    e2e_tx tx;
    e2e_rx rx;
    e2e_tx_init(&tx, DATA_ID);
    e2e_rx_init(&rx, DATA_ID, DLC, 1u);
    uint8_t frame[8];
    make_frame(&tx, frame, 0);
    assert_int_equal(e2e_check(&rx, frame, DLC), E2E_OK_INITIAL);
    for (int i = 1; i < 50; i++) {
        make_frame(&tx, frame, (uint8_t)i);
        assert_int_equal(e2e_check(&rx, frame, DLC), E2E_OK);
        assert_int_equal(frame[1] & 0xF0u, 0x10u);
    }
    assert_int_equal(rx.counters.ok, 50u);
    assert_int_equal(rx.counters.lost + rx.counters.repeated + rx.counters.crc_errors, 0u);
}

static void test_e2e_repeated_frame_rejected_and_counted(void **state)
{
    (void)state;
    e2e_tx tx;
    e2e_rx rx;
    e2e_tx_init(&tx, DATA_ID);
    e2e_rx_init(&rx, DATA_ID, DLC, 1u);
    uint8_t frame[8];
    make_frame(&tx, frame, 1);
    assert_true(e2e_accepted(e2e_check(&rx, frame, DLC)));
    assert_int_equal(e2e_check(&rx, frame, DLC), E2E_EREPEATED);
    assert_int_equal(e2e_check(&rx, frame, DLC), E2E_EREPEATED);
    assert_false(e2e_accepted(E2E_EREPEATED));
    assert_int_equal(rx.counters.repeated, 2u);
    make_frame(&tx, frame, 2);
    assert_int_equal(e2e_check(&rx, frame, DLC), E2E_OK);
}

static void test_e2e_skipped_frame_detected(void **state)
{
    (void)state;
    e2e_tx tx;
    e2e_rx strict;
    e2e_rx tolerant;
    e2e_tx_init(&tx, DATA_ID);
    e2e_rx_init(&strict, DATA_ID, DLC, 1u);
    e2e_rx_init(&tolerant, DATA_ID, DLC, 3u);
    uint8_t frame[8];
    make_frame(&tx, frame, 1);
    assert_int_equal(e2e_check(&strict, frame, DLC), E2E_OK_INITIAL);
    assert_int_equal(e2e_check(&tolerant, frame, DLC), E2E_OK_INITIAL);
    make_frame(&tx, frame, 2); /* lost on the bus */
    make_frame(&tx, frame, 3);
    /* max_delta 1: dropped, resynchronised; max_delta 3: accepted, loss counted */
    assert_int_equal(e2e_check(&strict, frame, DLC), E2E_ESEQUENCE);
    assert_int_equal(e2e_check(&tolerant, frame, DLC), E2E_OK_SOME_LOST);
    assert_int_equal(strict.counters.wrong_sequence, 1u);
    assert_int_equal(strict.counters.lost, 1u);
    assert_int_equal(tolerant.counters.lost, 1u);
    make_frame(&tx, frame, 4);
    assert_int_equal(e2e_check(&strict, frame, DLC), E2E_OK);
    /* a gap of 5 is beyond the tolerant receiver's 3 */
    for (int i = 0; i < 5; i++) {
        make_frame(&tx, frame, 5);
    }
    assert_int_equal(e2e_check(&tolerant, frame, DLC), E2E_ESEQUENCE);
    assert_int_equal(tolerant.counters.wrong_sequence, 1u);
}

static void test_e2e_corrupted_frame_rejected_for_every_single_bit_flip(void **state)
{
    (void)state;
    e2e_tx tx;
    e2e_tx_init(&tx, DATA_ID);
    uint8_t good[8];
    make_frame(&tx, good, 7);
    for (unsigned bit = 0; bit < 64u; bit++) {
        e2e_rx rx;
        e2e_rx_init(&rx, DATA_ID, DLC, 1u);
        uint8_t bad[8];
        memcpy(bad, good, sizeof bad);
        bad[bit / 8u] = (uint8_t)(bad[bit / 8u] ^ (1u << (bit % 8u)));
        assert_int_equal(e2e_check(&rx, bad, DLC), E2E_ECRC);
        assert_int_equal(rx.counters.crc_errors, 1u);
        assert_false(rx.synced);
        assert_int_equal(e2e_check(&rx, good, DLC), E2E_OK_INITIAL);
    }
}

static void test_e2e_foreign_data_id_length_and_counter_15_rejected(void **state)
{
    (void)state;
    e2e_tx other;
    e2e_tx_init(&other, DATA_ID + 1u);
    e2e_rx rx;
    e2e_rx_init(&rx, DATA_ID, DLC, 1u);
    uint8_t frame[8];
    make_frame(&other, frame, 3);
    assert_int_equal(e2e_check(&rx, frame, DLC), E2E_ECRC);
    assert_int_equal(e2e_check(&rx, frame, 7u), E2E_ELENGTH);
    assert_int_equal(e2e_check(&rx, frame, 0u), E2E_ELENGTH);
    assert_int_equal(rx.counters.length_errors, 2u);
    frame[1] = (uint8_t)((frame[1] & 0xF0u) | 0x0Fu);
    frame[0] = e2e_frame_crc(DATA_ID, frame, DLC);
    assert_int_equal(e2e_check(&rx, frame, DLC), E2E_ECOUNTER);
    assert_int_equal(rx.counters.counter_errors, 1u);
    assert_int_equal(e2e_check(NULL, frame, DLC), E2E_EARG);
    assert_int_equal(e2e_check(&rx, NULL, DLC), E2E_EARG);
    assert_int_equal(rx.counters.ok, 0u);
}

static void test_e2e_resync_accepts_next_good_frame(void **state)
{
    (void)state;
    e2e_tx tx;
    e2e_rx rx;
    e2e_tx_init(&tx, DATA_ID);
    e2e_rx_init(&rx, DATA_ID, DLC, 0u); /* clamped to 1 */
    assert_int_equal(rx.max_delta, 1u);
    uint8_t frame[8];
    make_frame(&tx, frame, 0);
    assert_int_equal(e2e_check(&rx, frame, DLC), E2E_OK_INITIAL);
    e2e_rx_resync(&rx);
    assert_int_equal(e2e_check(&rx, frame, DLC), E2E_OK_INITIAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_e2e_crc8_sae_j1850_check_values),
        cmocka_unit_test(test_e2e_frame_crc_covers_data_id_then_bytes_after_crc),
        cmocka_unit_test(test_e2e_counter_counts_0_to_14_and_wraps),
        cmocka_unit_test(test_e2e_in_sequence_frames_accepted_across_wrap),
        cmocka_unit_test(test_e2e_repeated_frame_rejected_and_counted),
        cmocka_unit_test(test_e2e_skipped_frame_detected),
        cmocka_unit_test(test_e2e_corrupted_frame_rejected_for_every_single_bit_flip),
        cmocka_unit_test(test_e2e_foreign_data_id_length_and_counter_15_rejected),
        cmocka_unit_test(test_e2e_resync_accepts_next_good_frame),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
