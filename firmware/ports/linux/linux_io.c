/* rov_board transports: see linux_io.h. */
#include "linux_io.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <arpa/inet.h>
#include <net/if.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/ioctl.h>
#include <sys/socket.h>

#include <linux/can.h>
#include <linux/can/raw.h>

static void lio_reset(lio_t *l)
{
    memset(l, 0, sizeof *l);
    l->fd = -1;
    l->listen_fd = -1;
    l->keep_fd = -1;
    slcan_reader_init(&l->reader);
}

static int set_nonblock(int fd)
{
    const int fl = fcntl(fd, F_GETFL);
    return (fl < 0 || fcntl(fd, F_SETFL, fl | O_NONBLOCK) < 0) ? -1 : 0;
}

static int set_raw(int fd)
{
    struct termios tio;
    if (tcgetattr(fd, &tio) != 0) {
        return -1;
    }
    cfmakeraw(&tio);
    (void)cfsetispeed(&tio, B115200);
    (void)cfsetospeed(&tio, B115200);
    tio.c_cc[VMIN] = 0;
    tio.c_cc[VTIME] = 0;
    return tcsetattr(fd, TCSANOW, &tio);
}

int lio_open_socketcan(lio_t *l, const char *ifname)
{
    lio_reset(l);
    const int s = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (s < 0) {
        fprintf(stderr, "rov_board: SocketCAN unavailable (socket(PF_CAN, SOCK_RAW, CAN_RAW): %s)\n",
                strerror(errno));
        return -1;
    }
    struct ifreq ifr;
    memset(&ifr, 0, sizeof ifr);
    snprintf(ifr.ifr_name, sizeof ifr.ifr_name, "%s", ifname);
    if (ioctl(s, SIOCGIFINDEX, &ifr) < 0) {
        fprintf(stderr, "rov_board: no CAN interface %s: %s\n", ifname, strerror(errno));
        close(s);
        return -1;
    }
    struct sockaddr_can addr;
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    if (bind(s, (struct sockaddr *)&addr, sizeof addr) < 0 || set_nonblock(s) < 0) {
        fprintf(stderr, "rov_board: bind %s: %s\n", ifname, strerror(errno));
        close(s);
        return -1;
    }
    l->kind = LIO_SOCKETCAN;
    l->fd = s;
    l->open = true;
    snprintf(l->path, sizeof l->path, "%s", ifname);
    return 0;
}

