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
 * frame, and the board answers with the tick's telemetry, then its ACTUATOR frame. The
 * dispatch is pil_node.c, shared with the host twin wb-pil-board.
 *
 * "C" (close) ends the run: the board prints its counters on the semihosting console (QEMU's
 * stderr), one line
 *   PIL node=N ticks=T accepted=A ... state=E insn_per_tick=M.mm insn_max=X
 * (pil_node_stats, then the instruction counts)
 * and QEMU exits with status 0. The instruction counts are per control tick: from the SENSOR
 * line's last byte, the queued robot frames handled, the step, the telemetry and the actuator
 * frame encoded and written to the UART (not the reception of the bytes before it, which
 * waits on the host). With -icount shift=0 virtual
 * time advances 1 ns per instruction, and SysTick counts the 25 MHz CPU clock, calibrated at
 * start as in bench_step.c.
 */
#include <stdint.h>

#include "cmsdk_uart.h"
#include "pil_node.h"

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)

#define SH_WRITE0 0x04
#define SH_GET_CMDLINE 0x15

static pil_node pil;

static int semihost(int op, void *arg)
{
    register int r0 __asm("r0") = op;
    register void *r1 __asm("r1") = arg;
    __asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

static void sh_puts(const char *s) { (void)semihost(SH_WRITE0, (void *)(uintptr_t)s); }

static void put_field(const char *name, uint32_t v)
{
    char buf[12];
    sh_puts(name);
    sh_puts(pil_utoa(v, buf + sizeof buf));
}

/* node=N from the semihosting command line; 0 when absent or out of range. */
static uint8_t node_from_cmdline(void)
{
    static char cmd[64];
    /* the parameter block: buffer address, its size in; the length written out */
    uintptr_t blk[2] = {(uintptr_t)cmd, sizeof cmd - 1u};
    if (semihost(SH_GET_CMDLINE, blk) != 0) {
        return 0;
    }
    const uintptr_t len = blk[1] < sizeof cmd ? blk[1] : sizeof cmd - 1u;
    for (uintptr_t i = 0; i + 5u < len + 1u && cmd[i] != '\0'; i++) {
        if (cmd[i] == 'n' && cmd[i + 1] == 'o' && cmd[i + 2] == 'd' && cmd[i + 3] == 'e' &&
            cmd[i + 4] == '=' && cmd[i + 5] >= '1' && cmd[i + 5] <= '4') {
            return (uint8_t)(cmd[i + 5] - '0');
        }
    }
    return 0;
}

static uint32_t systick(void) { return SYST_CVR & 0xFFFFFFu; }

/* SysTick ticks per 2000 instructions (the calibration of bench_step.c); out of line, or the
 * NOP block pushes main's branches out of range. */
__attribute__((noinline)) static uint32_t calibrate(void)
{
    const uint32_t t0 = systick();
    __asm volatile(".rept 2000\n\tnop\n\t.endr" ::: "memory");
    return (t0 - systick()) & 0xFFFFFFu;
}

static void report(uint64_t insn_x100_sum, uint32_t insn_max)
{
    static char line[200];
    (void)pil_node_stats(&pil, line, sizeof line);
    sh_puts(line);
    const uint64_t mean = pil.ticks ? insn_x100_sum / pil.ticks : 0u;
    const char frac[3] = {(char)('0' + (mean % 100u) / 10u), (char)('0' + mean % 10u), '\0'};
    put_field(" insn_per_tick=", (uint32_t)(mean / 100u));
    sh_puts(".");
    sh_puts(frac);
    put_field(" insn_max=", insn_max);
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
    pil_node_init(&pil, node, cmsdk_uart_write);
    cmsdk_uart_init();
    uint32_t insn_max = 0;
    uint64_t insn_x100_sum = 0;
    for (;;) {
        const char c = cmsdk_uart_getc();
        const uint32_t t0 = systick();
        const pil_result r = pil_node_feed(&pil, c);
        if (r == PIL_CLOSED) {
            report(insn_x100_sum, insn_max);
            return 0;
        }
        if (r == PIL_TICK) {
            /* 24-bit down-counter: one tick is far below its 16.7 M-count wrap */
            const uint32_t dt = (t0 - systick()) & 0xFFFFFFu;
            const uint64_t insn_x100 = ((uint64_t)dt * 200000u) / cal;
            insn_x100_sum += insn_x100;
            if (insn_x100 / 100u > insn_max) {
                insn_max = (uint32_t)(insn_x100 / 100u);
            }
        }
    }
}
