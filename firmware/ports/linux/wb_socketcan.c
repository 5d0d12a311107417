#define _GNU_SOURCE
#include "wb_socketcan.h"

#include <errno.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

static int sc_send(wb_bus *b, const wb_can_frame *f)
{
    wb_socketcan *s = (wb_socketcan *)b->ctx;
    struct can_frame cf;
    memset(&cf, 0, sizeof cf);
    cf.can_id = f->id & CAN_SFF_MASK;
    cf.can_dlc = f->dlc;
    memcpy(cf.data, f->data, 8);
    /* vcan's default txqueuelen is small; on ENOBUFS wait for room briefly, bounded */
    for (int attempt = 0; attempt < 100; attempt++) {
        ssize_t n = write(s->fd, &cf, sizeof cf);
        if (n == (ssize_t)sizeof cf) {
            s->tx++;
            return 0;
        }
        if (n < 0 && errno == ENOBUFS) {
            struct pollfd p = {s->fd, POLLOUT, 0};
            (void)poll(&p, 1, 1);
            continue;
        }
        s->tx_errors++;
        return n < 0 ? -errno : -EIO;
    }
    s->tx_errors++;
    return -ENOBUFS;
}

static int sc_recv(wb_bus *b, wb_can_frame *f, long timeout_us)
{
    wb_socketcan *s = (wb_socketcan *)b->ctx;
    struct pollfd p = {s->fd, POLLIN, 0};
    int ms = timeout_us < 0 ? -1 : (int)((timeout_us + 999) / 1000);
    int r = poll(&p, 1, ms);
    if (r < 0) {
        return errno == EINTR ? 0 : -errno;
    }
    if (r == 0) {
        return 0;
    }
    struct can_frame cf;
    ssize_t n = read(s->fd, &cf, sizeof cf);
    if (n < 0) {
        return (errno == EAGAIN || errno == EINTR) ? 0 : -errno;
    }
    if (n != (ssize_t)sizeof cf || (cf.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG))) {
        return 0; /* not a classic data frame: not ours to interpret */
    }
    f->id = cf.can_id & CAN_SFF_MASK;
    f->dlc = cf.can_dlc > 8 ? 8 : cf.can_dlc;
    memcpy(f->data, cf.data, 8);
    s->rx++;
    return 1;
}

int wb_socketcan_open(wb_socketcan *s, const char *ifname, const uint32_t *ids,
                      const uint32_t *masks, unsigned n, int recv_own, char *err, unsigned errlen)
{
    memset(s, 0, sizeof *s);
    s->fd = -1;
    snprintf(s->ifname, sizeof s->ifname, "%s", ifname);
    int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (fd < 0) {
        int e = errno;
        snprintf(err, errlen, "socket(AF_CAN): %s%s", strerror(e),
                 e == EAFNOSUPPORT ? " (this kernel has no CAN: run under tools/vcan/vcan-run)" : "");
        return -e;
    }
    struct ifreq ifr;
    memset(&ifr, 0, sizeof ifr);
    snprintf(ifr.ifr_name, sizeof ifr.ifr_name, "%s", ifname);
    if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
        int e = errno;
        snprintf(err, errlen, "interface %s: %s", ifname, strerror(e));
        close(fd);
        return -e;
    }
    if (n > 0) {
        struct can_filter flt[16];
        unsigned k = n > 16 ? 16 : n;
        /* cppcheck follows only the n = 0 call sites here and calls the loop dead */
        // cppcheck-suppress knownConditionTrueFalse
        for (unsigned i = 0; i < k; i++) {
            flt[i].can_id = ids[i];
            flt[i].can_mask = (masks ? masks[i] : CAN_SFF_MASK) | CAN_EFF_FLAG | CAN_RTR_FLAG;
        }
        if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, flt, (socklen_t)(k * sizeof flt[0])) < 0) {
            int e = errno;
            snprintf(err, errlen, "CAN_RAW_FILTER on %s: %s", ifname, strerror(e));
            close(fd);
            return -e;
        }
    }
    int own = recv_own ? 1 : 0;
    (void)setsockopt(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own);
    int rcvbuf = 1 << 20;
    (void)setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    struct sockaddr_can addr;
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    if (bind(fd, (struct sockaddr *)&addr, sizeof addr) < 0) {
        int e = errno;
        snprintf(err, errlen, "bind %s: %s", ifname, strerror(e));
        close(fd);
        return -e;
    }
    s->fd = fd;
    s->iface.send = sc_send;
    s->iface.recv = sc_recv;
    s->iface.ctx = s;
    return 0;
}

void wb_socketcan_close(wb_socketcan *s)
{
    if (s->fd >= 0) {
        close(s->fd);
        s->fd = -1;
    }
}
