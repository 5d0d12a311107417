/*
 * proto_vectors.c - the C codec's side of the DBC consistency test
 * (tests/protocol/test_dbc_consistency.py).
 *   proto_vectors encode   every frame type, every node/group index, boundary raw values per
 *                          signal (min, max, 0, one beyond each end: saturated), one line each:
 *                          "<type> <id hex> <data hex> <raw0,raw1,...>" (raws as encoded)
 *   proto_vectors decode   reads "<id hex> <data hex>" lines, prints "<status> <raw0,...>"
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "wb_can_gen.h"

static void print_frame(const char *type, const wb_can_frame *f, const wb_frame_desc *fd)
{
    printf("%s %03X ", type, (unsigned)f->id);
    for (unsigned i = 0; i < f->dlc; i++) {
        printf("%02X", f->data[i]);
    }
    printf(" ");
    for (unsigned i = 0; i < fd->nsig; i++) {
        printf("%s%d", i ? "," : "", (int)wb_get_raw(f->data, &fd->sigs[i]));
    }
    printf("\n");
}

static int encode_all(void)
{
    for (unsigned t = 0; t < WB_FRAME_TYPE_COUNT; t++) {
        const wb_frame_type *ft = &wb_frame_types[t];
        const wb_frame_desc *fd = ft->desc;
        for (unsigned k = ft->index_min; k <= ft->index_max; k++) {
            for (unsigned s = 0; s < fd->nsig; s++) {
                const wb_sig_desc *d = &fd->sigs[s];
                const int64_t probes[5] = {d->raw_min, d->raw_max, 0, (int64_t)d->raw_min - 1,
                                           (int64_t)d->raw_max + 1};
                for (unsigned p = 0; p < 5; p++) {
                    int32_t raw[WB_MAX_SIGS];
                    for (unsigned i = 0; i < fd->nsig; i++) { /* others at mid-range */
                        raw[i] = (int32_t)(((int64_t)fd->sigs[i].raw_min + fd->sigs[i].raw_max) / 2);
                    }
                    /* beyond-range probes exercise the encoder's saturation */
                    raw[s] = (int32_t)(probes[p] > INT32_MAX ? INT32_MAX
                                       : probes[p] < INT32_MIN ? INT32_MIN : probes[p]);
                    wb_can_frame f;
                    wb_encode(fd, ft->id_base + k, raw, &f);
                    print_frame(ft->name, &f, fd);
                }
            }
        }
    }
    return 0;
}

static int decode_lines(void)
{
    char line[256];
    while (fgets(line, sizeof line, stdin)) {
        unsigned id;
        char hex[64];
        if (sscanf(line, "%x %63s", &id, hex) != 2) {
            printf("bad-input\n");
            continue;
        }
        wb_can_frame f = {id, (uint8_t)(strlen(hex) / 2), {0}};
        for (unsigned i = 0; i < f.dlc && i < 8; i++) {
            unsigned b;
            sscanf(hex + 2 * i, "%2x", &b);
            f.data[i] = (uint8_t)b;
        }
        const wb_frame_type *ft = NULL;
        for (unsigned t = 0; t < WB_FRAME_TYPE_COUNT; t++) {
            if (id >= wb_frame_types[t].id_base + wb_frame_types[t].index_min &&
                id <= wb_frame_types[t].id_base + wb_frame_types[t].index_max) {
                ft = &wb_frame_types[t];
            }
        }
        if (!ft) {
            printf("unknown\n");
            continue;
        }
        int32_t raw[WB_MAX_SIGS];
        wb_reject r = wb_decode(ft->desc, &f, raw);
        printf("%d ", (int)r);
        for (unsigned i = 0; r == WB_OK && i < ft->desc->nsig; i++) {
            printf("%s%d", i ? "," : "", (int)raw[i]);
        }
        printf("\n");
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc == 2 && strcmp(argv[1], "encode") == 0) {
        return encode_all();
    }
    if (argc == 2 && strcmp(argv[1], "decode") == 0) {
        return decode_lines();
    }
    fprintf(stderr, "usage: %s encode|decode\n", argv[0]);
    return 2;
}
