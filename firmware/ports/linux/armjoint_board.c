/*
 * armjoint_board.c - the arm joint board as a Linux process on SocketCAN (the HIL board).
 *
 *   armjoint-board --node N [--bus vcan0] [--plant vcan1] [options]
 *
 * It runs exactly the firmware's application (firmware/app) and control core: robot-bus frames
 * (planner <-> boards) on --bus, the emulated sensors and motor command on --plant. One sensor
 * frame is one control tick; before each tick every robot-bus frame already received is handled,
 * so a master that waits for its own frames to loop back before sending the next sensor frame
 * gets a deterministic run.
 *
 * The one wall-clock timer is the stall backstop (--stall-ms, wb_stall.h): board time stops when
 * the plant stops, so without it an ENABLED board would stay ENABLED, unwatched, when the
 * simulation dies. It does not touch the tick timing: a run whose plant never pauses that long
 * is the same with it or without it.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <getopt.h>
#include <net/if.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "wb_board.h"
#include "wb_board_io.h"
#include "wb_can_gen.h"
#include "wb_linux_cli.h"
#include "wb_socketcan.h"
#include "wb_stall.h"

static const char PROG[] = "armjoint-board"; /* in its messages */

static volatile sig_atomic_t stop_requested;
static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

static void usage(FILE *f, const char *argv0)
{
    fprintf(f,
            "usage: %s --node N [options]\n"
            "Arm joint board (firmware application and control core, backend %s) on SocketCAN.\n"
            "  --node N            joint node 1..4 (1 right shoulder pitch, 2 right elbow,\n"
            "                      3 left shoulder pitch, 4 left elbow)\n"
            "  --bus IF            robot bus interface (default vcan0)\n"
            "  --plant IF          HIL plant interface (default vcan1)\n"
            "  --period-us US      control period = one plant tick (default 1000)\n"
            "  --watchdog-ms MS    setpoint watchdog (default 100)\n"
            "  --telemetry-div N   ticks between telemetry frames (default 5)\n"
            "  --heartbeat-div N   ticks between heartbeats (default 100)\n"
            "  --stall-ms MS       wall-clock backstop: no SENSOR frame for MS ms while ENABLED\n"
            "                      -> SAFE (fault bit STALL), reason on stderr (default 20000;\n"
            "                      0 = off); far above the slowest lockstep tick in the QEMU\n"
            "                      guest\n"
            "  --idle-exit S       exit 0 after S seconds without a plant frame (default: never)\n"
            "  --stats FILE        write the frame counters and the longest wall-clock gap\n"
            "                      between ticks (longest_tick_gap_ms) as JSON on exit\n"
            "  --quiet             no progress output\n"
            "  --help              this text\n",
            argv0, AJC_BACKEND_NAME);
}

static void write_stats(const char *path, const wb_board *b, const wb_socketcan *bus,
                        const wb_socketcan *plant, double longest_gap_ms)
{
    static const char *names[WB_REJECT_CLASSES] = {"ok",    "length",  "crc",     "repeated",
                                                   "stale", "range",   "command", "node",
                                                   "unknown", "state"};
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "armjoint-board: cannot write %s: %s\n", path, strerror(errno));
        return;
    }
    fprintf(f, "{\"node\": %u, \"backend\": \"%s\", \"state\": %d, \"faults\": %u, "
               "\"ticks\": %u, \"accepted\": %u, \"refused\": %u, \"rejected\": %u, "
               "\"tx_dropped\": %u, \"bus_tx\": %llu, \"bus_rx\": %llu, \"plant_rx\": %llu, "
               "\"longest_tick_gap_ms\": %.1f, \"rejected_by\": {",
            b->cfg.node, AJC_BACKEND_NAME, (int)b->state, b->faults, b->tick, b->accepted,
            b->refused, b->rejected, b->tx_dropped, (unsigned long long)bus->tx,
            (unsigned long long)bus->rx, (unsigned long long)plant->rx, longest_gap_ms);
    for (int i = 1; i < WB_REJECT_CLASSES; i++) {
        fprintf(f, "%s\"%s\": %u", i > 1 ? ", " : "", names[i], b->rejected_by[i]);
    }
    fprintf(f, "}}\n");
    fclose(f);
}

static uint64_t now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (uint64_t)t.tv_sec * 1000000000u + (uint64_t)t.tv_nsec;
}

