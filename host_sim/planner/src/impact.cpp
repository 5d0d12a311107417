// impact.cpp - see impact.hpp.
#include "wb/planner/impact.hpp"

#include <algorithm>
#include <cmath>

namespace wb::planner {

ImpactChoice impact_choice(const ImpactInput& in, const Mat2& k_cd, const ImpactParams& p) {
    ImpactChoice c;
    const Vec2 n = in.normal.normalized();
    if (!(in.shoulder_height > 0 && in.hand_height > 0 && in.pivot_inertia > 0 && in.hands > 0) ||
        !n.allFinite() || !k_cd.allFinite() || !std::isfinite(in.approach_speed) ||
        !std::isfinite(in.clearance))
        return c;
    const double w = std::max(in.approach_speed, 0.0) / in.shoulder_height;  // about the toes
    const double d_h = std::max(in.clearance, p.min_clearance) * in.hand_height /
                       in.shoulder_height;
    const double e = std::exp(1.0);
    c.hand_mass = in.pivot_inertia / (in.hand_height * in.hand_height);
    c.k_stop = in.pivot_inertia * w * w / (e * e * d_h * d_h);
    const double k_n = n.dot(k_cd * n);
    const double per_hand = c.k_stop / in.hands;
    c.k_cd = k_cd + std::max(0.0, per_hand - k_n) * n * n.transpose();
    const double w_n = std::sqrt(in.hands * n.dot(c.k_cd * n) / c.hand_mass);
    c.damping_c = std::clamp(2.0 / w_n, p.c_free, p.c_max);
    c.valid = std::isfinite(c.damping_c) && c.k_cd.allFinite();
    return c;
}

}  // namespace wb::planner
