/*
 * wb_bootloader.c - the joint board's bootloader as a Linux process on SocketCAN, with the
 * board's flash in a file (the HIL stand-in for the STM32 bootloader image).
 *
 *   wb-bootloader --node N --board stm32f446re|stm32f205rb --flash FILE [--bus vcan0] [options]
 *
 * It runs exactly the bootloader core of the MCU images (firmware/boot/wb_boot.c) on a NOR
 * flash emulated in memory (wb_boot_memflash) and written through to FILE: each programmed word
 * is in the file the moment it is written, so a killed process leaves the flash as a power cut
 * would, and the next start sees it. FILE is created erased (all 0xFF, the part's flash size)
 * when it does not exist; an existing file must have exactly that size.
 *
 * Reset behaviour, as on the board: the boot decision (wb_boot_startup: app slot valid, or
 * recovered from the staging slot) and then, if there is an application, a window of
 * --window-ms during which an ENTER command keeps the board in the bootloader. Without ENTER,
 * or on a BOOT command, it "jumps": it prints the booted image (board, version, length, CRC)
 * and exits 0, or execs the --exec command (e.g. the armjoint-board process) in its place.
 * Without a valid application it stays in the bootloader until killed.
 *
 * Exit status: 0 booted; 1 flash file error; 2 usage; 3 bus error.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "wb_boot.h"
#include "wb_boot_boards.h"
#include "wb_boot_memflash.h"
#include "wb_can_gen.h"
#include "wb_linux_cli.h"
#include "wb_socketcan.h"

static const char PROG[] = "wb-bootloader"; /* in its messages */

static void usage(FILE *f, const char *argv0)
{
    fprintf(f,
            "usage: %s --node N --board NAME --flash FILE [options]\n"
            "Joint board bootloader (firmware/boot) on SocketCAN, flash kept in FILE.\n"
            "  --node N         protocol node 1..4\n"
            "  --board NAME     stm32f446re (float application) or stm32f205rb (fixed)\n"
            "  --flash FILE     the board's flash; created erased (0xFF) if missing\n"
            "  --bus IF         CAN interface (default vcan0)\n"
            "  --window-ms MS   after reset, wait MS ms for ENTER before booting a valid\n"
            "                   application (default 500; 0 = boot at once)\n"
            "  --exec CMD...    on boot, exec CMD with its arguments (all remaining arguments)\n"
            "                   instead of exiting 0\n"
            "  --quiet          only the boot line and errors\n"
            "  --help           this text\n"
            "Exit status: 0 booted; 1 flash file error; 2 usage; 3 bus error.\n",
            argv0);
}

/* The flash file: read whole into a RAM image at start, every erase and program written
 * through with pwrite at once. (Not mmap: MAP_SHARED fails on the 9p file system the QEMU guest
 * of tools/vcan/vcan-run shares the host's files over.) */
static uint8_t g_mem[0x80000];
static wb_boot_flash g_flash_mem; /* the in-memory NOR flash the file mirrors */
static int g_fd = -1;
static wb_boot_memflash g_mf;

static int write_through(uint32_t addr, uint32_t len)
{
    uint32_t off = addr - WB_BOOT_FLASH_BASE;
    ssize_t n = pwrite(g_fd, g_mem + off, len, (off_t)off);
    if (n != (ssize_t)len) {
        fprintf(stderr, "wb-bootloader: flash file write at 0x%08x failed: %s\n", addr,
                n < 0 ? strerror(errno) : "short write");
        return -1;
    }
    return 0;
}

static int file_erase(void *ctx, uint32_t addr, uint32_t len)
{
    if (g_flash_mem.erase(ctx, addr, len) != 0) {
        return -1;
    }
    /* write back every sector the erase touched (the slots are whole sectors) */
    uint32_t start = WB_BOOT_FLASH_BASE;
    for (unsigned s = 0; s < g_mf.board->nsectors; s++) {
        uint32_t size = g_mf.board->sector_size[s];
        if (start < addr + len && addr < start + size && write_through(start, size) != 0) {
            return -1;
        }
        start += size;
    }
    return 0;
}

