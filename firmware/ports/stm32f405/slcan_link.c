/* SLCAN transport: see slcan_link.h. */
#include "slcan_link.h"

#include <string.h>

int slink_init(slink_t *l, slink_write_fn write, void *user, bool start_open)
{
    if (l == NULL || write == NULL) {
        return SLINK_EARG;
    }
    memset(l, 0, sizeof *l);
    slcan_reader_init(&l->reader);
    l->write = write;
    l->user = user;
    l->open = start_open;
    l->bitrate_code = 8u; /* 1 Mbit/s, the vehicle bus */
    return SLINK_OK;
}

static void reply(const slink_t *l, const char *s)
{
    l->write(l->user, s, strlen(s));
}

int slink_push(slink_t *l, char c, slcan_frame *out)
{
    if (l == NULL || out == NULL) {
        return SLINK_EARG;
    }
    slcan_cmd cmd;
    const int rc = slcan_reader_push(&l->reader, c, &cmd);
    if (rc == 0) {
        return 0;
    }
    if (rc < 0) {
        ++l->stats.rx_errors;
        reply(l, "\a");
        return 0;
    }
    if (cmd.kind == SLCAN_CMD_FRAME) {
        if (!l->open || l->listen_only) {
            ++l->stats.rx_closed;
            reply(l, "\a");
            return 0;
        }
        ++l->stats.rx_frames;
        *out = cmd.frame;
        return 1;
    }
    ++l->stats.commands;
    switch (cmd.kind) {
    case SLCAN_CMD_OPEN:
        l->open = true;
        l->listen_only = false;
        reply(l, "\r");
        break;
    case SLCAN_CMD_LISTEN:
        l->open = true;
        l->listen_only = true;
        reply(l, "\r");
        break;
    case SLCAN_CMD_CLOSE:
        l->open = false;
        l->listen_only = false;
        reply(l, "\r");
        break;
    case SLCAN_CMD_BITRATE:
        l->bitrate_code = cmd.arg;
        reply(l, "\r");
        break;
    case SLCAN_CMD_TIMESTAMP:
        l->timestamps = cmd.arg != 0u;
        reply(l, "\r");
        break;
    case SLCAN_CMD_VERSION:
        reply(l, "V1013\r");
        break;
    case SLCAN_CMD_SERIAL:
        reply(l, "NROV1\r");
        break;
    case SLCAN_CMD_STATUS:
        reply(l, "F00\r");
        break;
    case SLCAN_CMD_EMPTY:
        reply(l, "\r");
        break;
    case SLCAN_CMD_FRAME:
    default:
        break;
    }
    return 0;
}

int slink_send(slink_t *l, const slcan_frame *f)
{
    if (l == NULL || f == NULL) {
        return SLINK_EARG;
    }
    if (!l->open) {
        ++l->stats.tx_closed;
        return SLINK_ECLOSED;
    }
    char line[SLCAN_MAX_LINE];
    const int n = slcan_encode(f, line, sizeof line);
    if (n < 0) {
        return SLINK_EFRAME;
    }
    l->write(l->user, line, (size_t)n);
    ++l->stats.tx_frames;
    return SLINK_OK;
}
