// test_sim_tree.cpp - TreeStep (Stepper::Tree, tree_step.hpp) against dWorldStep (Stepper::Dantzig)
// on the same trials, the two simulators stepped side by side with the same arm commands (PD
// stand-in), every step compared; the box-LCP solver against the LCP conditions; the fallback
// to dWorldStep with a fixed joint. Tree solves the same rows' LCP exactly, so where no friction
// sits on its pyramid's edge the two differ by round-off only; where friction slides (the trunk
// on the wall after a fall), both end inside the admissible set of the friction fixed point
// (contact.hpp) but not necessarily at the same point of it, which is measured and bounded.
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "check.hpp"
#include "push_at_half_second.hpp"
#include "wb/sim/pd_standin.hpp"
#include "wb/sim/simulator.hpp"
#include "wb/sim/tree_step.hpp"

using namespace wb::sim;

namespace {

struct Worst {
    double pitch = 0, com = 0, q = 0, qd = 0, foot_f = 0, tau = 0;
    int violations_tree = 0, violations_dantzig = 0;
    uint64_t steps = 0, solves_tree = 0, solves_dantzig = 0;
    FallStatus fall_tree, fall_dantzig;
};

ScenarioConfig with(Stepper s, double push_n, PushPoint point) {
    ScenarioConfig c;
    c.solver.stepper = s;
    add_push_at_half_second(c, push_n, point);
    return c;
}

// Steps a Tree and a Dantzig simulator of the same trial side by side, to `seconds` or (unless
// through_fall) until either falls.
Worst side_by_side(double push_n, double seconds, PushPoint point = PushPoint::BothShoulders,
                   bool through_fall = false, bool fixed_base = false) {
    ScenarioConfig ct = with(Stepper::Tree, push_n, point), cd = with(Stepper::Dantzig, push_n, point);
    ct.fixed_base = cd.fixed_base = fixed_base;
    Simulator st(ct), sd(cd);
    PdStandIn at(ct.sea, 20.0, 1.0, ct.step), ad(cd.sea, 20.0, 1.0, cd.step);
    Worst w;
    while (st.time() < seconds - 1e-9 &&
           (through_fall || !(st.fall().fallen || sd.fall().fallen))) {
        at.step(st);
        ad.step(sd);
        st.step();
        sd.step();
        const RobotTruth a = st.truth(), b = sd.truth();
        w.pitch = std::max(w.pitch, std::fabs(a.pelvis_pitch - b.pelvis_pitch));
        w.com = std::max(w.com, (a.com - b.com).norm());
        for (size_t j = 0; j < a.q.size(); ++j) {
            w.q = std::max(w.q, std::fabs(a.q[j] - b.q[j]));
            w.qd = std::max(w.qd, std::fabs(a.qd[j] - b.qd[j]));
            w.tau = std::max(w.tau, std::fabs(a.tau[j] - b.tau[j]));
        }
        for (Part p : {Part::RightFoot, Part::LeftFoot}) {
            const int i = static_cast<int>(p);
            w.foot_f = std::max(w.foot_f, (a.contacts.floor[i] - b.contacts.floor[i]).norm());
        }
        w.violations_tree += a.contacts.friction_violations;
        w.violations_dantzig += b.contacts.friction_violations;
        ++w.steps;
    }
    w.solves_tree = st.lcp_solves();
    w.solves_dantzig = sd.lcp_solves();
    w.fall_tree = st.fall();
    w.fall_dantzig = sd.fall();
    return w;
}

void print(const char* what, const Worst& w) {
    std::printf("  %-34s %llu steps: max |diff| pelvis pitch %.2e rad, CoM %.2e m, joint q %.2e "
                "rad, qd %.2e rad/s, drive tau %.2e Nm, foot force %.2e N; points outside the "
                "pyramid: tree %d, dantzig %d; LCP solves a step: tree %.3f, dantzig %.3f\n",
                what, static_cast<unsigned long long>(w.steps), w.pitch, w.com, w.q, w.qd, w.tau,
                w.foot_f, w.violations_tree, w.violations_dantzig,
                static_cast<double>(w.solves_tree) / static_cast<double>(w.steps),
                static_cast<double>(w.solves_dantzig) / static_cast<double>(w.steps));
}

// Round-off only: the two solve the same LCP; differences grow from 1e-16 through the closed
// loop of stabilizer and arms over the thousands of steps (measured in the comments).
void check_round_off(const Worst& w) {
    CHECK_LE(w.pitch, 1e-9);
    CHECK_LE(w.com, 1e-9);
    CHECK_LE(w.q, 1e-8);
    CHECK_LE(w.qd, 1e-6);
    CHECK_LE(w.tau, 1e-5);
    CHECK_LE(w.foot_f, 1e-4);
    CHECK(w.violations_tree == 0 && w.violations_dantzig == 0);
}

void standing_and_pushes() {
    const Worst both = side_by_side(40, 2.5);
    print("40 N both shoulders, 2.5 s", both);
    check_round_off(both);
    const Worst one = side_by_side(40, 1.5, PushPoint::RightShoulder);
    print("40 N right shoulder, 1.5 s", one);
    check_round_off(one);
}

void fall_on_the_wall() {
    // 150 N: the trunk hits the wall (the fall criterion) at the same step.
    const Worst f = side_by_side(150, 2.0);
    print("150 N to the fall", f);
    CHECK(f.fall_tree.fallen && f.fall_dantzig.fallen);
    CHECK(f.fall_tree.reason == f.fall_dantzig.reason);
    CHECK(std::fabs(f.fall_tree.time - f.fall_dantzig.time) < 1e-9);
    check_round_off(f);
    // Past the fall: the trunk slides on the wall, friction on its pyramid's edge; both inside
    // the pyramid, both near the same motion (the admissible set is 2% wide at a sliding point).
    const Worst p = side_by_side(150, 1.25, PushPoint::BothShoulders, true);
    print("150 N, 0.5 s past the fall", p);
    CHECK(p.violations_tree == 0);
    CHECK_LE(p.pitch, 1e-3);
    CHECK_LE(p.com, 1e-3);
}

void fixed_joint_falls_back() {
    // fixed_base adds a fixed joint TreeStep does not form: dWorldStep takes the steps, so the
    // two runs are the same computation.
    const Worst w = side_by_side(0, 0.3, PushPoint::BothShoulders, false, true);
    print("fixed base (dWorldStep fallback)", w);
    CHECK(w.pitch == 0.0 && w.q == 0.0);
}

void box_lcp_conditions() {
    // Random positive definite problems with every kind of row (free, one-sided, boxed, fixed),
    // cold and warm started: the solution meets the LCP conditions to round-off.
    std::mt19937 rng(2013);
    std::uniform_real_distribution<double> u(-1, 1);
    int worst_it = 0;
    double worst = 0;
    for (int trial = 0; trial < 300; ++trial) {
        const int n = 1 + trial % 30;
        Eigen::MatrixXd b(n, n);
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) b(i, j) = u(rng);
        const Eigen::MatrixXd s = b * b.transpose() + 1e-3 * Eigen::MatrixXd::Identity(n, n);
        Eigen::VectorXd q(n), lo(n), hi(n), x = Eigen::VectorXd::Zero(n);
        for (int i = 0; i < n; ++i) {
            q[i] = 3 * u(rng);
            switch (i % 4) {
                case 0: lo[i] = 0, hi[i] = dInfinity; break;
                case 1: lo[i] = -0.5, hi[i] = 0.5; break;
                case 2: lo[i] = -dInfinity, hi[i] = dInfinity; break;
                default: lo[i] = hi[i] = 0; break;
            }
        }
        std::vector<int8_t> state;
        for (int pass = 0; pass < 2; ++pass) {  // cold, then warm from the solution
            const int it = solve_box_lcp(s, q, lo, hi, x, state);
            CHECK(it > 0);
            worst_it = std::max(worst_it, it);
            const Eigen::VectorXd w = s * x - q;
            for (int i = 0; i < n; ++i) {
                CHECK(x[i] >= lo[i] && x[i] <= hi[i]);
                const double scale = 1 + q.cwiseAbs().maxCoeff();
                double v = 0;
                if (x[i] > lo[i] && x[i] < hi[i]) v = std::fabs(w[i]);
                else if (lo[i] == hi[i]) v = 0;
                else if (x[i] == lo[i]) v = std::max(-w[i], 0.0);
                else v = std::max(w[i], 0.0);
                worst = std::max(worst, v / scale);
            }
        }
    }
    std::printf("  box LCP: 300 problems up to 30 rows, worst stationarity %.1e (relative), at most "
                "%d iterations\n", worst, worst_it);
    CHECK_LE(worst, 1e-9);
}

}  // namespace

int main() {
    RUN(box_lcp_conditions);
    RUN(standing_and_pushes);
    RUN(fall_on_the_wall);
    RUN(fixed_joint_falls_back);
    return check::summary("sim_tree");
}
