// wb_sim_main.cpp - wb-sim: the COMAN simulation with its arm SEAs driven by the joint boards in
// lockstep (in-process firmware, or armjoint-board processes over SocketCAN), a CanMaster
// holding the arms at their posture, optional LCM output and a comparison trajectory.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <stdexcept>
#include <string>

#include "wb/sim/simulator.hpp"
#include "wb/sim/state_publisher.hpp"
#include "wb/trial/lockstep.hpp"

extern "C" {
#include "wb_socketcan.h"
}

namespace {

void usage(std::FILE* f) {
    std::fprintf(
        f,
        "usage: wb-sim [options]\n"
        "The ODE simulation of COMAN with the four arm joint boards in the loop, one 1 ms tick\n"
        "at a time (lockstep); a CAN master enables the boards and holds the arms at their\n"
        "initial posture with a low stiffness (stand-in for the planner).\n"
        "  --duration S          simulated seconds (default 5)\n"
        "  --push-force N        push magnitude toward the wall, both shoulders (default 0: none)\n"
        "  --push-start S        push start, sim time (default 1)\n"
        "  --push-duration S     push length (default 0.2)\n"
        "  --wall-distance M     wall distance L from the shoulder axis (default 0.3; <= 0: no wall)\n"
        "  --transport T         inproc (firmware in this process, default) or vcan\n"
        "  --bus IF              robot bus for vcan (default vcan0)\n"
        "  --plant IF            plant I/O bus for vcan (default vcan1); four armjoint-board\n"
        "                        processes (--node 1..4) must already be running on IF and --bus\n"
        "  --hold-stiffness K    active stiffness k_qi of the hold setpoint, Nm/rad (default 10)\n"
        "  --lcm-url URL         publish WB_STATE/WB_PUSH/WB_CONFIG to URL (default: off;\n"
        "                        'memq://' for in-process)\n"
        "  --trajectory FILE     CSV every 10 ms: t, pelvis pose, trunk pitch, joint angles, hands\n"
        "  --quiet               no summary line\n"
        "  --help                this text\n"
        "Prints one JSON summary line (sim seconds per wall second, fall, board states).\n"
        "Exit status: 0 done, 1 run error (e.g. a silent board), 2 usage.\n");
}

double number(const char* opt, const char* s) {
    char* end = nullptr;
    const double v = std::strtod(s, &end);
    if (end == s || *end != '\0' || !std::isfinite(v)) {
        std::fprintf(stderr, "wb-sim: %s: '%s' is not a number\n", opt, s);
        std::exit(2);
    }
    return v;
}

}  // namespace

