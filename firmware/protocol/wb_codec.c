#include "wb_codec.h"

static uint64_t load_le(const uint8_t data[8])
{
    uint64_t v = 0;
    for (int i = 7; i >= 0; i--) {
        v = (v << 8) | data[i];
    }
    return v;
}

static void store_le(uint8_t data[8], uint64_t v)
{
    for (int i = 0; i < 8; i++) {
        data[i] = (uint8_t)(v >> (8 * i));
    }
}

int32_t wb_get_raw(const uint8_t data[8], const wb_sig_desc *d)
{
    uint64_t mask = (d->len >= 64) ? ~0ull : ((1ull << d->len) - 1u);
    uint64_t v = (load_le(data) >> d->start) & mask;
    if (d->is_signed && d->len < 64 && (v >> (d->len - 1)) & 1u) {
        v |= ~mask; /* sign-extend */
    }
    return (int32_t)(int64_t)v;
}

void wb_put_raw(uint8_t data[8], const wb_sig_desc *d, int32_t raw)
{
    uint64_t mask = ((1ull << d->len) - 1u) << d->start;
    uint64_t v = load_le(data);
    v = (v & ~mask) | (((uint64_t)(int64_t)raw << d->start) & mask);
    store_le(data, v);
}

int32_t wb_saturate_raw(const wb_sig_desc *d, int64_t raw)
{
    if (raw < d->raw_min) {
        return d->raw_min;
    }
    if (raw > d->raw_max) {
        return d->raw_max;
    }
    return (int32_t)raw;
}

uint8_t wb_crc8(uint32_t id, const uint8_t *data, uint8_t len)
{
    uint8_t crc = 0xFFu;
    uint8_t head[2] = {(uint8_t)(id & 0xFFu), (uint8_t)((id >> 8) & 0x07u)};
    for (uint8_t i = 0; i < 2u + len; i++) {
        crc ^= i < 2u ? head[i] : data[i - 2u];
        for (int b = 0; b < 8; b++) {
            crc = (crc & 0x80u) ? (uint8_t)((crc << 1) ^ 0x1Du) : (uint8_t)(crc << 1);
        }
    }
    return (uint8_t)(crc ^ 0xFFu);
}

wb_reject wb_decode(const wb_frame_desc *fd, const wb_can_frame *f, int32_t raw[])
{
    if (f->dlc != fd->dlc) {
        return WB_REJ_LENGTH;
    }
    uint8_t data[8] = {0};
    for (uint8_t i = 0; i < f->dlc && i < 8u; i++) {
        data[i] = f->data[i];
    }
    if (fd->crc_sig >= 0) {
        uint8_t got = (uint8_t)wb_get_raw(data, &fd->sigs[fd->crc_sig]);
        if (got != wb_crc8(f->id, data, (uint8_t)(fd->dlc - 1u))) {
            return WB_REJ_CRC;
        }
    }
    for (uint8_t i = 0; i < fd->nsig; i++) {
        raw[i] = wb_get_raw(data, &fd->sigs[i]);
        if ((int8_t)i != fd->crc_sig &&
            (raw[i] < fd->sigs[i].raw_min || raw[i] > fd->sigs[i].raw_max)) {
            return WB_REJ_RANGE;
        }
    }
    return WB_OK;
}

void wb_encode(const wb_frame_desc *fd, uint32_t id, const int32_t raw[], wb_can_frame *f)
{
    uint8_t data[8] = {0};
    for (uint8_t i = 0; i < fd->nsig; i++) {
        if ((int8_t)i != fd->crc_sig) {
            wb_put_raw(data, &fd->sigs[i], wb_saturate_raw(&fd->sigs[i], raw[i]));
        }
    }
    if (fd->crc_sig >= 0) {
        wb_put_raw(data, &fd->sigs[fd->crc_sig],
                   wb_crc8(id, data, (uint8_t)(fd->dlc - 1u)));
    }
    f->id = id;
    f->dlc = fd->dlc;
    for (int i = 0; i < 8; i++) {
        f->data[i] = i < fd->dlc ? data[i] : 0u;
    }
}
