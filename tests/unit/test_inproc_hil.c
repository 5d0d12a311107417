/*
 * test_inproc_hil.c - the HIL script (tests/hil/hil_script.c) against four boards in-process on
 * the in-process bus: the same frames and the same board code as over SocketCAN, no kernel.
 * tests/vcan/test_hil_vcan.py runs this too and checks that its summary (SAFE ticks, counts,
 * final plant state to 1e-9) is identical to the vcan run's.
 */
#include <stdio.h>

#include "hil_script.h"
#include "wb_board_io.h"
#include "wb_can_gen.h"
#include "wb_inproc_bus.h"

typedef struct {
    wb_board boards[4];
    wb_bus *robot[4], *plant[4];
} board_rack;

static void pump(void *ctx)
{
    board_rack *r = (board_rack *)ctx;
    for (int i = 0; i < 4; i++) {
        (void)wb_board_service(&r->boards[i], r->robot[i], r->plant[i]);
    }
}

int main(void)
{
    static wb_inproc_bus robot_bus, plant_bus;
    static board_rack rack;
    wb_inproc_init(&robot_bus);
    wb_inproc_init(&plant_bus);
    for (int i = 0; i < 4; i++) {
        wb_board_config cfg;
        wb_board_default_config(&cfg, (uint8_t)(i + 1));
        wb_board_init(&rack.boards[i], &cfg);
        rack.robot[i] = wb_inproc_open(&robot_bus, 0);
        rack.plant[i] = wb_inproc_open(&plant_bus, 0);
        /* the same acceptance filters as the SocketCAN board process */
        uint32_t ids[4];
        unsigned n = wb_board_rx_ids(&cfg, ids, 4);
        for (unsigned k = 0; k < n; k++) {
            (void)wb_inproc_add_filter(rack.robot[i], ids[k], 0x7FF);
        }
        (void)wb_inproc_add_filter(rack.plant[i], WB_SENSOR_ID_BASE + (uint32_t)(i + 1), 0x7FF);
    }
    wb_bus *master = wb_inproc_open(&robot_bus, 1);
    wb_bus *sim = wb_inproc_open(&plant_bus, 0);
    int rc = hil_script_run(master, sim, pump, &rack);
    for (int i = 0; i < 4; i++) {
        if (wb_inproc_dropped(rack.robot[i]) || wb_inproc_dropped(rack.plant[i])) {
            printf("FAIL: node %d lost frames to a full in-process queue\n", i + 1);
            rc = 1;
        }
    }
    printf("inproc_hil: %d passed, %d failed\n", rc == 0, rc != 0);
    return rc;
}
