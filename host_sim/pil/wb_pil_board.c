/*
 * wb_pil_board.c - wb-pil-board: the host twin of the QEMU PIL board. The same dispatch
 * (firmware/ports/qemu/pil_node.c), application, core and codec, compiled for the host, serving
 * one Unix socket as QEMU's -chardev socket,server=on does. A PIL trial with these in place of
 * the QEMU boards differs only in the compiler and instruction set: the PIL-vs-SIL equality test
 * (tests/pil) compares the two.
 *
 *   wb-pil-board --node N --socket PATH     (wb-pil-board-fixed: the fixed-point backend)
 *
 * Exit status: 0 after 'C' (the counters line on stderr, where the QEMU board's semihosting console goes), 1 on a
 * socket error or a connection closed before 'C', 2 usage.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "pil_node.h"

static int conn = -1;
static int write_failed;
static pil_node pil;

static void sock_write(const char *s, uint32_t n)
{
    while (n > 0 && !write_failed) {
        /* MSG_NOSIGNAL: the bridge may close right after 'C', before our acknowledge */
        const ssize_t w = send(conn, s, n, MSG_NOSIGNAL);
        if (w < 0 && errno == EINTR) {
            continue;
        }
        if (w <= 0) {
            write_failed = 1;
            return;
        }
        s += w;
        n -= (uint32_t)w;
    }
}

static void usage(FILE *f)
{
    fprintf(f,
            "usage: wb-pil-board --node N --socket PATH\n"
            "The PIL board (SLCAN on a Unix socket) compiled for the host, backend %s.\n"
            "  --node N       joint node 1..4\n"
            "  --socket PATH  listen here (removed first if it is a socket), serve one client\n"
            "  --help         this text\n"
            "Exit status: 0 after 'C' (counters on stderr), 1 socket error or early close, "
            "2 usage.\n",
            AJC_BACKEND_NAME);
}

int main(int argc, char **argv)
{
    long node = 0;
    const char *path = NULL;
    static const struct option opts[] = {{"node", required_argument, 0, 'n'},
                                         {"socket", required_argument, 0, 's'},
                                         {"help", no_argument, 0, 'h'},
                                         {0, 0, 0, 0}};
    int c;
    while ((c = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        char *end = NULL;
        switch (c) {
        case 'n':
            node = strtol(optarg, &end, 10);
            if (end == optarg || *end != '\0' || node < 1 || node > 4) {
                fprintf(stderr, "wb-pil-board: --node: '%s' is not 1..4\n", optarg);
                return 2;
            }
            break;
        case 's': path = optarg; break;
        case 'h': usage(stdout); return 0;
        default: usage(stderr); return 2;
        }
    }
    if (node == 0 || path == NULL || optind < argc) {
        fprintf(stderr, "wb-pil-board: --node and --socket are required (no other arguments)\n");
        usage(stderr);
        return 2;
    }
    struct sockaddr_un addr;
    memset(&addr, 0, sizeof addr);
    addr.sun_family = AF_UNIX;
    if (strlen(path) >= sizeof addr.sun_path) {
        fprintf(stderr, "wb-pil-board: --socket: path longer than %zu bytes\n",
                sizeof addr.sun_path - 1);
        return 2;
    }
    strcpy(addr.sun_path, path);
    const int srv = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    (void)unlink(path);
    if (srv < 0 || bind(srv, (struct sockaddr *)&addr, sizeof addr) < 0 || listen(srv, 1) < 0) {
        fprintf(stderr, "wb-pil-board node %ld: cannot listen on %s: %s\n", node, path,
                strerror(errno));
        return 1;
    }
    conn = accept(srv, NULL, NULL);
    if (conn < 0) {
        fprintf(stderr, "wb-pil-board node %ld: accept: %s\n", node, strerror(errno));
        return 1;
    }
    pil_node_init(&pil, (uint8_t)node, sock_write);
    char buf[4096];
    for (;;) {
        const ssize_t n = read(conn, buf, sizeof buf);
        if (n < 0 && errno == EINTR) {
            continue;
        }
        if (n <= 0) {
            fprintf(stderr, "wb-pil-board node %ld: connection closed before 'C' after %u "
                            "ticks\n", node, pil.ticks);
            return 1;
        }
        for (ssize_t i = 0; i < n; i++) {
            if (pil_node_feed(&pil, buf[i]) == PIL_CLOSED) {
                char line[200];
                (void)pil_node_stats(&pil, line, sizeof line);
                fprintf(stderr, "%s\n", line); /* where QEMU's semihosting console goes */
                close(conn);
                close(srv);
                (void)unlink(path);
                return 0;
            }
        }
    }
}
