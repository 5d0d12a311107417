// test_trigger.cpp - the fall trigger (eq. 1) and its debounce.
#include <cmath>
#include <stdexcept>

#include "check.hpp"
#include "wb/planner/trigger.hpp"

using namespace wb::planner;

int main() {
    check::run("eq1_threshold_with_the_papers_numbers", [] {
        // L = 0.3 m, x* = 0.15 m, h = 0.39 m: theta_th = 0.3672 rad (paper, section IV)
        CHECK_NEAR(trigger_threshold(0.30, 0.15, 0.39), 0.3672, 5e-4);
        CHECK_NEAR(trigger_threshold(0.30, 0.30 - 0.39, 0.39), std::atan(1.0), 1e-12);
        bool threw = false;
        try {
            (void)trigger_threshold(0.3, 0.3, 0.39);
        } catch (const std::invalid_argument&) {
            threw = true;
        }
        CHECK(threw);
    });
    check::run("noise_spikes_shorter_than_the_debounce_do_not_fire", [] {
        FallTrigger tr(0.3672, 0.010);
        // 1 kHz IMU: alternating single and 9-sample spikes above the threshold
        for (int k = 0; k < 1000; ++k) {
            double pitch = (k % 50 == 0 || (k % 200 > 100 && k % 200 < 110)) ? 0.40 : 0.30;
            CHECK(!tr.update(k * 1e-3, pitch));
        }
        CHECK(!tr.fired());
    });
    check::run("a_sustained_crossing_fires_once_debounce_late", [] {
        FallTrigger tr(0.3672, 0.010);
        int fires = 0;
        for (int k = 0; k < 2000; ++k) {
            double t = k * 1e-3;
            double pitch = 0.2 + 0.25 * t;  // crosses 0.3672 at t = 0.6688 s
            fires += tr.update(t, pitch) ? 1 : 0;
        }
        CHECK(fires == 1);
        CHECK_NEAR(tr.crossing_time(), 0.669, 1e-9);
        CHECK_NEAR(tr.fire_time(), 0.679, 1e-9);
    });
    check::run("nan_samples_never_fire", [] {
        FallTrigger tr(0.3672, 0.0);
        CHECK(!tr.update(0.0, std::nan("")));
        CHECK(tr.update(0.001, 0.5));
    });
    return check::summary("planner_trigger");
}
