/*
 * pil_board.c - the arm joint board for processor-in-the-loop trials: the firmware application
 * (firmware/app), core and codec compiled for the Cortex-M3 (fixed point, mps2-an385) or the
 * Cortex-M4F (float, mps2-an386) and run under QEMU, its CAN frames carried over UART0 as SLCAN
 * (wb_slcan.h). Only this port differs from the STM32 images.
 *
 *   qemu-system-arm -M mps2-an386 -icount shift=0 -display none -monitor none \
 *     -semihosting-config enable=on,target=native,arg=node=3 \
 *     -chardev socket,id=s0,path=SOCK,server=on,wait=off -serial chardev:s0 -kernel pil_board.elf
 *
 * The node (1..4) comes from the semihosting command line ("node=N"). The board is driven as
 * the Linux board process drives it (ports/linux/armjoint_board.c): one plant SENSOR frame is
 * one control tick, and every robot-bus frame that arrived before it is handled first. On one
 * UART that order is the byte order: the bridge writes a tick's robot frames, then its SENSOR
 * frame, and the board answers with the tick's telemetry, then its ACTUATOR frame.
 *
 * "C" (close) ends the run: the board prints its counters on the semihosting console, one line
 *   PIL node=N ticks=T insn_per_tick=M.mm insn_max=X accepted=A rejected=R refused=F
 *       slcan_frames=S slcan_rejected=B filtered=U dropped=D state=E
 * and QEMU exits with status 0. The instruction counts are per control tick (robot frames,
 * step, telemetry, the actuator frame; not the UART reception): with -icount shift=0 virtual
 * time advances 1 ns per instruction, and SysTick counts the 25 MHz CPU clock, calibrated at
 * start as in bench_step.c.
 */
#include <stdint.h>

#include "cmsdk_uart.h"
#include "wb_board.h"
#include "wb_board_io.h"
#include "wb_can_gen.h"
#include "wb_slcan.h"

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)

#define SH_WRITE0 0x04
#define SH_GET_CMDLINE 0x15

/* Robot-bus frames queued for the next tick: more than a tick's setpoints, heartbeats and
 * mode frames from the master (a full ring drops and counts, like a full CAN mailbox). */
#define ROBOT_RING 32u

typedef struct {
    wb_can_frame q[ROBOT_RING];
    uint32_t head, count, dropped;
} ring;

static ring robot_rx;
static wb_can_frame sensor;
static uint8_t sensor_pending;
static wb_slcan_rx slcan;
static wb_board board;
static uint32_t filtered;

