/**
 * @file slcan_link.h
 * @brief CAN over a serial line: the board acts as a Lawicel/SLCAN adapter on its UART, so a
 *        host's python-can `slcan` interface (or any SLCAN tool) sees the board's CAN frames.
 *
 * The line codec is the core's proto/slcan.h; this is only the transport around it: bytes in
 * (slink_push), frames and command replies out through a write callback, adapter semantics:
 *   - "O"/"L" open the channel, "C" closes it; frames are sent to the host only while open
 *     (unless start_open), frames from the host are accepted only while open;
 *   - every command is answered "\r" (ok) or "\a" (error), as python-can expects;
 *     "V" -> "V1013\r", "N" -> "NROV1\r", "F" -> "F00\r", "Sn" accepted and remembered
 *     (the bit rate of a serial link is the UART's: Sn changes nothing on the wire);
 *   - a received frame is answered with nothing (adapters ack transmit requests with "z\r" /
 *     "Z\r" only when auto-poll is on; python-can does not need it).
 * Portable C99, no globals: the on-target tests drive it with a fake UART.
 */
#ifndef ROV_SLCAN_LINK_H
#define ROV_SLCAN_LINK_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "proto/slcan.h"

/** Writes len bytes to the serial line (blocking, bounded). */
typedef void (*slink_write_fn)(void *user, const char *buf, size_t len);

typedef struct {
    uint32_t rx_frames;   /**< frames decoded from the host */
    uint32_t rx_errors;   /**< malformed lines (answered "\a") */
    uint32_t rx_closed;   /**< frames from the host dropped because the channel was closed */
    uint32_t tx_frames;   /**< frames sent to the host */
    uint32_t tx_closed;   /**< frames not sent because the channel was closed */
    uint32_t commands;    /**< non-frame commands handled */
} slink_stats;

typedef struct {
    slcan_reader reader;
    slink_write_fn write;
    void *user;
    bool open;
    bool listen_only;
    uint8_t bitrate_code;
    bool timestamps;
    slink_stats stats;
} slink_t;

#define SLINK_OK 0
#define SLINK_EARG (-2)
#define SLINK_ECLOSED (-3) /**< channel closed: frame not sent */
#define SLINK_EFRAME (-4)  /**< frame invalid for the codec (id, dlc) */

/** Sets up l with write (not NULL) and its user pointer; start_open forwards frames before the
 *  host's "O" (benches that never send one). Returns SLINK_OK or SLINK_EARG. */
int slink_init(slink_t *l, slink_write_fn write, void *user, bool start_open);

/**
 * Feeds one received byte. Returns 1 when c completed a frame from the host (written to *out),
 * 0 otherwise (incomplete line, or a command, answered through write), SLINK_EARG on NULL.
 * O(1) per byte, O(line) at a line end.
 */
int slink_push(slink_t *l, char c, slcan_frame *out);

/** Sends one frame as an SLCAN line. Returns SLINK_OK, SLINK_ECLOSED, SLINK_EFRAME, SLINK_EARG.
 *  Listen-only ("L") still forwards bus frames to the host: it only forbids the host sending. */
int slink_send(slink_t *l, const slcan_frame *f);

#endif /* ROV_SLCAN_LINK_H */
