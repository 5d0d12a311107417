/*
 * stm32_libc.c - the two C library functions the compiler may call on its own (struct copies
 * and zero-initialization): the images link with -nostdlib, so no newlib code (and no stdio)
 * ends up in them. Byte loops, bounded by n; the loops are written so GCC does not turn them
 * back into calls to themselves (volatile destination).
 */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

void *memcpy(void *restrict dst, const void *restrict src, size_t n)
{
    volatile uint8_t *d = dst;
    const uint8_t *s = src;
    for (size_t i = 0; i < n; ++i) {
        d[i] = s[i];
    }
    return dst;
}

void *memset(void *dst, int c, size_t n)
{
    volatile uint8_t *d = dst;
    for (size_t i = 0; i < n; ++i) {
        d[i] = (uint8_t)c;
    }
    return dst;
}
