#include "wb_slcan.h"

void wb_slcan_init(wb_slcan_rx *p, int open)
{
    p->len = 0;
    p->discarding = 0;
    p->open = (uint8_t)(open != 0);
    p->bitrate = 8;
    p->frames = 0;
    p->rejected = 0;
    for (unsigned i = 0; i < (unsigned)WB_SLCAN_BAD_CLASSES; i++) {
        p->rejected_by[i] = 0;
    }
    p->last_bad = WB_SLCAN_BAD_NONE;
}

static int hex_value(char c)
{
    if (c >= '0' && c <= '9') {
        return c - '0';
    }
    if (c >= 'a' && c <= 'f') {
        return c - 'a' + 10;
    }
    if (c >= 'A' && c <= 'F') {
        return c - 'A' + 10;
    }
    return -1;
}

/* n hex digits at s (n <= 3 here, so the value fits); -1 if any is not a hex digit. */
static int32_t hex_field(const char *s, unsigned n)
{
    int32_t v = 0;
    for (unsigned i = 0; i < n; i++) {
        const int d = hex_value(s[i]);
        if (d < 0) {
            return -1;
        }
        v = v * 16 + d;
    }
    return v;
}

static wb_slcan_event reject(wb_slcan_rx *p, wb_slcan_bad why)
{
    p->rejected++;
    p->rejected_by[why]++;
    p->last_bad = (uint8_t)why;
    return WB_SLCAN_ERROR;
}

/* A 't' line, checked whole before *out is touched. */
static wb_slcan_event parse_frame(wb_slcan_rx *p, wb_can_frame *out)
{
    const char *s = p->line;
    if (p->len < 5u) {
        return reject(p, WB_SLCAN_BAD_LENGTH); /* no room for the id and the DLC */
    }
    const int32_t id = hex_field(s + 1, 3);
    const int dlc = hex_value(s[4]);
    if (id < 0 || dlc < 0) {
        return reject(p, WB_SLCAN_BAD_HEX);
    }
    if (id > 0x7FF) {
        return reject(p, WB_SLCAN_BAD_ID);
    }
    if (dlc > 8) {
        return reject(p, WB_SLCAN_BAD_DLC);
    }
    if (p->len != 5u + 2u * (unsigned)dlc) {
        return reject(p, WB_SLCAN_BAD_LENGTH);
    }
    uint8_t data[8] = {0};
    for (int i = 0; i < dlc; i++) {
        const int32_t b = hex_field(s + 5 + 2 * i, 2);
        if (b < 0) {
            return reject(p, WB_SLCAN_BAD_HEX);
        }
        data[i] = (uint8_t)b;
    }
    if (!p->open) {
        return reject(p, WB_SLCAN_BAD_CLOSED);
    }
    out->id = (uint32_t)id;
    out->dlc = (uint8_t)dlc;
    for (unsigned i = 0; i < 8u; i++) {
        out->data[i] = data[i];
    }
    p->frames++;
    return WB_SLCAN_FRAME;
}

static wb_slcan_event parse_line(wb_slcan_rx *p, wb_can_frame *out)
{
    if (p->len == 0u) {
        return reject(p, WB_SLCAN_BAD_COMMAND);
    }
    switch (p->line[0]) {
    case 't':
        return parse_frame(p, out);
    case 'O':
        if (p->len != 1u) {
            return reject(p, WB_SLCAN_BAD_LENGTH);
        }
        p->open = 1;
        return WB_SLCAN_OPEN;
    case 'C':
        if (p->len != 1u) {
            return reject(p, WB_SLCAN_BAD_LENGTH);
        }
        p->open = 0;
        return WB_SLCAN_CLOSE;
    case 'S':
        if (p->len != 2u) {
            return reject(p, WB_SLCAN_BAD_LENGTH);
        }
        if (p->line[1] < '0' || p->line[1] > '8') {
            return reject(p, WB_SLCAN_BAD_HEX);
        }
        if (p->open) {
            return reject(p, WB_SLCAN_BAD_STATE);
        }
        p->bitrate = (uint8_t)(p->line[1] - '0');
        return WB_SLCAN_BITRATE;
    default:
        return reject(p, WB_SLCAN_BAD_COMMAND);
    }
}

wb_slcan_event wb_slcan_feed(wb_slcan_rx *p, char c, wb_can_frame *out)
{
    if (c == '\n' && p->len == 0u && !p->discarding) {
        return WB_SLCAN_NONE; /* a terminal's line feed around the '\r' */
    }
    if (c == '\r') {
        wb_slcan_event e;
        if (p->discarding) {
            p->discarding = 0;
            e = reject(p, WB_SLCAN_BAD_TOO_LONG);
        } else {
            e = parse_line(p, out);
        }
        p->len = 0;
        return e;
    }
    if (p->discarding) {
        return WB_SLCAN_NONE;
    }
    if (p->len >= WB_SLCAN_LINE_MAX) {
        p->discarding = 1;
        p->len = 0;
        return WB_SLCAN_NONE;
    }
    p->line[p->len++] = c;
    return WB_SLCAN_NONE;
}

size_t wb_slcan_encode(const wb_can_frame *f, char *buf, size_t cap)
{
    static const char digits[] = "0123456789ABCDEF";
    if (f->id > 0x7FFu || f->dlc > 8u || cap < 6u + 2u * (size_t)f->dlc) {
        return 0;
    }
    size_t n = 0;
    buf[n++] = 't';
    buf[n++] = digits[(f->id >> 8) & 0xFu];
    buf[n++] = digits[(f->id >> 4) & 0xFu];
    buf[n++] = digits[f->id & 0xFu];
    buf[n++] = digits[f->dlc];
    for (unsigned i = 0; i < f->dlc; i++) {
        buf[n++] = digits[f->data[i] >> 4];
        buf[n++] = digits[f->data[i] & 0xFu];
    }
    buf[n++] = '\r';
    return n;
}
