/**
 * @file slcan.c
 * @brief SLCAN (Lawicel) line codec (see slcan.h for the contract).
 */
#include "proto/slcan.h"

#include <string.h>

static int hex_value(char c)
{
    if ((c >= '0') && (c <= '9')) {
        return c - '0';
    }
    if ((c >= 'A') && (c <= 'F')) {
        return c - 'A' + 10;
    }
    if ((c >= 'a') && (c <= 'f')) {
        return c - 'a' + 10;
    }
    return -1;
}

/* n <= 8 hex digits into *value; false if any is not a hex digit. */
static bool parse_hex(const char *s, size_t n, uint32_t *value)
{
    uint32_t v = 0;
    for (size_t i = 0; i < n; i++) {
        const int d = hex_value(s[i]);
        if (d < 0) {
            return false;
        }
        v = (v << 4) | (uint32_t)d;
    }
    *value = v;
    return true;
}

static int parse_frame(const char *line, size_t len, slcan_cmd *out)
{
    const char c = line[0];
    const bool extended = (c == 'T') || (c == 'R');
    const bool rtr = (c == 'r') || (c == 'R');
    const size_t id_digits = extended ? 8u : 3u;
    const size_t head = 1u + id_digits + 1u; /* command, ID, DLC */

    if (len < head) {
        return SLCAN_ELENGTH;
    }
    uint32_t id = 0;
    if (!parse_hex(&line[1], id_digits, &id)) {
        return SLCAN_EHEX;
    }
    if (id > (extended ? SLCAN_MAX_EXT_ID : SLCAN_MAX_STD_ID)) {
        return SLCAN_EID;
    }
    const char dlc_char = line[head - 1u];
    if ((dlc_char < '0') || (dlc_char > '8')) {
        return SLCAN_EDLC;
    }
    const uint8_t dlc = (uint8_t)(dlc_char - '0');
    const size_t data_digits = rtr ? 0u : 2u * (size_t)dlc;
    const size_t body = head + data_digits;
    if ((len != body) && (len != body + 4u)) {
        return SLCAN_ELENGTH;
    }
    for (size_t i = 0; i < dlc && !rtr; i++) {
        uint32_t byte = 0;
        if (!parse_hex(&line[head + 2u * i], 2u, &byte)) {
            return SLCAN_EHEX;
        }
        out->frame.data[i] = (uint8_t)byte;
    }
    if (len == body + 4u) {
        uint32_t ts = 0;
        if (!parse_hex(&line[body], 4u, &ts)) {
            return SLCAN_EHEX;
        }
        out->has_timestamp = true;
        out->timestamp = (uint16_t)ts;
    }
    out->kind = SLCAN_CMD_FRAME;
    out->frame.id = id;
    out->frame.dlc = dlc;
    out->frame.extended = extended;
    out->frame.rtr = rtr;
    return SLCAN_OK;
}

static int parse_line(const char *line, size_t len, slcan_cmd *out)
{
    if (len == 0u) {
        out->kind = SLCAN_CMD_EMPTY;
        return SLCAN_OK;
    }
    if (len > SLCAN_MAX_LINE - 1u) {
        return SLCAN_ELENGTH;
    }
    switch (line[0]) {
    case 't':
    case 'T':
    case 'r':
    case 'R':
        return parse_frame(line, len, out);
    case 'S':
    case 'Z': {
        if (len != 2u) {
            return SLCAN_ELENGTH;
        }
        const char max = (line[0] == 'S') ? '8' : '1';
        if ((line[1] < '0') || (line[1] > max)) {
            return SLCAN_EARGUMENT;
        }
        out->kind = (line[0] == 'S') ? SLCAN_CMD_BITRATE : SLCAN_CMD_TIMESTAMP;
        out->arg = (uint8_t)(line[1] - '0');
        return SLCAN_OK;
    }
    case 'O':
    case 'L':
    case 'C':
    case 'V':
    case 'N':
    case 'F':
        if (len != 1u) {
            return SLCAN_ELENGTH;
        }
        out->kind = (line[0] == 'O')   ? SLCAN_CMD_OPEN
                    : (line[0] == 'L') ? SLCAN_CMD_LISTEN
                    : (line[0] == 'C') ? SLCAN_CMD_CLOSE
                    : (line[0] == 'V') ? SLCAN_CMD_VERSION
                    : (line[0] == 'N') ? SLCAN_CMD_SERIAL
                                       : SLCAN_CMD_STATUS;
        return SLCAN_OK;
    default:
        return SLCAN_ECOMMAND;
    }
}

int slcan_parse(const char *line, size_t len, slcan_cmd *out)
{
    if ((out == NULL) || ((line == NULL) && (len > 0u))) {
        return SLCAN_EARG;
    }
    memset(out, 0, sizeof *out);
    if ((len > 0u) && (line[len - 1u] == '\r')) {
        len--;
    }
    const int rc = parse_line(line, len, out);
    if (rc != SLCAN_OK) {
        memset(out, 0, sizeof *out);
    }
    return rc;
}

int slcan_encode(const slcan_frame *frame, char *buf, size_t cap)
{
    static const char digits[] = "0123456789ABCDEF";
    if ((frame == NULL) || (buf == NULL)) {
        return SLCAN_EARG;
    }
    if (frame->id > (frame->extended ? SLCAN_MAX_EXT_ID : SLCAN_MAX_STD_ID)) {
        return SLCAN_EID;
    }
    if (frame->dlc > 8u) {
        return SLCAN_EDLC;
    }
    const size_t id_digits = frame->extended ? 8u : 3u;
    const size_t data_digits = frame->rtr ? 0u : 2u * (size_t)frame->dlc;
    const size_t n = 1u + id_digits + 1u + data_digits + 1u;
    if (cap < n) {
        return SLCAN_ENOSPACE;
    }
    size_t k = 0;
    static const char letter[2][2] = {{'t', 'T'}, {'r', 'R'}}; /* [rtr][extended] */
    buf[k++] = letter[frame->rtr ? 1 : 0][frame->extended ? 1 : 0];
    for (size_t i = id_digits; i > 0u; i--) {
        buf[k++] = digits[(frame->id >> (4u * (i - 1u))) & 0xFu];
    }
    buf[k++] = (char)('0' + frame->dlc);
    for (size_t i = 0; i < data_digits / 2u; i++) {
        buf[k++] = digits[frame->data[i] >> 4];
        buf[k++] = digits[frame->data[i] & 0xFu];
    }
    buf[k++] = '\r';
    return (int)k;
}

void slcan_reader_init(slcan_reader *r)
{
    if (r != NULL) {
        r->len = 0;
        r->overflow = false;
    }
}

int slcan_reader_push(slcan_reader *r, char c, slcan_cmd *out)
{
    if ((r == NULL) || (out == NULL)) {
        return SLCAN_EARG;
    }
    if (c == '\r') {
        const bool overflow = r->overflow;
        const size_t len = r->len;
        r->len = 0;
        r->overflow = false;
        if (overflow) {
            memset(out, 0, sizeof *out);
            return SLCAN_ELENGTH;
        }
        const int rc = slcan_parse(r->buf, len, out);
        return (rc == SLCAN_OK) ? 1 : rc;
    }
    if ((c == '\n') && (r->len == 0u) && !r->overflow) {
        return 0;
    }
    if (r->len < SLCAN_MAX_LINE - 1u) {
        r->buf[r->len++] = c;
    } else {
        r->overflow = true;
    }
    return 0;
}
