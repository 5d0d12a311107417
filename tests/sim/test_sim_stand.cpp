// test_sim_stand.cpp - the robot stands still: no push, arms unpowered (tau = 0), stabilizer on.
#include <cstdio>
#include <cstdlib>

#include "check.hpp"
#include "wb/sim/pd_standin.hpp"
#include "wb/sim/simulator.hpp"

using namespace wb::sim;

namespace {

// 10 s of standing, arms held by the PD stand-in (as the boards would): after 1 s of settling
// (contact sink 0.35 mm, leg springs taking the weight from an undeflected start), the CoM stays
// within 1 mm of where it was, the pelvis pitch within 5 mrad, and nothing falls.
void stands_still() {
    ScenarioConfig c;
    Simulator sim(c);
    PdStandIn arms(c.sea, 20.0, 1.0, c.step);
    const double settle = 1.0, total = 10.0;
    const double duration = std::getenv("WB_SIM_STAND_SECONDS")
                                ? std::atof(std::getenv("WB_SIM_STAND_SECONDS"))
                                : total;
    Eigen::Vector3d ref = Eigen::Vector3d::Zero();
    double drift = 0, pitch = 0, pitch_ref = 0, fz_sum = 0;
    int fz_n = 0;
    while (sim.time() < duration - 1e-9) {
        arms.step(sim);
        sim.step();
        const RobotTruth t = sim.truth();
        if (std::fabs(sim.time() - settle) < 0.5e-3) ref = t.com, pitch_ref = t.pelvis_pitch;
        if (sim.time() > settle) {
            drift = std::max(drift, (t.com - ref).norm());
            pitch = std::max(pitch, std::fabs(t.pelvis_pitch - pitch_ref));
        }
        if (sim.time() > duration - 0.1) {
            fz_sum += t.contacts.floor[static_cast<int>(Part::RightFoot)].z() +
                      t.contacts.floor[static_cast<int>(Part::LeftFoot)].z();
            ++fz_n;
        }
    }
    const RobotTruth t = sim.truth();
    std::printf("  com %.4f %.4f %.4f, drift %.3g m, pitch change %.3g rad, feet Fz %.1f %.1f N\n",
                t.com.x(), t.com.y(), t.com.z(), drift, pitch,
                t.contacts.floor[static_cast<int>(Part::RightFoot)].z(),
                t.contacts.floor[static_cast<int>(Part::LeftFoot)].z());
    CHECK_LE(drift, 1e-3);
    CHECK_LE(pitch, 0.005);
    CHECK_LE(std::fabs(t.pelvis_pitch), 0.05);  // standing offset of the loaded leg springs
    CHECK(!sim.fall().fallen);
    // The feet carry the weight: 28.36 kg * 9.81, averaged over the last 0.1 s (the QuickStep
    // option's per-step contact forces scatter about the exact mean: std 2.6-9 N).
    const double fz = fz_sum / fz_n;
    std::printf("  feet Fz mean over the last 0.1 s %.2f N\n", fz);
    CHECK_NEAR(fz, 28.36 * 9.81, 0.01 * 28.36 * 9.81);
}

}  // namespace

int main() {
    RUN(stands_still);
    return check::summary("sim_stand");
}