int main(int argc, char** argv) {
    double duration = 5, push_force = 0, push_start = 1, push_duration = 0.2, wall = 0.3;
    std::string transport = "inproc", bus_if = "vcan0", plant_if = "vcan1", lcm_url, traj;
    bool quiet = false;
    wb::trial::ArmHold hold;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto val = [&]() -> const char* {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "wb-sim: %s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--help" || a == "-h") {
            usage(stdout);
            return 0;
        } else if (a == "--duration") {
            duration = number("--duration", val());
        } else if (a == "--push-force") {
            push_force = number("--push-force", val());
        } else if (a == "--push-start") {
            push_start = number("--push-start", val());
        } else if (a == "--push-duration") {
            push_duration = number("--push-duration", val());
        } else if (a == "--wall-distance") {
            wall = number("--wall-distance", val());
        } else if (a == "--transport") {
            transport = val();
        } else if (a == "--bus") {
            bus_if = val();
        } else if (a == "--plant") {
            plant_if = val();
        } else if (a == "--hold-stiffness") {
            hold.k_qi = number("--hold-stiffness", val());
        } else if (a == "--lcm-url") {
            lcm_url = val();
        } else if (a == "--trajectory") {
            traj = val();
        } else if (a == "--quiet") {
            quiet = true;
        } else {
            std::fprintf(stderr, "wb-sim: unknown option '%s' (see --help)\n", a.c_str());
            return 2;
        }
    }
    if (transport != "inproc" && transport != "vcan") {
        std::fprintf(stderr, "wb-sim: --transport must be inproc or vcan\n");
        return 2;
    }
    if (!(duration > 0) || push_force < 0 || push_duration < 0) {
        std::fprintf(stderr, "wb-sim: --duration must be > 0, push force and duration >= 0\n");
        return 2;
    }

    wb::sim::ScenarioConfig cfg;
    cfg.duration = duration;
    cfg.wall.enabled = wall > 0;
    if (wall > 0) cfg.wall.distance = wall;
    if (push_force > 0) {
        wb::sim::PushConfig p;
        p.start = push_start;
        p.duration = push_duration;
        p.magnitude = push_force;
        cfg.pushes.push_back(p);
    }

    try {
        const std::vector<int> nodes = {1, 2, 3, 4};
        std::unique_ptr<wb::PlantLink> plant;
        std::unique_ptr<wb::CanMaster> master;
        std::unique_ptr<wb::trial::RobotBusSync> sync;
        wb_socketcan robot_sock{}, plant_sock{};
        bool sockets = false;
        if (transport == "inproc") {
            auto boards = std::make_unique<wb::InprocBoards>(nodes);
            master = std::make_unique<wb::CanMaster>(boards->open_robot_endpoint(), nodes);
            plant = std::move(boards);
        } else {
            char err[160];
            if (wb_socketcan_open(&robot_sock, bus_if.c_str(), nullptr, nullptr, 0, 1, err,
                                  sizeof err) < 0)
                throw std::runtime_error(err);
            if (wb_socketcan_open(&plant_sock, plant_if.c_str(), nullptr, nullptr, 0, 0, err,
                                  sizeof err) < 0) {
                wb_socketcan_close(&robot_sock);
                throw std::runtime_error(err);
            }
            sockets = true;
            sync = std::make_unique<wb::trial::RobotBusSync>(&robot_sock.iface);
            master = std::make_unique<wb::CanMaster>(sync->bus(), nodes);
            plant = std::make_unique<wb::BusPlant>(&plant_sock.iface, nodes);
        }

        wb::sim::Simulator sim(cfg);
        std::unique_ptr<lcm::LCM> lcm;
        std::unique_ptr<wb::sim::StatePublisher> pub;
        if (!lcm_url.empty()) {
            lcm = std::make_unique<lcm::LCM>(lcm_url);
            if (!lcm->good()) throw std::runtime_error("LCM: cannot open " + lcm_url);
            pub = std::make_unique<wb::sim::StatePublisher>(*lcm, cfg.publish_rate);
            pub->publish_config(sim);
            pub->on_step(sim);
        }
        std::unique_ptr<wb::trial::TrajectoryWriter> out;
        if (!traj.empty()) {
            out = std::make_unique<wb::trial::TrajectoryWriter>(traj, sim);
            out->on_step(sim);
        }
        wb::trial::Lockstep loop(sim, *plant, *master, hold, sync.get());
        const auto t0 = std::chrono::steady_clock::now();
        int rc = 0;
        try {
            while (sim.time() < duration - 1e-9) {
                loop.tick();
                if (pub) pub->on_step(sim);
                if (out) out->on_step(sim);
            }
        } catch (const std::exception& e) {
            std::fprintf(stderr, "wb-sim: at t = %.3f s: %s\n", sim.time(), e.what());
            rc = 1;
        }
        const double wall_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!quiet) {
            const wb::sim::FallStatus& f = sim.fall();
            std::printf("{\"transport\": \"%s\", \"sim_seconds\": %.3f, \"wall_seconds\": %.4f, "
                        "\"realtime_factor\": %.3f, \"fallen\": %s, \"fall_reason\": \"%s\", "
                        "\"board_states\": [",
                        transport.c_str(), sim.time(), wall_s, sim.time() / wall_s,
                        f.fallen ? "true" : "false", f.reason.c_str());
            for (size_t i = 0; i < nodes.size(); ++i)
                std::printf("%s%d", i ? ", " : "",
                            loop.last_commands().empty() ? -1 : loop.last_commands()[i].state);
            std::printf("], \"frames_sent\": %llu, \"frames_received\": %llu}\n",
                        static_cast<unsigned long long>(master->frames_sent()),
                        static_cast<unsigned long long>(master->frames_received()));
        }
        for (const wb::MasterEvent& e : master->take_events())
            std::fprintf(stderr, "wb-sim: master at %.3f s: %s\n", e.t, e.what.c_str());
        if (sockets) {
            wb_socketcan_close(&robot_sock);
            wb_socketcan_close(&plant_sock);
        }
        return rc;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "wb-sim: %s\n", e.what());
        return 1;
    }
}
