/*
 * wb_linux_cli.h - what the firmware's Linux processes (armjoint-board, wb-bootloader) share
 * on their command line and clock: an integer option checked against its range, and
 * monotonic time in seconds.
 */
#ifndef WB_LINUX_CLI_H
#define WB_LINUX_CLI_H

/* The decimal integer `s` of option `opt`, in [lo, hi]; otherwise "PROG: OPT: 'S' is not an
 * integer in [LO, HI]" on stderr and exit status 2 (a usage error). */
long wb_cli_long(const char *prog, const char *opt, const char *s, long lo, long hi);

/* CLOCK_MONOTONIC in seconds. */
double wb_monotonic_s(void);

#endif