static int semihost(int op, void *arg)
{
    register int r0 __asm("r0") = op;
    register void *r1 __asm("r1") = arg;
    __asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

static void sh_puts(const char *s) { (void)semihost(SH_WRITE0, (void *)(uintptr_t)s); }

/* Decimal text of v at the end of buf; returns where it starts (no printf: no heap). */
static char *utoa10(uint32_t v, char *end)
{
    *--end = '\0';
    do {
        *--end = (char)('0' + v % 10u);
        v /= 10u;
    } while (v != 0u);
    return end;
}

static void put_field(const char *name, uint32_t v)
{
    char buf[12];
    sh_puts(name);
    sh_puts(utoa10(v, buf + sizeof buf));
}

/* node=N from the semihosting command line; 0 when absent or out of range. */
static uint8_t node_from_cmdline(void)
{
    static char cmd[64];
    struct {
        char *buf;
        int len;
    } blk = {cmd, (int)sizeof cmd - 1};
    if (semihost(SH_GET_CMDLINE, &blk) != 0) {
        return 0;
    }
    for (int i = 0; i + 5 < blk.len + 1 && cmd[i] != '\0'; i++) {
        if (cmd[i] == 'n' && cmd[i + 1] == 'o' && cmd[i + 2] == 'd' && cmd[i + 3] == 'e' &&
            cmd[i + 4] == '=' && cmd[i + 5] >= '1' && cmd[i + 5] <= '4') {
            return (uint8_t)(cmd[i + 5] - '0');
        }
    }
    return 0;
}

static int slcan_send(wb_bus *bus, const wb_can_frame *f)
{
    (void)bus;
    char line[WB_SLCAN_FRAME_CHARS];
    const uint32_t n = (uint32_t)wb_slcan_encode(f, line, sizeof line);
    if (n == 0u) {
        return -22; /* EINVAL: not a standard data frame */
    }
    cmsdk_uart_write(line, n);
    return 0;
}

/* The port never waits inside the application: frames are parsed before the tick runs. */
static int robot_recv(wb_bus *bus, wb_can_frame *f, long timeout_us)
{
    (void)bus;
    (void)timeout_us;
    if (robot_rx.count == 0u) {
        return 0;
    }
    *f = robot_rx.q[robot_rx.head];
    robot_rx.head = (robot_rx.head + 1u) % ROBOT_RING;
    robot_rx.count--;
    return 1;
}

static int plant_recv(wb_bus *bus, wb_can_frame *f, long timeout_us)
{
    (void)bus;
    (void)timeout_us;
    if (!sensor_pending) {
        return 0;
    }
    *f = sensor;
    sensor_pending = 0;
    return 1;
}

static wb_bus robot_bus = {slcan_send, robot_recv, 0};
static wb_bus plant_bus = {slcan_send, plant_recv, 0};

static uint32_t systick(void) { return SYST_CVR & 0xFFFFFFu; }

/* SysTick ticks per 2000 instructions (the calibration of bench_step.c). */
__attribute__((noinline)) static uint32_t calibrate(void)
{
    const uint32_t t0 = systick();
    __asm volatile(".rept 2000\n\tnop\n\t.endr" ::: "memory");
    return (t0 - systick()) & 0xFFFFFFu;
}

static void report(uint32_t ticks, uint64_t insn_x100_sum, uint32_t insn_max)
{
    const uint64_t mean = ticks ? insn_x100_sum / ticks : 0u;
    char frac[3] = {(char)('0' + (mean % 100u) / 10u), (char)('0' + mean % 10u), '\0'};
    put_field("PIL node=", board.cfg.node);
    put_field(" ticks=", ticks);
    put_field(" insn_per_tick=", (uint32_t)(mean / 100u));
    sh_puts(".");
    sh_puts(frac);
    put_field(" insn_max=", insn_max);
    put_field(" accepted=", board.accepted);
    put_field(" rejected=", board.rejected);
    put_field(" refused=", board.refused);
    put_field(" slcan_frames=", slcan.frames);
    put_field(" slcan_rejected=", slcan.rejected);
    put_field(" filtered=", filtered);
    put_field(" dropped=", robot_rx.dropped);
    put_field(" state=", (uint32_t)board.state);
    sh_puts("\n");
}

int main(void)
{
    const uint8_t node = node_from_cmdline();
    if (node == 0u) {
        sh_puts("pil_board: no node: give -semihosting-config ...,arg=node=N (N = 1..4)\n");
        return 2;
    }
    SYST_RVR = 0xFFFFFFu;
    SYST_CVR = 0;
    SYST_CSR = 5u; /* enable, processor clock, no interrupt */
    const uint32_t cal = calibrate();
    if (cal == 0u) {
        sh_puts("pil_board: SysTick did not advance: run QEMU with -icount shift=0\n");
        return 3;
    }
    wb_board_config cfg;
    wb_board_default_config(&cfg, node);
    wb_board_init(&board, &cfg);
    uint32_t ids[4];
    const unsigned nids = wb_board_rx_ids(&cfg, ids, 4);
    const uint32_t sensor_id = WB_SENSOR_ID_BASE + node;
    wb_slcan_init(&slcan, 0);
    cmsdk_uart_init();

    uint32_t ticks = 0, insn_max = 0;
    uint64_t insn_x100_sum = 0;
    for (;;) {
        wb_can_frame f;
        const wb_slcan_event e = wb_slcan_feed(&slcan, cmsdk_uart_getc(), &f);
        if (e == WB_SLCAN_OPEN || e == WB_SLCAN_BITRATE) {
            cmsdk_uart_putc('\r');
        } else if (e == WB_SLCAN_CLOSE) {
            cmsdk_uart_putc('\r');
            report(ticks, insn_x100_sum, insn_max);
            return 0;
        } else if (e == WB_SLCAN_ERROR) {
            cmsdk_uart_putc('\a');
        } else if (e == WB_SLCAN_FRAME && f.id == sensor_id) {
            sensor = f;
            sensor_pending = 1;
            const uint32_t t0 = systick();
            if (wb_board_service(&board, &robot_bus, &plant_bus) == 1) {
                const uint32_t dt = (t0 - systick()) & 0xFFFFFFu;
                const uint64_t insn_x100 = ((uint64_t)dt * 200000u) / cal;
                insn_x100_sum += insn_x100;
                if (insn_x100 / 100u > insn_max) {
                    insn_max = (uint32_t)(insn_x100 / 100u);
                }
                ticks++;
            }
        } else if (e == WB_SLCAN_FRAME) {
            unsigned mine = 0;
            for (unsigned i = 0; i < nids; i++) {
                mine |= (unsigned)(f.id == ids[i]);
            }
            if (!mine) {
                filtered++; /* another node's frame: a CAN acceptance filter drops it */
            } else if (robot_rx.count == ROBOT_RING) {
                robot_rx.dropped++;
            } else {
                robot_rx.q[(robot_rx.head + robot_rx.count) % ROBOT_RING] = f;
                robot_rx.count++;
            }
        }
    }
}
