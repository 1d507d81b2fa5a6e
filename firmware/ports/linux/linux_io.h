/**
 * @file linux_io.h
 * @brief rov_board's CAN transports on Linux: SocketCAN (CAN_RAW) and SLCAN over a pty it
 *        creates, a serial device, or a TCP server on 127.0.0.1. The SLCAN side behaves like a
 *        USB-CAN adapter (Lawicel): it answers O/L/C/Sn/V/N/F/Zn with '\r' (or its reply) and
 *        errors with '\a', acknowledges a transmitted frame with "z\r", and passes bus frames
 *        both ways only while the channel is open.
 *
 * Port code (not core): POSIX/Linux calls, stdio for diagnostics. One lio_t per process.
 */
#ifndef ROV_LINUX_IO_H
#define ROV_LINUX_IO_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "proto/slcan.h"

typedef enum { LIO_NONE = 0, LIO_SOCKETCAN, LIO_SLCAN_FD, LIO_SLCAN_TCP } lio_kind;

/** One received bus frame. extended / rtr frames are passed up for counting. */
typedef struct {
    uint32_t id;
    uint8_t dlc;
    bool extended;
    bool rtr;
    uint8_t data[8];
} lio_frame;

typedef struct {
    uint32_t rx_frames, tx_frames, tx_dropped, slcan_errors, slcan_commands, rx_closed;
} lio_stats;

typedef struct {
    lio_kind kind;
    int fd;        /**< data fd (SocketCAN socket, pty master, serial fd, TCP client), -1 none */
    int listen_fd; /**< TCP server socket, -1 otherwise */
    int keep_fd;   /**< pty: our own slave fd, keeps the pair alive between host sessions */
    bool open;     /**< SLCAN channel open (O / L), or always true for SocketCAN */
    bool listen_only;
    slcan_reader reader;
    lio_stats stats;
    char path[128]; /**< pty slave path / device / "127.0.0.1:PORT" */
} lio_t;

/** All return 0 or -1 with a message on stderr. */
int lio_open_socketcan(lio_t *l, const char *ifname);
/** Creates a pty pair; l->path receives the slave path (e.g. /dev/pts/3). */
int lio_open_pty(lio_t *l);
int lio_open_serial(lio_t *l, const char *path);
/** TCP server on 127.0.0.1:port (0 = any free port); l->path gets "127.0.0.1:PORT". */
int lio_open_tcp_server(lio_t *l, uint16_t port);
/** Starts the SLCAN channel open (as if the host had sent "O"). */
void lio_set_open(lio_t *l, bool open);

/** The fd to poll for input (client/data fd, or the listening socket while no client). */
int lio_poll_fd(const lio_t *l);

/**
 * Reads what is available (non-blocking) and hands each bus frame to cb. SLCAN commands are
 * answered here. A TCP client that hangs up is closed (the server listens again) and the
 * channel closes. Returns 0, or -1 on a fatal error (device gone).
 */
int lio_service(lio_t *l, void (*cb)(void *user, const lio_frame *f), void *user);

/** Sends a standard data frame (dropped, counted, while the SLCAN channel is closed or the peer
 *  cannot take it). Returns 0 when written. */
int lio_send(lio_t *l, uint32_t id, const uint8_t *data, uint8_t dlc);

void lio_close(lio_t *l);

#endif /* ROV_LINUX_IO_H */
