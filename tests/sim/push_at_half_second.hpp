// push_at_half_second.hpp - the push of the solver comparisons (sim_solver, sim_tree): push_n
// newtons at `point` from 0.5 s for 0.2 s, after the stance has settled (sim_push's timing).
#pragma once

#include "wb/sim/config.hpp"

inline void add_push_at_half_second(wb::sim::ScenarioConfig& c, double push_n,
                                    wb::sim::PushPoint point) {
    if (!(push_n > 0)) return;
    wb::sim::PushConfig p;
    p.start = 0.5;
    p.duration = 0.2;
    p.magnitude = push_n;
    p.point = point;
    c.pushes.push_back(p);
}
