/**
 * @file e2e.c
 * @brief AUTOSAR profile 11 style E2E protection (see e2e.h for the contract).
 */
#include "proto/e2e.h"

#define E2E_CRC_POLY 0x1Du
#define E2E_CRC_INIT 0xFFu
#define E2E_CRC_XOROUT 0xFFu
#define E2E_COUNTER_MODULO (E2E_COUNTER_MAX + 1u)

/* Bitwise, MSB first: 8 shifts per byte are cheaper in flash than a 256-byte table and fast
 * enough for a few thousand 8-byte frames per second. Works on the raw register (no xorout). */
static uint8_t crc8_update(uint8_t crc, const uint8_t *data, size_t len)
{
    for (size_t i = 0; i < len; i++) {
        crc = (uint8_t)(crc ^ data[i]);
        for (unsigned b = 0; b < 8u; b++) {
            if ((crc & 0x80u) != 0u) {
                crc = (uint8_t)((uint8_t)(crc << 1) ^ E2E_CRC_POLY);
            } else {
                crc = (uint8_t)(crc << 1);
            }
        }
    }
    return crc;
}

uint8_t e2e_crc8_sae_j1850(const uint8_t *data, size_t len)
{
    if (data == NULL) {
        len = 0;
    }
    return (uint8_t)(crc8_update(E2E_CRC_INIT, data, len) ^ E2E_CRC_XOROUT);
}

uint8_t e2e_frame_crc(uint16_t data_id, const uint8_t *frame, size_t dlc)
{
    const uint8_t id[2] = {(uint8_t)(data_id & 0xFFu), (uint8_t)(data_id >> 8)};
    uint8_t crc = crc8_update(E2E_CRC_INIT, id, sizeof id);
    if ((frame != NULL) && (dlc > 1u)) {
        crc = crc8_update(crc, &frame[1], dlc - 1u);
    }
    return (uint8_t)(crc ^ E2E_CRC_XOROUT);
}

void e2e_tx_init(e2e_tx *tx, uint16_t data_id)
{
    if (tx != NULL) {
        tx->data_id = data_id;
        tx->counter = 0;
    }
}

int e2e_protect(e2e_tx *tx, uint8_t *frame, size_t dlc)
{
    if ((tx == NULL) || (frame == NULL)) {
        return E2E_EARG;
    }
    if ((dlc < E2E_MIN_DLC) || (dlc > E2E_MAX_DLC)) {
        return E2E_ELENGTH;
    }
    const uint8_t counter = (uint8_t)(tx->counter % E2E_COUNTER_MODULO);
    frame[1] = (uint8_t)((frame[1] & 0xF0u) | counter);
    frame[0] = e2e_frame_crc(tx->data_id, frame, dlc);
    tx->counter = (uint8_t)((counter + 1u) % E2E_COUNTER_MODULO);
    return (int)counter;
}

void e2e_rx_init(e2e_rx *rx, uint16_t data_id, uint8_t dlc, uint8_t max_delta)
{
    if (rx == NULL) {
        return;
    }
    rx->data_id = data_id;
    rx->dlc = dlc;
    if (max_delta < 1u) {
        max_delta = 1u;
    } else if (max_delta > E2E_COUNTER_MAX) {
        max_delta = (uint8_t)E2E_COUNTER_MAX;
    }
    rx->max_delta = max_delta;
    rx->last_counter = 0;
    rx->synced = false;
    rx->counters = (e2e_counters){0};
}

void e2e_rx_resync(e2e_rx *rx)
{
    if (rx != NULL) {
        rx->synced = false;
    }
}

static void count(uint32_t *c, uint32_t n)
{
    *c = (*c > UINT32_MAX - n) ? UINT32_MAX : *c + n;
}

int e2e_check(e2e_rx *rx, const uint8_t *frame, size_t dlc)
{
    if ((rx == NULL) || (frame == NULL)) {
        return E2E_EARG;
    }
    if ((dlc < E2E_MIN_DLC) || (dlc > E2E_MAX_DLC) || (dlc != rx->dlc)) {
        count(&rx->counters.length_errors, 1u);
        return E2E_ELENGTH;
    }
    if (frame[0] != e2e_frame_crc(rx->data_id, frame, dlc)) {
        count(&rx->counters.crc_errors, 1u);
        return E2E_ECRC;
    }
    const uint8_t counter = (uint8_t)(frame[1] & 0x0Fu);
    if (counter > E2E_COUNTER_MAX) {
        count(&rx->counters.counter_errors, 1u);
        return E2E_ECOUNTER;
    }
    if (!rx->synced) {
        rx->synced = true;
        rx->last_counter = counter;
        count(&rx->counters.ok, 1u);
        return E2E_OK_INITIAL;
    }
    const uint8_t delta =
        (uint8_t)((counter + E2E_COUNTER_MODULO - rx->last_counter) % E2E_COUNTER_MODULO);
    if (delta == 0u) {
        count(&rx->counters.repeated, 1u);
        return E2E_EREPEATED;
    }
    count(&rx->counters.lost, (uint32_t)delta - 1u);
    rx->last_counter = counter;
    if (delta > rx->max_delta) {
        count(&rx->counters.wrong_sequence, 1u);
        return E2E_ESEQUENCE;
    }
    count(&rx->counters.ok, 1u);
    return (delta == 1u) ? E2E_OK : E2E_OK_SOME_LOST;
}

bool e2e_accepted(int result)
{
    return (result == E2E_OK) || (result == E2E_OK_SOME_LOST) || (result == E2E_OK_INITIAL);
}
