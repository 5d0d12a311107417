/* hil_master.c - the HIL script (tests/hil/hil_script.c) on SocketCAN vcan0/vcan1, against four
 * armjoint-board processes (tests/vcan/run_hil.sh starts them). */
#include <stdio.h>

#include "hil_script.h"
#include "wb_socketcan.h"

int main(void)
{
    char err[160];
    wb_socketcan bus, plant;
    if (wb_socketcan_open(&bus, "vcan0", NULL, NULL, 0, 1, err, sizeof err) < 0 ||
        wb_socketcan_open(&plant, "vcan1", NULL, NULL, 0, 0, err, sizeof err) < 0) {
        printf("hil_master: %s\n", err);
        return 2;
    }
    int rc = hil_script_run(&bus.iface, &plant.iface, NULL, NULL);
    wb_socketcan_close(&bus);
    wb_socketcan_close(&plant);
    return rc;
}
