/* wb_linux_cli.c - see wb_linux_cli.h. */
#include "wb_linux_cli.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

long wb_cli_long(const char *prog, const char *opt, const char *s, long lo, long hi)
{
    char *end = NULL;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || end == s || *end != '\0' || v < lo || v > hi) {
        fprintf(stderr, "%s: %s: '%s' is not an integer in [%ld, %ld]\n", prog, opt, s, lo, hi);
        exit(2);
    }
    return v;
}

double wb_monotonic_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}
