/*
 * fuzz_board.c - libFuzzer harness on the board's frame handler (firmware/app) with the control
 * core running in between. The input is a program of operations: raw robot-bus frames,
 * well-formed frames of the protocol (CRC fixed up, counters advancing, fields anywhere in their
 * bit width), raw plant frames and control ticks with arbitrary encoder counts.
 * After every operation the invariants below must hold; a violation aborts (a finding):
 *   - a rejected frame changes neither the state nor the setpoint;
 *   - state transitions only as the table in wb_board.h allows;
 *   - applied series stiffness within [0, eq17(k_qf, K_qimax)], active stiffness within
 *     [0, K_qimax]; alpha of the setpoint within [0, 1];
 *   - no NaN anywhere in the step outputs (float backend);
 *   - |tau_m| <= tau_max, zero when not ENABLED or SAFE, <= the safe cap in SAFE.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "wb_board.h"
#include "wb_can_gen.h"

#if defined(AJC_BACKEND_FIXED)
#define TOL 2
static int is_nan(ajc_real x)
{
    (void)x;
    return 0;
}
#else
#define TOL 1e-4f
static int is_nan(ajc_real x) { return x != x; }
#endif

static const uint8_t allowed[5][5] = {
    /*            BOOT DIS  EN   SAFE FAULT */
    /* BOOT  */ {1, 1, 0, 0, 1},
    /* DIS   */ {1, 1, 1, 0, 1},
    /* EN    */ {1, 1, 1, 1, 1},
    /* SAFE  */ {1, 1, 0, 1, 1},
    /* FAULT */ {1, 1, 0, 0, 1},
};

#include <stdio.h>
#define check(cond) check_at((cond), __LINE__, #cond)
static void check_at(int cond, int line, const char *what)
{
    if (!cond) {
        fprintf(stderr, "invariant violated (fuzz_board.c:%d): %s\n", line, what);
        abort();
    }
}

/* after_step: the torque checks apply to what a step commanded (a mode frame changes the state
 * between steps; the next step's command is the one that reaches the motor). */
static void invariants(const wb_board *b, wb_state before, int after_step)
{
    check((unsigned)b->state <= WB_STATE_FAULT);
    check(allowed[before][b->state]);
    const ajc_joint_params *p = &b->cfg.joint;
    ajc_real kq_max = ajc_series_stiffness(p->k_qf, p->k_qi_max);
    check(b->joint.k_q >= 0 && b->joint.k_q <= kq_max + TOL);
    ajc_real ki = ajc_joint_active_stiffness(&b->joint, p);
    check(ki >= 0 && ki <= p->k_qi_max);
    check(b->sp.alpha >= 0 && b->sp.alpha <= AJC_ONE);
    const ajc_joint_out *o = &b->out;
    check(!is_nan(o->tau_m) && !is_nan(o->q) && !is_nan(o->q_dot) && !is_nan(o->tau_s) &&
          !is_nan(o->k_q) && !is_nan(o->d) && !is_nan(o->tau_d));
    check(ajc_abs(o->tau_m) <= p->tau_max);
    if (!after_step) {
        return;
    }
    if (b->state != WB_STATE_ENABLED && b->state != WB_STATE_SAFE) {
        check(o->tau_m == 0);
    }
    if (b->state == WB_STATE_SAFE) {
        check(ajc_abs(o->tau_m) <= b->cfg.safe_tau_cap);
    }
}

typedef struct {
    const uint8_t *p;
    size_t n;
} reader;

static uint32_t take(reader *r, unsigned bytes)
{
    uint32_t v = 0;
    for (unsigned i = 0; i < bytes; i++) {
        v |= (uint32_t)(r->n ? (r->n--, *r->p++) : 0u) << (8 * i);
    }
    return v;
}

static void rx_checked(wb_board *b, const wb_can_frame *f)
{
    wb_state before = b->state;
    ajc_joint_setpoint sp = b->sp;
    wb_reject r = wb_board_rx(b, f);
    if (r != WB_OK) {
        check(b->state == before);
        check(memcmp(&sp, &b->sp, sizeof sp) == 0);
    }
    invariants(b, before, 0);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static wb_board b;
    static uint8_t counters[16];
    wb_board_config cfg;
    reader r = {data, size};
    wb_board_default_config(&cfg, (uint8_t)(1u + take(&r, 1) % 4u));
    wb_board_init(&b, &cfg);
    memset(counters, 0, sizeof counters);
    for (int ops = 0; ops < 64 && r.n > 0; ops++) {
        uint32_t op = take(&r, 1) % 4u;
        wb_can_frame f;
        memset(&f, 0, sizeof f);
        if (op == 0u) { /* raw robot-bus frame */
            f.id = take(&r, 2) & 0x7FFu;
            f.dlc = (uint8_t)(take(&r, 1) % 9u);
            for (int i = 0; i < 8; i++) {
                f.data[i] = (uint8_t)take(&r, 1);
            }
            rx_checked(&b, &f);
        } else if (op == 1u) { /* well-formed frame of a type the board receives */
            static const uint8_t types[3] = {0, 1, 2}; /* MODE, ALPHA, SETPOINT */
            const wb_frame_type *ft = &wb_frame_types[types[take(&r, 1) % 3u]];
            unsigned span = (unsigned)(ft->index_max - ft->index_min) + 1u;
            unsigned idx = ft->index_min + take(&r, 1) % span;
            int32_t raw[WB_MAX_SIGS];
            for (unsigned s = 0; s < ft->desc->nsig; s++) {
                const wb_sig_desc *d = &ft->desc->sigs[s];
                int64_t lo = d->raw_min, hi = d->raw_max;
                raw[s] = (int32_t)(lo + (int64_t)(take(&r, 4) % (uint64_t)(hi - lo + 1)));
            }
            uint8_t *c = &counters[(ft->id_base >> 4) & 15u];
            if (ft->desc->counter_sig >= 0 && (take(&r, 1) & 3u) != 0u) {
                *c = (uint8_t)((*c + 1u) & 15u); /* mostly in sequence */
                raw[ft->desc->counter_sig] = *c;
            }
            wb_encode(ft->desc, ft->id_base + idx, raw, &f);
            if ((take(&r, 1) & 7u) == 0u) {
                f.data[take(&r, 1) % 8u] ^= (uint8_t)take(&r, 1); /* corrupt sometimes */
            }
            rx_checked(&b, &f);
        } else if (op == 2u) { /* control ticks with arbitrary encoder counts */
            unsigned n = 1u + take(&r, 1) % 8u;
            int32_t m = (int32_t)take(&r, 4), l = (int32_t)take(&r, 3) - (1 << 23);
            int32_t dm = (int32_t)(int8_t)take(&r, 1), dl = (int32_t)(int8_t)take(&r, 1);
            for (unsigned i = 0; i < n; i++) {
                wb_state before = b.state;
                (void)wb_board_step(&b, m, l);
                m = (int32_t)((uint32_t)m + (uint32_t)dm);
                l += dl;
                invariants(&b, before, 1);
                wb_can_frame tx;
                while (wb_board_pop_tx(&b, &tx)) {
                    check(tx.dlc <= 8u);
                }
            }
        } else { /* raw plant frame */
            f.id = take(&r, 2) & 0x7FFu;
            f.dlc = (uint8_t)(take(&r, 1) % 9u);
            for (int i = 0; i < 8; i++) {
                f.data[i] = (uint8_t)take(&r, 1);
            }
            wb_state before = b.state;
            wb_can_frame a;
            wb_reject pr = wb_board_plant(&b, &f, &a);
            invariants(&b, before, pr == WB_OK);
        }
    }
    return 0;
}
