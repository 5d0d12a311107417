// wb_planner_main.cpp - wb-planner: the planner process, as on the robot's PC. Robot state in
// from LCM (WB_STATE), the boards on the robot bus (SocketCAN), its decisions out on LCM; one
// PlannerNode cycle per state message, answered with WB_PLANNER (the lockstep handshake with
// wb-sim --planner external).
#include <signal.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <wallbrace/planner_event_t.hpp>
#include <wallbrace/planner_status_t.hpp>
#include <wallbrace/robot_state_t.hpp>

#include "wb/trial/wall_spec.hpp"
#include "wb/trial/cli.hpp"
#include "wb/trial/lcm_subscribe.hpp"
#include "wb/trial/lossy_bus.hpp"
#include "wb/trial/planner_node.hpp"
#include "wb/trial/summary.hpp"

extern "C" {
#include "wb_socketcan.h"
}

namespace {

constexpr const char* kProg = "wb-planner";

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

struct Handler {
    wb::trial::PlannerNode* node;
    double exit_at = -1;  // fault injection (--exit-at)
    bool started = false, ended = false;
    void on_state(const wallbrace::robot_state_t& m) {
        started = true;
        const double t = static_cast<double>(m.utime) * 1e-6;
        if (exit_at >= 0 && t + 1e-9 >= exit_at) {
            std::fprintf(stderr, "wb-planner: fault injection: dying at t = %.3f s (SIGKILL)\n", t);
            std::fflush(stderr);
            raise(SIGKILL);
        }
        node->on_state(m);
    }
    void on_sim_event(const wallbrace::planner_event_t& m) {
        if (m.kind == "end") ended = true;
    }
};

}  // namespace

int main(int argc, char** argv) {
    std::string lcm_url, bus_if = "vcan0", summary_path;
    double idle_timeout = 60;
    wb::trial::PlannerNodeConfig cfg;
    CLI::App app(
        "The planner process: WB_STATE in (LCM), the four arm joint boards on the robot bus\n"
        "(SocketCAN), trigger/optimization/alpha decisions out on LCM (WB_EVENT, WB_PLAN,\n"
        "WB_ALPHA, WB_PLANNER). Runs until wb-sim publishes its end event (WB_SIM_EVENT 'end'),\n"
        "SIGINT/SIGTERM, or --idle-timeout without a state.\n",
        kProg);
    wb::trial::set_help(app, "usage: wb-planner --lcm-url URL [options]",
                        "Exit status: 0 done, 1 run error, 2 usage.");
    app.add_option("--lcm-url", lcm_url, "LCM network (the simulation's)")->required();
    app.add_option("--bus", bus_if, "robot bus (a SocketCAN interface name)")
        ->capture_default_str()
        ->check([](const std::string& v) {
            return v.empty() || v.size() > 15 ? "an interface name has 1 to 15 characters"
                                              : std::string();
        });
    wb::trial::add_number(app, "--wall-distance", &cfg.arm.wall_distance, "L = rho of eq. 13 [m]");
    wb::trial::add_number(app, "--wall-incline", &cfg.arm.wall_mu, "mu of the wall line");
    double wall_yaw_deg = 0;
    wb::trial::add_number(app, "--wall-yaw", &wall_yaw_deg,
                          "the wall's yaw: its normal turned about +z from +x, toward the left "
                          "[deg] (host_sim/planner sagittal_wall.hpp)")
        ->check(wb::trial::number_in(-90.0, 90.0));
    wb::trial::add_number(app, "--idle-timeout", &idle_timeout,
                          "give up after S wall seconds without a state [s]")
        ->check(wb::trial::number_in(0.0, 86400.0, true));
    app.add_option("--summary", summary_path, "the planner's trial summary JSON at exit");
    bool check_only = false;
    double exit_at = -1;
    wb::trial::add_number(app, "--exit-at", &exit_at,
                          "fault injection: die (SIGKILL, as a crash) at the first state at or "
                          "after sim time T [s]; < 0: never")
        ->group("Fault injection");
    app.add_flag("--check", check_only,
                 "validate only: check every option as a run would, print 'ok' and exit 0, or "
                 "the error and exit 2; opens no bus or LCM");
    wb::trial::add_planner_options(app, &cfg);
    wb::trial::FrameLoss frame_loss;
    wb::trial::add_frame_loss_options(app, &frame_loss);
    wb::trial::parse_or_exit(app, argc, argv);
    cfg.arm.wall_yaw = wb::trial::yaw_from_degrees(wall_yaw_deg);  // as wb-sim's, bit for bit
    try {  // the same checks for a run and for --check
        wb::trial::check_planner_config(cfg);
    } catch (const std::invalid_argument& e) {
        wb::trial::usage_error(kProg, e.what());
    }
    if (check_only) {
        std::printf("ok\n");
        return 0;
    }
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);

    wb_socketcan sock{};
    char err[160];
    if (wb_socketcan_open(&sock, bus_if.c_str(), nullptr, nullptr, 0, 1, err, sizeof err) < 0) {
        std::fprintf(stderr, "wb-planner: %s\n", err);
        return 1;
    }
    int rc = 0;
    try {
        lcm::LCM lcm(lcm_url);
        if (!lcm.good()) throw std::runtime_error("LCM: cannot open " + lcm_url);
        wb::trial::RobotBusSync sync(&sock.iface);
        std::unique_ptr<wb::trial::LossyBus> lossy;  // fault injection (--frame-loss)
        if (frame_loss.p > 0) lossy = std::make_unique<wb::trial::LossyBus>(sync.bus(), frame_loss);
        wb::trial::PlannerNode node(cfg, lossy ? lossy->bus() : sync.bus(), &lcm, &sync);
        Handler h{&node, exit_at};
        wb::trial::subscribe_decoded<wallbrace::robot_state_t, Handler, &Handler::on_state>(
            lcm, "WB_STATE", &h);
        wb::trial::subscribe_decoded<wallbrace::planner_event_t, Handler, &Handler::on_sim_event>(
            lcm, "WB_SIM_EVENT", &h);
        std::fprintf(stderr, "wb-planner: on %s and %s, theta_th %.4f rad, arms %s\n", bus_if.c_str(),
                     lcm_url.c_str(), node.planner().threshold(), cfg.arm.arms_enabled ? "on" : "off");
        double idle = 0;
        while (!g_stop && !h.ended) {
            const int r = lcm.handleTimeout(100);
            if (r < 0) throw std::runtime_error("LCM: receive failed");
            if (r == 0) {
                // Before the first state: tell the simulation we are up (state_seq -1).
                if (!h.started) node.publish_status();
                idle += 0.1;
                if (idle >= idle_timeout)
                    throw std::runtime_error("no WB_STATE for " + std::to_string(idle_timeout) + " s");
            } else {
                idle = 0;
            }
        }
        if (!summary_path.empty()) {
            // the planner's summary, with what the lossy bus lost (null without one)
            auto j = nlohmann::ordered_json::parse(wb::trial::planner_summary_json(node));
            j["frame_loss"] = nlohmann::ordered_json::parse(wb::trial::frame_loss_json(lossy.get()));
            wb::trial::write_text_file(summary_path, j.dump(2) + "\n");
        }
        for (const std::string& e : node.record().master_events)
            std::fprintf(stderr, "wb-planner: master: %s\n", e.c_str());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "wb-planner: %s\n", e.what());
        rc = 1;
    }
    wb_socketcan_close(&sock);
    return rc;
}
