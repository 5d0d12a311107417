/*
 * ajc_stiffness.h - series stiffness of an SEA joint and the alpha scaling law.
 *
 * Paper: Mingo Hoffman et al., "Upper limb compliant strategy exploiting external physical
 * constraints for humanoid fall avoidance", Humanoids 2013.
 *
 * A COMAN arm joint is a passive spring k_qf in series with an actively controlled stiffness k_qi
 * (paper Fig. 3). The joint stiffness seen at the link is their series combination (eq. 17).
 * Once a hand is on the wall the host scales every joint stiffness of that arm by one factor alpha
 * (eq. 20-23); the board turns alpha into the active stiffness that realizes it (eq. 24).
 */
#ifndef AJC_STIFFNESS_H
#define AJC_STIFFNESS_H

#include "ajc_real.h"

/* Eq. 17: k_q = k_qf k_qi / (k_qf + k_qi). Requires k_qf > 0 and k_qi >= 0; returns 0 for
 * k_qi = 0 (no active stiffness: the series chain is limp). */
ajc_real ajc_series_stiffness(ajc_real k_qf, ajc_real k_qi);

/* Active stiffness that makes the series stiffness equal k_series (inverse of eq. 17):
 *   k_qi = k_series k_qf / (k_qf - k_series).
 * Singular at k_series = k_qf (infinitely stiff actuator). The result is clamped to
 * [0, k_qi_max]; k_series >= the series stiffness of k_qi_max returns k_qi_max, so the singular
 * point is never reached. */
ajc_real ajc_active_for_series(ajc_real k_qf, ajc_real k_series, ajc_real k_qi_max);

/* Eq. 24, general form: the board has an optimized initial active stiffness k_qi0 (series
 * stiffness k0 = eq17(k_qf, k_qi0)) and a scale alpha; it sets the active stiffness so that the
 * series stiffness becomes alpha * k0. alpha is clamped to [alpha_min, 1] first.
 * With k_qi0 = k_qf (k0 = k_qf / 2, the paper's experiment) this is exactly eq. 24:
 *   k_qi = (alpha/2) / (1 - alpha/2) * k_qf,   series stiffness alpha * k_qf / 2. */
ajc_real ajc_alpha_active_stiffness(ajc_real k_qf, ajc_real k_qi0, ajc_real alpha,
                                    ajc_real alpha_min, ajc_real k_qi_max);

#endif /* AJC_STIFFNESS_H */