static int file_program(void *ctx, uint32_t addr, const uint8_t *data, uint32_t len)
{
    if (g_flash_mem.program(ctx, addr, data, len) != 0) {
        return -1;
    }
    return write_through(addr, len);
}

/* Opens FILE (creating it erased) and loads it into g_mem. 0, or -1 with a message. */
static int open_flash(const char *path, uint32_t size)
{
    int fd = open(path, O_RDWR);
    if (fd < 0 && errno == ENOENT) {
        /* Created under a temporary name and renamed, so that no half-erased file is left. */
        char tmp[4096];
        if (snprintf(tmp, sizeof tmp, "%s.tmp%ld", path, (long)getpid()) >= (int)sizeof tmp) {
            fprintf(stderr, "wb-bootloader: --flash: path too long\n");
            return -1;
        }
        int t = open(tmp, O_RDWR | O_CREAT | O_EXCL, 0644);
        if (t < 0) {
            fprintf(stderr, "wb-bootloader: cannot create %s: %s\n", tmp, strerror(errno));
            return -1;
        }
        memset(g_mem, 0xFF, size);
        if (write(t, g_mem, size) != (ssize_t)size || fsync(t) != 0 || rename(tmp, path) != 0) {
            fprintf(stderr, "wb-bootloader: cannot create %s: %s\n", path, strerror(errno));
            close(t);
            unlink(tmp);
            return -1;
        }
        fd = t;
    } else if (fd < 0) {
        fprintf(stderr, "wb-bootloader: cannot open %s: %s\n", path, strerror(errno));
        return -1;
    }
    struct stat st;
    if (fstat(fd, &st) != 0 || st.st_size != (off_t)size ||
        pread(fd, g_mem, size, 0) != (ssize_t)size) {
        fprintf(stderr, "wb-bootloader: %s: size %lld, want %u (the board's flash size)\n", path,
                (long long)st.st_size, size);
        close(fd);
        return -1;
    }
    g_fd = fd;
    return 0;
}

static const char *start_name(wb_boot_start s)
{
    return s == WB_BOOT_START_APP         ? "application valid"
           : s == WB_BOOT_START_RECOVERED ? "application recovered from the staging slot"
                                          : "no valid application";
}

