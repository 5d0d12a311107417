/*
 * wb_socketcan.h - the wb_bus interface on Linux SocketCAN (AF_CAN raw sockets): vcan in HIL,
 * a real can0 on the robot. Kernel filters (CAN_RAW_FILTER) keep other nodes' frames out.
 */
#ifndef WB_SOCKETCAN_H
#define WB_SOCKETCAN_H

#include <stdint.h>

#include "wb_bus.h"

typedef struct {
    wb_bus iface;
    int fd;
    char ifname[16];
    uint64_t tx, rx, tx_errors;
} wb_socketcan;

/* Opens ifname. ids/masks: kernel acceptance filters (n = 0: receive everything). recv_own:
 * receive own frames too. Returns 0, or a negative errno with a message in err (size errlen). */
int wb_socketcan_open(wb_socketcan *s, const char *ifname, const uint32_t *ids,
                      const uint32_t *masks, unsigned n, int recv_own, char *err, unsigned errlen);
void wb_socketcan_close(wb_socketcan *s);

#endif
