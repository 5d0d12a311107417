#include "ajc_stiffness.h"

ajc_real ajc_series_stiffness(ajc_real k_qf, ajc_real k_qi)
{
    if (k_qi <= 0 || k_qf <= 0) {
        return 0;
    }
    /* eq. 17 with a 64-bit intermediate for the product (k_qf k_qi may exceed Q16.16) */
    return ajc_muldiv(k_qf, k_qi, ajc_add(k_qf, k_qi));
}

ajc_real ajc_active_for_series(ajc_real k_qf, ajc_real k_series, ajc_real k_qi_max)
{
    if (k_series <= 0 || k_qf <= 0) {
        return 0;
    }
    /* The largest reachable series stiffness; at or beyond it the answer is k_qi_max, which also
     * keeps k_qf - k_series > 0 (the singular point of the inverse of eq. 17). */
    if (k_series >= ajc_series_stiffness(k_qf, k_qi_max)) {
        return k_qi_max;
    }
    ajc_real k_qi = ajc_muldiv(k_series, k_qf, ajc_sub(k_qf, k_series));
    return ajc_clamp(k_qi, 0, k_qi_max);
}

ajc_real ajc_alpha_active_stiffness(ajc_real k_qf, ajc_real k_qi0, ajc_real alpha,
                                    ajc_real alpha_min, ajc_real k_qi_max)
{
    ajc_real a = ajc_clamp(alpha, alpha_min, AJC_ONE);
    ajc_real k0 = ajc_series_stiffness(k_qf, ajc_clamp(k_qi0, 0, k_qi_max));
    /* eq. 24 (general form): target series stiffness alpha * k0 */
    return ajc_active_for_series(k_qf, ajc_mul(a, k0), k_qi_max);
}