static const char *state_name(wb_state s)
{
    static const char *names[] = {"BOOT", "DISABLED", "ENABLED", "SAFE", "FAULT"};
    return (unsigned)s < 5u ? names[s] : "?";
}

int main(int argc, char **argv)
{
    long node = 0, period_us = 1000, watchdog_ms = 100, tdiv = 5, hdiv = 100, idle_exit = 0;
    long stall_ms = 20000;
    const char *bus_if = "vcan0", *plant_if = "vcan1", *stats = NULL;
    int quiet = 0;
    static const struct option opts[] = {
        {"node", required_argument, 0, 'n'},        {"bus", required_argument, 0, 'b'},
        {"plant", required_argument, 0, 'p'},       {"period-us", required_argument, 0, 'P'},
        {"watchdog-ms", required_argument, 0, 'w'}, {"telemetry-div", required_argument, 0, 't'},
        {"heartbeat-div", required_argument, 0, 'H'}, {"idle-exit", required_argument, 0, 'i'},
        {"stall-ms", required_argument, 0, 'S'},     {"stats", required_argument, 0, 's'},       {"quiet", no_argument, 0, 'q'},
        {"help", no_argument, 0, 'h'},              {0, 0, 0, 0}};
    int c, idx = -1;
    unsigned char given[sizeof opts / sizeof opts[0]] = {0};
    while ((c = getopt_long(argc, argv, "h", opts, &idx)) != -1) {
        if (idx >= 0 && opts[idx].has_arg && given[idx]++) {
            /* the last one silently winning would hide a typo in a launch script */
            fprintf(stderr, "armjoint-board: --%s given twice\n", opts[idx].name);
            return 2;
        }
        idx = -1;
        switch (c) {
        case 'n': node = wb_cli_long(PROG, "--node", optarg, 1, 4); break;
        case 'b': bus_if = optarg; break;
        case 'p': plant_if = optarg; break;
        case 'P': period_us = wb_cli_long(PROG, "--period-us", optarg, 10, 1000000); break;
        case 'w': watchdog_ms = wb_cli_long(PROG, "--watchdog-ms", optarg, 1, 60000); break;
        case 't': tdiv = wb_cli_long(PROG, "--telemetry-div", optarg, 1, 65535); break;
        case 'H': hdiv = wb_cli_long(PROG, "--heartbeat-div", optarg, 1, 65535); break;
        case 'i': idle_exit = wb_cli_long(PROG, "--idle-exit", optarg, 0, 86400); break;
        case 'S': stall_ms = wb_cli_long(PROG, "--stall-ms", optarg, 0, 3600000); break;
        case 's': stats = optarg; break;
        case 'q': quiet = 1; break;
        case 'h': usage(stdout, argv[0]); return 0;
        default: usage(stderr, argv[0]); return 2;
        }
    }
    if (optind < argc) {
        fprintf(stderr, "armjoint-board: unexpected argument '%s'\n", argv[optind]);
        return 2;
    }
    if (node == 0) {
        fprintf(stderr, "armjoint-board: --node is required (1..4)\n");
        usage(stderr, argv[0]);
        return 2;
    }
    /* SocketCAN interface names: 1..IFNAMSIZ-1 characters; the two buses must differ (a plant
     * frame on the robot bus would be taken for robot traffic) */
    const char *ifs[2] = {bus_if, plant_if}, *opt_of[2] = {"--bus", "--plant"};
    for (int k = 0; k < 2; ++k) {
        size_t len = strlen(ifs[k]);
        if (len == 0 || len >= IFNAMSIZ) {
            fprintf(stderr, "armjoint-board: %s '%s': an interface name has 1 to %d characters\n",
                    opt_of[k], ifs[k], IFNAMSIZ - 1);
            return 2;
        }
    }
    if (strcmp(bus_if, plant_if) == 0) {
        fprintf(stderr, "armjoint-board: --bus and --plant are both '%s': the robot bus and the "
                        "plant bus are two interfaces\n", bus_if);
        return 2;
    }

    wb_board_config cfg;
    wb_board_default_config(&cfg, (uint8_t)node);
    cfg.period_ns = (uint32_t)(period_us * 1000);
    long wd_ticks = (watchdog_ms * 1000 + period_us - 1) / period_us;
    cfg.watchdog_ticks = (uint32_t)(wd_ticks < 1 ? 1 : wd_ticks);
    cfg.telemetry_div = (uint16_t)tdiv;
    cfg.heartbeat_div = (uint16_t)hdiv;
    static wb_board board;
    wb_board_init(&board, &cfg);

    uint32_t ids[4], masks[4] = {0x7FF, 0x7FF, 0x7FF, 0x7FF};
    unsigned nids = wb_board_rx_ids(&cfg, ids, 4);
    char err[160];
    wb_socketcan bus, plant;
    if (wb_socketcan_open(&bus, bus_if, ids, masks, nids, 0, err, sizeof err) < 0) {
        fprintf(stderr, "armjoint-board node %ld: %s\n", node, err);
        return 1;
    }
    uint32_t sid = WB_SENSOR_ID_BASE + (uint32_t)node, smask = 0x7FF;
    if (wb_socketcan_open(&plant, plant_if, &sid, &smask, 1, 0, err, sizeof err) < 0) {
        fprintf(stderr, "armjoint-board node %ld: %s\n", node, err);
        wb_socketcan_close(&bus);
        return 1;
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    if (!quiet) {
        fprintf(stderr, "armjoint-board node %ld (%s): bus %s, plant %s, period %ld us, "
                        "watchdog %u ticks, stall backstop %ld ms\n",
                node, AJC_BACKEND_NAME, bus_if, plant_if, period_us, cfg.watchdog_ticks,
                stall_ms);
    }

    int rc = 0;
    double last_plant = wb_monotonic_s();
    wb_stall stall;
    wb_stall_init(&stall, (uint32_t)stall_ms);
    double longest_gap_ms = 0;
    while (!stop_requested) {
        struct pollfd p[2] = {{bus.fd, POLLIN, 0}, {plant.fd, POLLIN, 0}};
        int r = poll(p, 2, wb_stall_poll_ms(&stall, now_ns(), 100));
        if (r < 0 && errno != EINTR) {
            fprintf(stderr, "armjoint-board node %ld: poll: %s\n", node, strerror(errno));
            rc = 1;
            break;
        }
        const uint32_t ticks_before = board.tick;
        if (r > 0 && wb_board_service(&board, &bus.iface, &plant.iface) == 1) {
            last_plant = wb_monotonic_s();
        }
        if (board.tick != ticks_before) {
            /* a tick ran (a malformed frame does not count); the longest wall-clock gap between
             * ticks goes into --stats: what --stall-ms must stay above */
            const uint64_t tn = now_ns();
            if (stall.armed && (double)(tn - stall.last_ns) * 1e-6 > longest_gap_ms) {
                longest_gap_ms = (double)(tn - stall.last_ns) * 1e-6;
            }
            wb_stall_feed(&stall, tn);
        }
        const uint64_t t = now_ns();
        if (wb_stall_check(&stall, t)) {
            /* always said, --quiet or not: it is why the arm went soft */
            const wb_state was = board.state;
            const int safe = wb_board_plant_stalled(&board);
            wb_board_flush_tx(&board, &bus.iface);
            fprintf(stderr,
                    "armjoint-board node %ld: plant stalled: no SENSOR frame for %llu ms "
                    "(--stall-ms %ld) after tick %u; state %s%s\n",
                    node, (unsigned long long)wb_stall_silence_ms(&stall, t), stall_ms,
                    board.tick, state_name(was),
                    safe ? " -> SAFE (fault bit STALL)" : " kept (SAFE is entered from ENABLED only)");
        }
        if (idle_exit > 0 && wb_monotonic_s() - last_plant > (double)idle_exit) {
            if (!quiet) {
                fprintf(stderr, "armjoint-board node %ld: no plant frame for %ld s, exiting\n",
                        node, idle_exit);
            }
            break;
        }
    }
    if (stats) {
        write_stats(stats, &board, &bus, &plant, longest_gap_ms);
    }
    if (!quiet) {
        fprintf(stderr, "armjoint-board node %ld: %u ticks, state %d, %u accepted, %u rejected, "
                        "%u refused\n",
                node, board.tick, (int)board.state, board.accepted, board.rejected, board.refused);
    }
    wb_socketcan_close(&bus);
    wb_socketcan_close(&plant);
    return rc;
}