/* The jump: one line naming the image, then exit or exec. */
static int boot(const uint8_t *mem, int node, char **exec_argv, wb_socketcan *bus)
{
    fw_image_header h;
    memcpy(&h, mem + (WB_BOOT_APP_ADDR - WB_BOOT_FLASH_BASE) + FW_IMAGE_HEADER_OFFSET, sizeof h);
    char board[sizeof h.board + 1];
    memcpy(board, h.board, sizeof h.board);
    board[sizeof h.board] = '\0';
    printf("wb-bootloader: node %d: booting %s %u.%u.%u backend %u, %u bytes, crc 0x%08x\n", node,
           board, h.fw_major, h.fw_minor, h.fw_patch, h.backend, h.image_length, h.crc32);
    fflush(stdout);
    wb_socketcan_close(bus);
    if (exec_argv && exec_argv[0]) {
        execvp(exec_argv[0], exec_argv);
        fprintf(stderr, "wb-bootloader: cannot exec %s: %s\n", exec_argv[0], strerror(errno));
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    long node = 0, window_ms = 500;
    const char *bus_if = "vcan0", *board_name = NULL, *flash_path = NULL;
    int quiet = 0;
    static const struct option opts[] = {
        {"node", required_argument, 0, 'n'},      {"board", required_argument, 0, 'B'},
        {"flash", required_argument, 0, 'f'},     {"bus", required_argument, 0, 'b'},
        {"window-ms", required_argument, 0, 'w'}, {"exec", no_argument, 0, 'x'},
        {"quiet", no_argument, 0, 'q'},           {"help", no_argument, 0, 'h'},
        {0, 0, 0, 0}};
    char **exec_argv = NULL;
    int c;
    /* "+": stop at the first non-option, so that --exec takes everything after it */
    while ((c = getopt_long(argc, argv, "+", opts, NULL)) != -1) {
        switch (c) {
        case 'n': node = wb_cli_long(PROG, "--node", optarg, 1, 4); break;
        case 'B': board_name = optarg; break;
        case 'f': flash_path = optarg; break;
        case 'b': bus_if = optarg; break;
        case 'w': window_ms = wb_cli_long(PROG, "--window-ms", optarg, 0, 600000); break;
        case 'q': quiet = 1; break;
        case 'x': exec_argv = argv + optind; optind = argc; break;
        case 'h': usage(stdout, argv[0]); return 0;
        default: usage(stderr, argv[0]); return 2;
        }
    }
    if (exec_argv && !exec_argv[0]) {
        fprintf(stderr, "wb-bootloader: --exec needs a command\n");
        return 2;
    }
    if (node == 0 || !board_name || !flash_path) {
        fprintf(stderr, "wb-bootloader: --node, --board and --flash are required\n");
        usage(stderr, argv[0]);
        return 2;
    }
    const wb_boot_board *bd = wb_boot_board_find(board_name);
    if (!bd) {
        fprintf(stderr, "wb-bootloader: --board: unknown board '%s' (stm32f446re, stm32f205rb)\n",
                board_name);
        return 2;
    }
    if (open_flash(flash_path, bd->flash_size) != 0) {
        return 1;
    }
    static wb_boot b;
    wb_boot_flash flash;
    wb_boot_memflash_bind(&g_mf, g_mem, bd, &g_flash_mem);
    flash = g_flash_mem;
    flash.erase = file_erase;
    flash.program = file_program;
    const uint8_t *mem = g_mem;
    wb_boot_config cfg;
    wb_boot_board_config(bd, (uint8_t)node, &cfg);
    wb_boot_init(&b, &cfg, &flash);

    /* Only this node's two bootloader frames reach the socket. */
    const uint32_t ids[2] = {WB_FLASH_CMD_ID_BASE + (uint32_t)node,
                             WB_FLASH_DATA_ID_BASE + (uint32_t)node};
    const uint32_t masks[2] = {0x7FFu, 0x7FFu};
    wb_socketcan bus;
    char err[256];
    if (wb_socketcan_open(&bus, bus_if, ids, masks, 2, 0, err, sizeof err) != 0) {
        fprintf(stderr, "wb-bootloader: %s\n", err);
        return 3;
    }

    wb_boot_start start = wb_boot_startup(&b);
    if (!quiet) {
        fprintf(stderr, "wb-bootloader: node %ld (%s) on %s: %s\n", node, bd->name, bus_if,
                start_name(start));
    }
    const double t_end = wb_monotonic_s() + 1e-3 * (double)window_ms;
    for (;;) {
        if (start != WB_BOOT_START_STAY && !wb_boot_in_session(&b) && wb_monotonic_s() >= t_end) {
            return boot(mem, (int)node, exec_argv, &bus);
        }
        wb_can_frame rx, ack;
        int r = wb_bus_recv(&bus.iface, &rx, 10000);
        if (r < 0) {
            fprintf(stderr, "wb-bootloader: receive on %s failed (%d)\n", bus_if, r);
            return 3;
        }
        if (r == 0 || !wb_boot_handle(&b, &rx, &ack)) {
            continue;
        }
        if (wb_bus_send(&bus.iface, &ack) != 0) {
            fprintf(stderr, "wb-bootloader: send on %s failed\n", bus_if);
        }
        if (!quiet && rx.id == WB_FLASH_CMD_ID_BASE + (uint32_t)node) {
            fprintf(stderr, "wb-bootloader: node %ld: op %u -> status %u, state %u (%u blocks, "
                            "%u rejected frames)\n",
                    node, rx.data[0], ack.data[1], (unsigned)b.state, b.blocks_written,
                    b.rejected);
        }
        if (wb_boot_boot_requested(&b)) {
            return boot(mem, (int)node, exec_argv, &bus);
        }
    }
}
