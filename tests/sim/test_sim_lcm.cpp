// test_sim_lcm.cpp - StatePublisher over LCM memq:// (no network): config once, state at the
// configured sim-time rate with consecutive sequence numbers, push events; decoded by both the
// generated C++ and C bindings.
#include <unistd.h>

#include <cstdio>
#include <map>
#include <lcm/lcm-cpp.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>
#include <wallbrace/push_event_t.hpp>
#include <wallbrace/robot_state_t.hpp>
#include <wallbrace/trial_config_t.hpp>
#include <wallbrace_robot_state_t.h>
#include <wallbrace_trial_config_t.h>

#include "check.hpp"
#include "wb/sim/state_publisher.hpp"

using namespace wb::sim;

namespace {

// A scenario with one push of magnitude [N] from start for duration [s].
ScenarioConfig one_push(double start, double duration, double magnitude) {
    ScenarioConfig c;
    PushConfig p;
    p.start = start;
    p.duration = duration;
    p.magnitude = magnitude;
    c.pushes.push_back(p);
    return c;
}

struct Sink {
    std::vector<wallbrace::robot_state_t> states;
    std::vector<wallbrace::push_event_t> pushes;
    std::vector<wallbrace::trial_config_t> configs;
    int c_decoded = 0;
    void on_state(const lcm::ReceiveBuffer* rb, const std::string&,
                  const wallbrace::robot_state_t* m) {
        states.push_back(*m);
        wallbrace_robot_state_t c{};
        if (wallbrace_robot_state_t_decode(rb->data, 0, static_cast<int>(rb->data_size), &c) > 0) {
            if (c.utime == m->utime && c.num_joints == m->num_joints) ++c_decoded;
            wallbrace_robot_state_t_decode_cleanup(&c);
        }
    }
    void on_push(const lcm::ReceiveBuffer*, const std::string&, const wallbrace::push_event_t* m) {
        pushes.push_back(*m);
    }
    void on_config(const lcm::ReceiveBuffer*, const std::string&,
                   const wallbrace::trial_config_t* m) {
        configs.push_back(*m);
    }
};

void on_state(const lcm::ReceiveBuffer* rb, const std::string& ch,
              const wallbrace::robot_state_t* m, Sink* s) {
    s->on_state(rb, ch, m);
}
void on_push(const lcm::ReceiveBuffer* rb, const std::string& ch,
             const wallbrace::push_event_t* m, Sink* s) {
    s->on_push(rb, ch, m);
}
void on_config(const lcm::ReceiveBuffer* rb, const std::string& ch,
               const wallbrace::trial_config_t* m, Sink* s) {
    s->on_config(rb, ch, m);
}

void memq_round_trip() {
    lcm::LCM lcm("memq://");
    CHECK(lcm.good());
    Sink sink;
    // subscribeFunction, not the member-function overload: GCC's UBSan flags the latter's
    // pointer-to-member call in LCM 1.3.1's lcm-cpp-impl.hpp (line 88) as a null access.
    lcm.subscribeFunction("WB_STATE", &on_state, &sink);
    lcm.subscribeFunction("WB_PUSH", &on_push, &sink);
    lcm.subscribeFunction("WB_CONFIG", &on_config, &sink);

    ScenarioConfig c = one_push(0.05, 0.02, 10);
    c.wall.distance = 0.35;
    Simulator sim(c);
    StatePublisher pub(lcm, c.publish_rate);
    pub.publish_config(sim);
    pub.on_step(sim);  // t = 0
    for (int i = 0; i < 100; ++i) {
        sim.step();
        pub.on_step(sim);
        while (lcm.handleTimeout(0) > 0) {
        }
    }
    while (lcm.handleTimeout(0) > 0) {
    }
    // 0.1 s at 500 Hz: t = 0, 2, ..., 100 ms -> 51 messages.
    CHECK(sink.states.size() == 51);
    CHECK(sink.c_decoded == static_cast<int>(sink.states.size()));
    for (size_t i = 0; i < sink.states.size(); ++i) {
        CHECK(sink.states[i].seq == static_cast<int64_t>(i));
        CHECK(sink.states[i].utime == static_cast<int64_t>(i) * 2000);
    }
    const wallbrace::robot_state_t& last = sink.states.back();
    CHECK(last.num_joints == 23);
    CHECK(last.joint_names.size() == 23 && last.joint_names[0] == sim.joint_names()[0]);
    CHECK_NEAR(last.com[2], sim.truth().com.z(), 1e-12);
    CHECK_NEAR(last.imu_quat[0], sim.truth().imu.attitude.w(), 1e-12);
    // Feet carry the weight (within the push's 10 N and the settling).
    CHECK_NEAR(last.foot_force[0][2] + last.foot_force[1][2], 28.36 * 9.81, 30);
    CHECK(sink.pushes.size() == 2);
    if (sink.pushes.size() == 2) {
        CHECK(sink.pushes[0].started && !sink.pushes[1].started);
        CHECK(sink.pushes[0].utime == 50000 && sink.pushes[1].utime == 70000);
        CHECK(sink.pushes[0].point == "both_shoulders");
        CHECK_NEAR(sink.pushes[0].force[0], 10, 1e-12);
    }
    CHECK(sink.configs.size() == 1);
    if (!sink.configs.empty()) {
        CHECK_NEAR(sink.configs[0].wall_distance, 0.35, 0);
        CHECK(sink.configs[0].config_text == describe(sim.config()));
        CHECK(sink.configs[0].config_text.find("distance = 0.34999999999999998") !=
              std::string::npos);
    }
}

// The publisher's event log (wb-sim --log) holds exactly what went out on LCM: every message,
// in order, on its channel, byte for byte, with non-decreasing wall-clock stamps; it is on disk
// as soon as publish returns (read back while the writer is still open).
void event_log_holds_every_message() {
    lcm::LCM lcm("memq://");
    CHECK(lcm.good());
    struct Wire {
        std::vector<std::pair<std::string, std::string>> got;
    } wire;
    lcm.subscribeFunction(".*", +[](const lcm::ReceiveBuffer* rb, const std::string& ch, Wire* w) {
        w->got.emplace_back(ch, std::string(static_cast<const char*>(rb->data), rb->data_size));
    }, &wire);
    const std::string path = "/tmp/wb_sim_lcm_" + std::to_string(getpid()) + ".lcmlog";
    const ScenarioConfig c = one_push(0.01, 0.02, 10);
    Simulator sim(c);
    EventLogWriter log(path);
    StatePublisher pub(lcm, c.publish_rate);
    pub.set_event_log(&log);
    pub.publish_config(sim);
    pub.on_step(sim);
    for (int i = 0; i < 50; ++i) {
        sim.step();
        pub.on_step(sim);
        while (lcm.handleTimeout(0) > 0) {
        }
    }
    // 26 states (0..50 ms at 500 Hz), 2 push events, 1 config.
    std::map<std::string, int> per;
    for (const auto& m : wire.got) ++per[m.first];
    CHECK(per["WB_STATE"] == 26 && per["WB_PUSH"] == 2 && per["WB_CONFIG"] == 1);
    CHECK(wire.got.size() == 29);
    for (const auto& [ch, k] : per) std::printf("  %s: %d\n", ch.c_str(), k);
    CHECK(log.events() == wire.got.size());
    lcm::LogFile in(path, "r");
    CHECK(in.good());
    size_t n = 0;
    int64_t last_stamp = 0;
    for (const lcm::LogEvent* ev = in.readNextEvent(); ev; ev = in.readNextEvent(), ++n) {
        if (n >= wire.got.size()) break;
        CHECK(ev->channel == wire.got[n].first);
        CHECK(std::string(static_cast<const char*>(ev->data), ev->datalen) == wire.got[n].second);
        CHECK(ev->timestamp >= last_stamp && ev->timestamp > 1'600'000'000'000'000);
        last_stamp = ev->timestamp;
    }
    CHECK(n == wire.got.size());
    std::remove(path.c_str());
    // A log that cannot be created is an error naming the path.
    bool threw = false;
    try {
        EventLogWriter bad("/nonexistent-dir/x.lcmlog");
    } catch (const std::runtime_error& e) {
        threw = std::string(e.what()).find("/nonexistent-dir/x.lcmlog") != std::string::npos;
    }
    CHECK(threw);
}

// The walls in WB_CONFIG (trial_config_t: wall_yaw, num_extra_walls, extra_walls[n][4] =
// distance, yaw, incline, friction) round-trip exactly through LCM, decoded by the C++ and the
// C bindings, and describe() lists every wall ([wall] with its yaw, one [[extra_wall]] each).
void config_walls_round_trip() {
    lcm::LCM lcm("memq://");
    CHECK(lcm.good());
    struct Got {
        std::vector<wallbrace::trial_config_t> cpp;
        std::vector<std::vector<double>> c_rows;  // per message: the C binding's flat rows
        std::vector<double> c_yaw;
    } got;
    lcm.subscribeFunction("WB_CONFIG", +[](const lcm::ReceiveBuffer* rb, const std::string&,
                                           const wallbrace::trial_config_t* m, Got* g) {
        g->cpp.push_back(*m);
        wallbrace_trial_config_t c{};
        if (wallbrace_trial_config_t_decode(rb->data, 0, static_cast<int>(rb->data_size), &c) > 0) {
            std::vector<double> rows;
            for (int i = 0; i < c.num_extra_walls; ++i)
                for (int k = 0; k < 4; ++k) rows.push_back(c.extra_walls[i][k]);
            g->c_rows.push_back(rows);
            g->c_yaw.push_back(c.wall_yaw);
            wallbrace_trial_config_t_decode_cleanup(&c);
        }
    }, &got);
    ScenarioConfig c;
    c.wall.yaw = 0.5235987755982988;  // 30 deg
    WallConfig side;
    side.distance = 0.35;
    side.yaw = 1.5707963267948966;  // 90 deg: the robot's left
    side.friction = 0.5;
    WallConfig back;
    back.distance = 0.6;
    back.yaw = -3.0;
    back.incline = -0.1;
    c.extra_walls = {side, back};
    Simulator sim(c);
    StatePublisher pub(lcm, c.publish_rate);
    pub.publish_config(sim);
    while (lcm.handleTimeout(0) > 0) {
    }
    CHECK(got.cpp.size() == 1 && got.c_rows.size() == 1);
    if (got.cpp.size() != 1 || got.c_rows.size() != 1) return;
    const wallbrace::trial_config_t& m = got.cpp[0];
    CHECK(m.wall_yaw == c.wall.yaw && got.c_yaw[0] == c.wall.yaw);
    CHECK(m.num_extra_walls == 2);
    CHECK(m.extra_walls.size() == 2);
    const std::vector<double> want = {0.35, side.yaw, 0.0, 0.5, 0.6, -3.0, -0.1, 0.8};
    std::vector<double> cpp_rows;
    for (const auto& r : m.extra_walls) cpp_rows.insert(cpp_rows.end(), r.begin(), r.end());
    CHECK(cpp_rows == want);
    CHECK(got.c_rows[0] == want);
    const std::string& t = m.config_text;
    CHECK(t.find("[wall]\nenabled = true\ndistance = 0.29999999999999999\nincline = 0\n"
                 "friction = 0.80000000000000004\nyaw = 0.52359877559829882\n") !=
          std::string::npos);
    size_t n = 0;
    for (size_t at = t.find("[[extra_wall]]"); at != std::string::npos;
         at = t.find("[[extra_wall]]", at + 1))
        ++n;
    CHECK(n == 2);
    CHECK(t.find("distance = 0.59999999999999998\nincline = -0.10000000000000001\n"
                 "friction = 0.80000000000000004\nyaw = -3\n") != std::string::npos);
}

}  // namespace

int main() {
    RUN(memq_round_trip);
    RUN(config_walls_round_trip);
    RUN(event_log_holds_every_message);
    return check::summary("sim_lcm");
}
