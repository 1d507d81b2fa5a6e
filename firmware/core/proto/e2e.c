/**
 * @file e2e.c
 * @brief AUTOSAR profile 11 style E2E protection (see e2e.h for the contract).
 */
#include "proto/e2e.h"

#define E2E_CRC_POLY 0x1Du
#define E2E_CRC_INIT 0xFFu
#define E2E_CRC_XOROUT 0xFFu
#define E2E_COUNTER_MODULO (E2E_COUNTER_MAX + 1u)

/* CRC-8 SAE J1850 (poly 0x1D, MSB first) one byte at a time from a 256-entry table: entry b
 * is the register after shifting b through the polynomial eight times (the bitwise definition,
 * generated once with a script; test_e2e and test_can_codec check the result against
 * crccheck's Crc8SaeJ1850). Every frame in and out of the board is checked, so the 256 bytes
 * of flash buy ~8x fewer instructions than the bitwise loop on the Cortex-M4.
 * Works on the raw register (no xorout). */
static const uint8_t k_crc8_table[256] = {
    0x00u, 0x1Du, 0x3Au, 0x27u, 0x74u, 0x69u, 0x4Eu, 0x53u, 0xE8u, 0xF5u, 0xD2u, 0xCFu,
    0x9Cu, 0x81u, 0xA6u, 0xBBu, 0xCDu, 0xD0u, 0xF7u, 0xEAu, 0xB9u, 0xA4u, 0x83u, 0x9Eu,
    0x25u, 0x38u, 0x1Fu, 0x02u, 0x51u, 0x4Cu, 0x6Bu, 0x76u, 0x87u, 0x9Au, 0xBDu, 0xA0u,
    0xF3u, 0xEEu, 0xC9u, 0xD4u, 0x6Fu, 0x72u, 0x55u, 0x48u, 0x1Bu, 0x06u, 0x21u, 0x3Cu,
    0x4Au, 0x57u, 0x70u, 0x6Du, 0x3Eu, 0x23u, 0x04u, 0x19u, 0xA2u, 0xBFu, 0x98u, 0x85u,
    0xD6u, 0xCBu, 0xECu, 0xF1u, 0x13u, 0x0Eu, 0x29u, 0x34u, 0x67u, 0x7Au, 0x5Du, 0x40u,
    0xFBu, 0xE6u, 0xC1u, 0xDCu, 0x8Fu, 0x92u, 0xB5u, 0xA8u, 0xDEu, 0xC3u, 0xE4u, 0xF9u,
    0xAAu, 0xB7u, 0x90u, 0x8Du, 0x36u, 0x2Bu, 0x0Cu, 0x11u, 0x42u, 0x5Fu, 0x78u, 0x65u,
    0x94u, 0x89u, 0xAEu, 0xB3u, 0xE0u, 0xFDu, 0xDAu, 0xC7u, 0x7Cu, 0x61u, 0x46u, 0x5Bu,
    0x08u, 0x15u, 0x32u, 0x2Fu, 0x59u, 0x44u, 0x63u, 0x7Eu, 0x2Du, 0x30u, 0x17u, 0x0Au,
    0xB1u, 0xACu, 0x8Bu, 0x96u, 0xC5u, 0xD8u, 0xFFu, 0xE2u, 0x26u, 0x3Bu, 0x1Cu, 0x01u,
    0x52u, 0x4Fu, 0x68u, 0x75u, 0xCEu, 0xD3u, 0xF4u, 0xE9u, 0xBAu, 0xA7u, 0x80u, 0x9Du,
    0xEBu, 0xF6u, 0xD1u, 0xCCu, 0x9Fu, 0x82u, 0xA5u, 0xB8u, 0x03u, 0x1Eu, 0x39u, 0x24u,
    0x77u, 0x6Au, 0x4Du, 0x50u, 0xA1u, 0xBCu, 0x9Bu, 0x86u, 0xD5u, 0xC8u, 0xEFu, 0xF2u,
    0x49u, 0x54u, 0x73u, 0x6Eu, 0x3Du, 0x20u, 0x07u, 0x1Au, 0x6Cu, 0x71u, 0x56u, 0x4Bu,
    0x18u, 0x05u, 0x22u, 0x3Fu, 0x84u, 0x99u, 0xBEu, 0xA3u, 0xF0u, 0xEDu, 0xCAu, 0xD7u,
    0x35u, 0x28u, 0x0Fu, 0x12u, 0x41u, 0x5Cu, 0x7Bu, 0x66u, 0xDDu, 0xC0u, 0xE7u, 0xFAu,
    0xA9u, 0xB4u, 0x93u, 0x8Eu, 0xF8u, 0xE5u, 0xC2u, 0xDFu, 0x8Cu, 0x91u, 0xB6u, 0xABu,
    0x10u, 0x0Du, 0x2Au, 0x37u, 0x64u, 0x79u, 0x5Eu, 0x43u, 0xB2u, 0xAFu, 0x88u, 0x95u,
    0xC6u, 0xDBu, 0xFCu, 0xE1u, 0x5Au, 0x47u, 0x60u, 0x7Du, 0x2Eu, 0x33u, 0x14u, 0x09u,
    0x7Fu, 0x62u, 0x45u, 0x58u, 0x0Bu, 0x16u, 0x31u, 0x2Cu, 0x97u, 0x8Au, 0xADu, 0xB0u,
    0xE3u, 0xFEu, 0xD9u, 0xC4u,
};

static uint8_t crc8_update(uint8_t crc, const uint8_t *data, size_t len)
{
    for (size_t i = 0; i < len; i++) {
        crc = k_crc8_table[(uint8_t)(crc ^ data[i])];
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