int lio_open_pty(lio_t *l)
{
    lio_reset(l);
    const int m = posix_openpt(O_RDWR | O_NOCTTY);
    if (m < 0 || grantpt(m) != 0 || unlockpt(m) != 0) {
        fprintf(stderr, "rov_board: cannot create a pty: %s\n", strerror(errno));
        if (m >= 0) {
            close(m);
        }
        return -1;
    }
    const char *name = ptsname(m);
    if (name == NULL) {
        fprintf(stderr, "rov_board: ptsname: %s\n", strerror(errno));
        close(m);
        return -1;
    }
    snprintf(l->path, sizeof l->path, "%s", name);
    /* Our own slave fd: raw mode before any host opens it (no echo of our output back to us),
     * and the pair survives a host that closes and reopens the port. */
    const int s = open(l->path, O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (s < 0 || set_raw(s) != 0 || set_nonblock(m) != 0) {
        fprintf(stderr, "rov_board: pty set-up %s: %s\n", l->path, strerror(errno));
        if (s >= 0) {
            close(s);
        }
        close(m);
        return -1;
    }
    l->kind = LIO_SLCAN_FD;
    l->fd = m;
    l->keep_fd = s;
    return 0;
}

int lio_open_serial(lio_t *l, const char *path)
{
    lio_reset(l);
    const int fd = open(path, O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (fd < 0) {
        fprintf(stderr, "rov_board: open %s: %s\n", path, strerror(errno));
        return -1;
    }
    if (isatty(fd) && set_raw(fd) != 0) {
        fprintf(stderr, "rov_board: termios %s: %s\n", path, strerror(errno));
        close(fd);
        return -1;
    }
    l->kind = LIO_SLCAN_FD;
    l->fd = fd;
    snprintf(l->path, sizeof l->path, "%s", path);
    return 0;
}

int lio_open_tcp_server(lio_t *l, uint16_t port)
{
    lio_reset(l);
    const int s = socket(AF_INET, SOCK_STREAM, 0);
    if (s < 0) {
        fprintf(stderr, "rov_board: socket: %s\n", strerror(errno));
        return -1;
    }
    const int one = 1;
    (void)setsockopt(s, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    struct sockaddr_in a;
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    if (bind(s, (struct sockaddr *)&a, sizeof a) < 0 || listen(s, 1) < 0 ||
        getsockname(s, (struct sockaddr *)&a, &len) < 0 || set_nonblock(s) < 0) {
        fprintf(stderr, "rov_board: tcp 127.0.0.1:%u: %s\n", (unsigned)port, strerror(errno));
        close(s);
        return -1;
    }
    l->kind = LIO_SLCAN_TCP;
    l->listen_fd = s;
    snprintf(l->path, sizeof l->path, "127.0.0.1:%u", (unsigned)ntohs(a.sin_port));
    return 0;
}

void lio_set_open(lio_t *l, bool open)
{
    l->open = open;
    l->listen_only = false;
}

int lio_poll_fd(const lio_t *l)
{
    if (l->kind == LIO_SLCAN_TCP && l->fd < 0) {
        return l->listen_fd;
    }
    return l->fd;
}

/* Writes all of buf or drops it (peer not reading); waits at most ~20 ms for room. */
static int write_all(lio_t *l, const char *buf, size_t len)
{
    size_t off = 0;
    int waits = 0;
    while (off < len && l->fd >= 0) {
        const ssize_t w = write(l->fd, buf + off, len - off);
        if (w > 0) {
            off += (size_t)w;
            continue;
        }
        if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) && waits < 20) {
            struct pollfd p = {l->fd, POLLOUT, 0};
            (void)poll(&p, 1, 1);
            ++waits;
            continue;
        }
        return -1;
    }
    return off == len ? 0 : -1;
}

static void reply(lio_t *l, const char *s)
{
    (void)write_all(l, s, strlen(s));
}

static void slcan_command(lio_t *l, const slcan_cmd *c,
                          void (*cb)(void *user, const lio_frame *f), void *user)
{
    switch (c->kind) {
    case SLCAN_CMD_FRAME: {
        if (!l->open || l->listen_only) {
            ++l->stats.rx_closed;
            reply(l, "\a");
            return;
        }
        lio_frame f;
        memset(&f, 0, sizeof f);
        f.id = c->frame.id;
        f.dlc = c->frame.dlc;
        f.extended = c->frame.extended;
        f.rtr = c->frame.rtr;
        memcpy(f.data, c->frame.data, sizeof f.data);
        ++l->stats.rx_frames;
        reply(l, f.extended ? "Z\r" : "z\r");
        cb(user, &f);
        return;
    }
    case SLCAN_CMD_OPEN: lio_set_open(l, true); break;
    case SLCAN_CMD_LISTEN:
        l->open = true;
        l->listen_only = true;
        break;
    case SLCAN_CMD_CLOSE: lio_set_open(l, false); break;
    case SLCAN_CMD_BITRATE:
    case SLCAN_CMD_TIMESTAMP:
    case SLCAN_CMD_EMPTY: break;
    case SLCAN_CMD_VERSION: ++l->stats.slcan_commands; reply(l, "V1013\r"); return;
    case SLCAN_CMD_SERIAL: ++l->stats.slcan_commands; reply(l, "NROVB\r"); return;
    case SLCAN_CMD_STATUS: ++l->stats.slcan_commands; reply(l, "F00\r"); return;
    default: break;
    }
    ++l->stats.slcan_commands;
    reply(l, "\r");
}

static void drop_client(lio_t *l)
{
    if (l->fd >= 0) {
        close(l->fd);
    }
    l->fd = -1;
    lio_set_open(l, false);
    slcan_reader_init(&l->reader);
}

int lio_service(lio_t *l, void (*cb)(void *user, const lio_frame *f), void *user)
{
    if (l->kind == LIO_SLCAN_TCP && l->fd < 0) {
        const int c = accept(l->listen_fd, NULL, NULL);
        if (c < 0) {
            return 0;
        }
        const int one = 1;
        (void)setsockopt(c, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
        (void)set_nonblock(c);
        l->fd = c;
        lio_set_open(l, false);
        slcan_reader_init(&l->reader);
        fprintf(stderr, "rov_board: slcan tcp client connected\n");
        return 0;
    }
    if (l->kind == LIO_SOCKETCAN) {
        for (int i = 0; i < 256; ++i) {
            struct can_frame cf;
            const ssize_t r = read(l->fd, &cf, sizeof cf);
            if (r != (ssize_t)sizeof cf) {
                return (r < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) ? -1 : 0;
            }
            lio_frame f;
            memset(&f, 0, sizeof f);
            f.extended = (cf.can_id & CAN_EFF_FLAG) != 0u;
            f.rtr = (cf.can_id & CAN_RTR_FLAG) != 0u;
            f.id = cf.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
            f.dlc = cf.can_dlc > 8u ? 8u : cf.can_dlc;
            memcpy(f.data, cf.data, f.dlc);
            ++l->stats.rx_frames;
            if ((cf.can_id & CAN_ERR_FLAG) == 0u) {
                cb(user, &f);
            }
        }
        return 0;
    }
    char buf[512];
    for (;;) {
        const ssize_t r = read(l->fd, buf, sizeof buf);
        if (r == 0) {
            if (l->kind == LIO_SLCAN_TCP) {
                fprintf(stderr, "rov_board: slcan tcp client disconnected\n");
                drop_client(l);
                return 0;
            }
            return 0;
        }
        if (r < 0) {
            if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) {
                return 0;
            }
            if (l->kind == LIO_SLCAN_TCP) {
                drop_client(l);
                return 0;
            }
            /* pty master: EIO when no slave is open (we keep one, so this is a real error). */
            return errno == EIO ? 0 : -1;
        }
        for (ssize_t i = 0; i < r; ++i) {
            slcan_cmd cmd;
            const int rc = slcan_reader_push(&l->reader, buf[i], &cmd);
            if (rc < 0) {
                ++l->stats.slcan_errors;
                reply(l, "\a");
            } else if (rc > 0) {
                slcan_command(l, &cmd, cb, user);
            }
        }
    }
}

int lio_send(lio_t *l, uint32_t id, const uint8_t *data, uint8_t dlc)
{
    if (l->kind == LIO_SOCKETCAN) {
        struct can_frame cf;
        memset(&cf, 0, sizeof cf);
        cf.can_id = id & CAN_SFF_MASK;
        cf.can_dlc = dlc;
        memcpy(cf.data, data, dlc);
        if (write(l->fd, &cf, sizeof cf) != (ssize_t)sizeof cf) {
            ++l->stats.tx_dropped;
            return -1;
        }
        ++l->stats.tx_frames;
        return 0;
    }
    if (l->fd < 0 || !l->open) {
        ++l->stats.tx_dropped;
        return -1;
    }
    slcan_frame f;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.dlc = dlc;
    memcpy(f.data, data, dlc);
    char line[SLCAN_MAX_LINE];
    const int len = slcan_encode(&f, line, sizeof line);
    if (len < 0 || write_all(l, line, (size_t)len) != 0) {
        ++l->stats.tx_dropped;
        return -1;
    }
    ++l->stats.tx_frames;
    return 0;
}

void lio_close(lio_t *l)
{
    if (l->keep_fd >= 0) {
        /* pty: closing the master flushes what the host has not read yet; give it up to
         * 200 ms to take the last frames (the zero ThrusterCmd). */
        struct timespec ms = {0, 1000000L};
        for (int i = 0; i < 20; ++i) {
            (void)nanosleep(&ms, NULL); /* pty writes reach the slave's queue asynchronously */
        }
        for (int i = 0; i < 200; ++i) {
            int pending = 0;
            if (ioctl(l->keep_fd, FIONREAD, &pending) != 0 || pending <= 0) {
                break;
            }
            (void)nanosleep(&ms, NULL);
        }
    }
    if (l->fd >= 0) {
        close(l->fd);
    }
    if (l->listen_fd >= 0) {
        close(l->listen_fd);
    }
    if (l->keep_fd >= 0) {
        close(l->keep_fd);
    }
    l->fd = l->listen_fd = l->keep_fd = -1;
}
