// wb_sim_main.cpp - wb-sim: the COMAN simulation with its arm SEAs driven by the joint boards in
// lockstep (in-process firmware, or armjoint-board processes over SocketCAN), and on the robot
// bus either the stand-in hold master, the planner in this process, or a planner process
// (wb-planner) answering every state message over LCM.
#include <signal.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <wallbrace/planner_event_t.hpp>
#include <wallbrace/planner_status_t.hpp>
#include <wallbrace/robot_state_t.hpp>

#include "wb/trial/wall_spec.hpp"

#include "wb/sim/simulator.hpp"
#include "wb/sim/state_publisher.hpp"
#include "wb/trial/lockstep.hpp"
#include "wb/trial/cli.hpp"
#include "wb/trial/lcm_subscribe.hpp"
#include "wb/trial/lossy_bus.hpp"
#include "pil_boards.hpp"
#include "wb/trial/planner_node.hpp"
#include "wb/trial/summary.hpp"

extern "C" {
#include "wb_socketcan.h"
}

namespace {

constexpr const char* kProg = "wb-sim";

[[noreturn]] void bad_usage(const std::string& msg) { wb::trial::usage_error(kProg, msg); }

using Json = nlohmann::ordered_json;  // keys in the order written

// v to the given decimals: the figures are printed as rounded as they always were.
double rounded(double v, int decimals) {
    const double scale = std::pow(10.0, decimals);
    return std::round(v * scale) / scale;
}

// One line; text that is not UTF-8 (none is expected) is replaced, never a throw at the end.
std::string dump(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

wb::sim::PushConfig parse_push(const std::string& text) {
    std::vector<std::string> f;
    std::stringstream ss(text);
    for (std::string item; std::getline(ss, item, ',');) f.push_back(item);
    if (f.size() != 3 && f.size() != 6 && f.size() != 7)
        bad_usage("--push: expected T,D,F[,DX,DY,DZ[,POINT]], got '" + text + "'");
    wb::sim::PushConfig p;
    p.start = wb::trial::parse_number("--push start", f[0]);
    p.duration = wb::trial::parse_number("--push duration", f[1]);
    p.magnitude = wb::trial::parse_number("--push force", f[2]);
    if (p.start < 0 || p.duration <= 0 || p.magnitude < 0)
        bad_usage("--push: start >= 0, duration > 0, force >= 0");
    if (f.size() >= 6)
        for (int i = 0; i < 3; ++i)
            p.direction[i] = wb::trial::parse_number("--push direction", f[3 + i]);
    // hypot: no overflow for large components (1e200,0,0 is a direction, not zero length)
    const double n = std::hypot(p.direction[0], p.direction[1], p.direction[2]);
    if (!std::isfinite(n)) bad_usage("--push: direction '" + text + "' is too long to normalize");
    if (n < 1e-9) bad_usage("--push: direction has zero length");
    if (f.size() == 7) {
        const std::string& pt = f[6];
        if (pt == "both_shoulders") p.point = wb::sim::PushPoint::BothShoulders;
        else if (pt == "right_shoulder") p.point = wb::sim::PushPoint::RightShoulder;
        else if (pt == "left_shoulder") p.point = wb::sim::PushPoint::LeftShoulder;
        else if (pt == "trunk") p.point = wb::sim::PushPoint::Trunk;
        else bad_usage("--push: point '" + pt + "' is not both_shoulders, right_shoulder, "
                       "left_shoulder or trunk");
    }
    return p;
}

// SIGUSR1 from the supervisor (tools/trial/runner.py, a [faults] planner_kill_s trial): the
// planner process is gone; the simulation runs on without it, as the robot would when its
// planner PC dies (the boards get no setpoints: their watchdog takes them to SAFE).
volatile sig_atomic_t g_planner_lost = 0;
void on_planner_lost(int) { g_planner_lost = 1; }

// SIGUSR2 from the supervisor (a vcan [faults] board_kill_s trial with a restart): the board's
// new process is up and listening, so its power may come back (the next SENSOR frame reaches it).
volatile sig_atomic_t g_board_ready = 0;
void on_board_ready(int) { g_board_ready = 1; }

// [faults] board_kill_s: one board loses power at `off` (sim time) and, when on >= 0, gets it
// back at `on`. Over vcan the supervisor kills the board's process when wb-sim says so and
// starts a new one when wb-sim asks (the lines on stderr below; SIGUSR2 when it is up).
struct BoardKill {
    int node = 0;  // 0: none
    double off = -1, on = -1;
};

BoardKill parse_board_kill(const std::string& text) {
    std::vector<double> v;
    std::string why;
    if (!wb::trial::parse_number_list(text, &v, &why))
        bad_usage("--board-kill: " + why + " (expected NODE,T_OFF[,T_ON])");
    if (v.size() != 2 && v.size() != 3)
        bad_usage("--board-kill: expected NODE,T_OFF[,T_ON], got '" + text + "'");
    BoardKill k;
    if (!(v[0] >= 1 && v[0] <= 4 && v[0] == std::floor(v[0])))
        bad_usage("--board-kill: node " + wb::trial::number_text(v[0]) + " is not 1..4");
    k.node = static_cast<int>(v[0]);
    k.off = v[1];
    k.on = v.size() == 3 ? v[2] : -1;
    if (!(k.off >= 0))
        bad_usage("--board-kill: T_OFF " + wb::trial::number_text(k.off) + " must be >= 0");
    if (!(k.on == -1 || k.on > k.off))
        bad_usage("--board-kill: T_ON " + wb::trial::number_text(k.on) +
                  " must be after T_OFF, or -1 (no restart)");
    return k;
}

// A wb-planner process: after each state message, wait for the WB_PLANNER status answering it.
class ExternalPlanner {
public:
    ExternalPlanner(lcm::LCM& lcm, double timeout_s) : lcm_(lcm), timeout_s_(timeout_s) {
        wb::trial::subscribe_decoded<wallbrace::planner_status_t, ExternalPlanner,
                                     &ExternalPlanner::on_status>(lcm_, "WB_PLANNER", this);
    }
    // Before the first state: the planner process says it is up (state_seq -1 heartbeats).
    void wait_up() {
        wait([this] { return heard_; }, "no WB_PLANNER message: is wb-planner running on the same "
                                        "LCM URL?");
    }
    void wait_answer(int64_t seq) {
        wait([this, seq] { return last_seq_ >= seq || g_planner_lost; },
             "planner silent: no WB_PLANNER answer to state seq " + std::to_string(seq));
    }
    bool lost() const { return g_planner_lost != 0; }

private:
    template <class Done>
    void wait(Done done, const std::string& what) {
        const auto t0 = std::chrono::steady_clock::now();
        while (!done()) {
            const double left = timeout_s_ - std::chrono::duration<double>(
                                                 std::chrono::steady_clock::now() - t0).count();
            if (left <= 0) throw std::runtime_error(what + " within " + std::to_string(timeout_s_) + " s");
            // in slices, so that SIGUSR1 (planner lost) is seen within 0.1 s
            lcm_.handleTimeout(std::clamp(static_cast<int>(left * 1000), 1, 100));
        }
    }
    void on_status(const wallbrace::planner_status_t& m) {
        heard_ = true;
        last_seq_ = std::max(last_seq_, m.state_seq);
    }
    lcm::LCM& lcm_;
    double timeout_s_;
    bool heard_ = false;
    int64_t last_seq_ = -1;
};

class NoHooks : public wb::trial::TickHooks {
public:
    void before_tick(uint32_t) override {}
    void after_step(uint32_t) override {}
};

void publish_sim_event(lcm::LCM* lcm, wb::sim::EventLogWriter* log, int64_t* seq, double t,
                       const std::string& kind, const std::string& detail) {
    if (!lcm && !log) return;
    wallbrace::planner_event_t m{};
    m.utime = std::llround(t * 1e6);
    m.seq = (*seq)++;
    m.kind = kind;
    m.arm = -1;
    m.value = t;
    m.detail = detail;
    wb::sim::publish(lcm, log, "WB_SIM_EVENT", m);
}

std::string slurp(const std::string& path) {
    std::ifstream f(path);
    if (!f) bad_usage("--config-text: cannot read " + path);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

}  // namespace

int main(int argc, char** argv) {
    double duration = 5, push_force = 0, push_start = 1, push_duration = 0.2;
    double stop_after_fall = -1, planner_timeout = 10, max_speed = 0;
    std::string transport = "inproc", bus_if = "vcan0", plant_if = "vcan1", lcm_url, traj;
    std::string event_log_path;
    std::vector<std::string> pil_sockets;  // --transport pil: the boards' SLCAN sockets
    std::string planner_mode = "none", summary_path, config_text_path;
    std::vector<std::string> push_texts;
    bool quiet = false, check_only = false;
    wb::trial::ArmHold hold;
    wb::trial::PlannerNodeConfig pcfg;
    wb::sim::ScenarioConfig cfg;
    CLI::App app("The ODE simulation of COMAN with the four arm joint boards in the loop, one 1 ms\n"
                 "tick at a time (lockstep), and on the robot bus the planner or a stand-in hold\n"
                 "master.\n",
                 kProg);
    wb::trial::set_help(
        app, "usage: wb-sim [options]",
        "Prints one JSON line (sim seconds per wall second, fall, board states).\n"
        "Exit status: 0 done, 1 run error (a silent board or planner is named), 2 usage.");
    const std::string trial = "trial", transport_g = "transport", master = "master",
                      output = "output";
    wb::trial::add_number(app, "--duration", &duration, "simulated seconds")->group(trial);
    app.add_option("--push", push_texts,
                   "a push: start T s, duration D s, force F N, direction (default 1,0,0: toward "
                   "the wall), POINT one of both_shoulders (default), right_shoulder, "
                   "left_shoulder, trunk; repeat for several pushes")
        ->type_name("T,D,F[,DX,DY,DZ[,POINT]]")
        ->allow_extra_args(false)
        ->group(trial);
    wb::trial::add_number(app, "--push-force", &push_force, "one push, the short form [N]")
        ->group(trial);
    wb::trial::add_number(app, "--push-start", &push_start, "[s]")->group(trial);
    wb::trial::add_number(app, "--push-duration", &push_duration, "[s]")->group(trial);
    wb::trial::add_number(app, "--wall-distance",
                          [&cfg](double d) {
                              cfg.wall.distance = d;
                              if (d <= 0) cfg.wall.enabled = false;  // old form of --no-wall
                          },
                          "wall distance L from the shoulder axis [m]")
        ->default_str(wb::trial::number_text(cfg.wall.distance))
        ->group(trial);
    wb::trial::add_number(app, "--wall-incline", &cfg.wall.incline,
                          "wall line x = mu z + rho")
        ->check(wb::trial::number_in(-1.0, 1.0))
        ->group(trial);
    wb::trial::add_number(app, "--wall-friction", &cfg.wall.friction,
                          "Coulomb friction coefficient of the wall")
        ->check(wb::trial::number_in(0.0, 2.0))
        ->group(trial);
    wb::trial::add_number(app, "--wall-yaw",
                          [&cfg](double deg) { cfg.wall.yaw = wb::trial::yaw_from_degrees(deg); },
                          "the wall's normal n_h = (cos yaw, sin yaw, 0), from the robot toward "
                          "the wall, about +z from +x (90: a wall at the robot's left) [deg]")
        ->default_str("0")
        ->check(wb::trial::number_in(-180.0, 180.0))
        ->group(trial);
    std::vector<std::string> extra_wall_texts;
    app.add_option("--extra-wall", extra_wall_texts,
                   "a further wall, the plane n_h . (p - O) = distance + incline (p_z - O_z) "
                   "(O the mid-shoulder point at the start); repeat for several (at most " +
                       std::to_string(wb::sim::kMaxExtraWalls) + ")")
        ->type_name("distance=M,yaw_deg=DEG[,incline=MU][,friction=F]")
        ->allow_extra_args(false)
        ->group(trial);
    app.add_flag_callback("--no-wall", [&cfg] { cfg.wall.enabled = false; },
                          "no primary wall (the --extra-wall ones stay)")
        ->group(trial);
    wb::trial::add_integer(app, "--seed",
                           [&cfg](long long s) { cfg.seed = static_cast<uint64_t>(s); }, 0,
                           9007199254740992LL, "simulation seed")
        ->default_str(std::to_string(cfg.seed))
        ->group(trial);
    wb::trial::add_number(app, "--state-rate", &cfg.publish_rate,
                          "WB_STATE rate, also the planner's cycle [Hz]")->group(trial);
    wb::trial::add_number(app, "--stop-after-fall", &stop_after_fall,
                          "end the run S sim seconds after the fall criterion latched "
                          "(default -1: run the whole duration)")->group(trial);
    wb::trial::add_number(app, "--max-speed", &max_speed,
                          "at most X simulated seconds per wall second (0: as fast as it "
                          "computes); results do not depend on it, but a logger that cannot "
                          "keep up drops messages")->group(trial);
    app.add_option("--config-text", config_text_path,
                   "the expanded trial config, published on WB_CONFIG")->group(trial);
    app.add_option("--transport", transport,
                   "inproc (firmware in this process), vcan, or pil (QEMU boards on "
                   "--pil-socket)")
        ->check(CLI::IsMember({"inproc", "vcan", "pil"}))
        ->capture_default_str()
        ->group(transport_g);
    app.add_option("--bus", bus_if, "robot bus for vcan")->capture_default_str()->group(transport_g);
    app.add_option("--plant", plant_if,
                   "plant I/O bus for vcan; four armjoint-board processes (--node 1..4) must "
                   "already be running on IF and --bus")
        ->capture_default_str()
        ->group(transport_g);
    app.add_option("--pil-socket", pil_sockets,
                   "pil: the Unix socket of board 1, 2, 3, 4 (in that order; QEMU's -chardev "
                   "socket,server=on, or wb-pil-board); the robot bus is in-process")
        ->type_name("PATH")
        ->group(transport_g);
    app.add_option("--planner", planner_mode,
                   "none (stand-in hold master), internal (the planner in this process) or "
                   "external (a wb-planner process on LCM: every state message waits for its "
                   "WB_PLANNER answer)")
        ->check(CLI::IsMember({"none", "internal", "external"}))
        ->capture_default_str()
        ->group(master);
    wb::trial::add_number(app, "--planner-timeout", &planner_timeout,
                          "external: wall seconds to wait for an answer [s]")->group(master);
    wb::trial::add_number(app, "--hold-stiffness", &hold.k_qi,
                          "stand-in: active stiffness k_qi of the hold [Nm/rad]")
        ->check(wb::trial::number_in(0.0, 1000.0))
        ->group(master);
    wb::trial::add_planner_options(app, &pcfg);
    wb::trial::FrameLoss frame_loss;
    wb::trial::add_frame_loss_options(app, &frame_loss);
    double stall_at = -1, stall_for = 0;
    wb::trial::add_number(app, "--stall-at", &stall_at,
                          "fault injection (vcan): at sim time T the plant stalls, no SENSOR "
                          "frame for --stall-for wall seconds, then goes on [s]; < 0: never")
        ->group("Fault injection");
    wb::trial::add_number(app, "--stall-for", &stall_for, "the stall's wall duration [s]")
        ->check(wb::trial::number_in(0.0, 3600.0))
        ->group("Fault injection");
    std::string board_kill_text;
    app.add_option("--board-kill", board_kill_text,
                   "fault injection: board NODE loses power at sim time T_OFF (no SENSOR frame, "
                   "no motor current) and gets it back at T_ON (a fresh board; -1 or none: "
                   "never). vcan: its process is killed and restarted by the supervisor, which "
                   "sends SIGUSR2 when the new one is up")
        ->type_name("NODE,T_OFF[,T_ON]")
        ->group("Fault injection");
    app.add_option("--lcm-url", lcm_url,
                   "publish WB_STATE/WB_PUSH/WB_CONFIG/WB_SIM_EVENT (and, with the internal "
                   "planner, its channels) to URL (default: off)")->group(output);
    app.add_option("--log", event_log_path,
                   "write every message this process publishes (the internal planner's too) to "
                   "FILE as an LCM event log, flushed per message: lossless, unlike a logger "
                   "on the LCM network; lcm-logplayer and lcm.EventLog read it")
        ->type_name("FILE")
        ->group(output);
    app.add_option("--trajectory", traj,
                   "CSV every 10 ms: t, pelvis pose, trunk pitch, joint angles, hands")
        ->group(output);
    app.add_option("--summary", summary_path,
                   "trial summary JSON (fall, pitch, hand forces; planner figures with the "
                   "internal planner)")->group(output);
    app.add_flag("--quiet", quiet, "no progress and no summary line")->group(output);
    app.add_flag("--check", check_only,
                 "validate only: check every option as a run would (the planner's, the "
                 "scenario's), print 'ok' and exit 0, or the error and exit 2; opens, starts "
                 "and writes nothing (tools.trial.run asks this before it starts a trial)")
        ->group(output);
    wb::trial::parse_or_exit(app, argc, argv);
    try {
        for (const std::string& p : push_texts) cfg.pushes.push_back(parse_push(p));
        for (const std::string& w : extra_wall_texts)
            cfg.extra_walls.push_back(wb::trial::parse_wall_spec(w));
    } catch (const CLI::ParseError& e) {
        bad_usage(e.what());
    } catch (const wb::trial::WallSpecError& e) {
        bad_usage(e.what());
    }
    if (cfg.extra_walls.size() > static_cast<size_t>(wb::sim::kMaxExtraWalls))
        bad_usage("--extra-wall: " + std::to_string(cfg.extra_walls.size()) + " given, at most " +
                  std::to_string(wb::sim::kMaxExtraWalls));
    if (max_speed < 0) bad_usage("--max-speed must be >= 0");
    if (!(stop_after_fall >= 0 || stop_after_fall == -1))  // only -1 means "never"
        bad_usage("--stop-after-fall: " + wb::trial::number_text(stop_after_fall) +
                  " is negative; expected a time >= 0, or -1 to run the whole duration");
    if (stall_at >= 0 && transport != "vcan")
        bad_usage("--stall-at: in-process the boards stop with the plant (no wall clock): "
                  "the stall needs --transport vcan");
    const BoardKill board_kill =
        board_kill_text.empty() ? BoardKill{} : parse_board_kill(board_kill_text);
    if (transport == "pil" && pil_sockets.size() != 4)
        bad_usage("--transport pil needs four --pil-socket (boards 1..4), got " +
                  std::to_string(pil_sockets.size()));
    if (transport == "pil" && planner_mode == "external")
        bad_usage("--transport pil: the robot bus is in this process, so the planner must be "
                  "too (--planner internal or none)");
    if (transport == "pil" && board_kill.node)
        bad_usage("--board-kill: not with --transport pil (a QEMU board cannot be power-cycled "
                  "in place yet); use inproc or vcan");
    if (planner_mode == "external" && frame_loss.p > 0)
        bad_usage("--frame-loss: the planner process holds the robot bus with --planner "
                  "external: give --frame-loss to wb-planner");
    if (planner_mode == "external" && lcm_url.empty())
        bad_usage("--planner external needs --lcm-url (the planner process listens there)");
    if (!(duration > 0) || push_force < 0 || push_duration < 0)
        bad_usage("--duration must be > 0, push force and duration >= 0");
    if (!(cfg.publish_rate >= 10 && cfg.publish_rate <= 1000))
        bad_usage("--state-rate must be in [10, 1000] Hz");
    cfg.duration = duration;
    if (board_kill.node && (board_kill.off >= duration || board_kill.on >= duration))
        bad_usage("--board-kill: " + board_kill_text + ": its times must be before the end of "
                  "the run (--duration " + wb::trial::number_text(duration) + ")");
    if (push_force > 0) {
        wb::sim::PushConfig p;
        p.start = push_start;
        p.duration = push_duration;
        p.magnitude = push_force;
        cfg.pushes.push_back(p);
    }
    for (const wb::sim::PushConfig& p : cfg.pushes)
        if (p.start >= duration)
            bad_usage("--push: a push at " + wb::trial::number_text(p.start) +
                      " s is after the end of the run (--duration " +
                      wb::trial::number_text(duration) + ")");
    pcfg.arm.wall_distance = cfg.wall.distance;
    pcfg.arm.wall_mu = cfg.wall.incline;
    pcfg.arm.wall_yaw = cfg.wall.yaw;  // [rad] (host_sim/planner sagittal_wall.hpp)
    // The same checks for a run and for --check: one rule set, before anything is opened.
    try {
        if (planner_mode == "internal") wb::trial::check_planner_config(pcfg);
        // The scenario as the run builds it (a wall through the initial stance is refused
        // there); a run with further walls checks it too before anything is opened.
        if (check_only || !cfg.extra_walls.empty() || cfg.wall.yaw != 0)
            wb::sim::Simulator probe(cfg);
    } catch (const std::invalid_argument& e) {
        bad_usage(e.what());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "wb-sim: %s\n", e.what());
        return 1;
    }
    if (check_only) {
        std::printf("ok\n");
        return 0;
    }
    const std::string config_text = config_text_path.empty() ? "" : slurp(config_text_path);

    try {
        const std::vector<int> nodes = {1, 2, 3, 4};
        std::unique_ptr<wb::PlantLink> plant;
        wb::pil::PilBoards* pil_link = nullptr;  // the PIL counters, printed at the end
        wb_bus* robot = nullptr;  // the master's endpoint
        std::unique_ptr<wb::trial::RobotBusSync> sync;
        wb_socketcan robot_sock{}, plant_sock{};
        bool robot_open = false, plant_open = false;
        struct Closer {
            wb_socketcan* s;
            bool* open;
            ~Closer() {
                if (*open) wb_socketcan_close(s);
            }
        } close_robot{&robot_sock, &robot_open}, close_plant{&plant_sock, &plant_open};
        if (transport == "inproc") {
            auto boards = std::make_unique<wb::InprocBoards>(nodes);
            robot = boards->open_robot_endpoint();
            plant = std::move(boards);
        } else if (transport == "pil") {
            auto boards = std::make_unique<wb::pil::PilBoards>(nodes, pil_sockets);
            robot = boards->open_robot_endpoint();
            pil_link = boards.get();
            plant = std::move(boards);
        } else {
            char err[160];
            if (planner_mode != "external") {
                if (wb_socketcan_open(&robot_sock, bus_if.c_str(), nullptr, nullptr, 0, 1, err,
                                      sizeof err) < 0)
                    throw std::runtime_error(err);
                robot_open = true;
                sync = std::make_unique<wb::trial::RobotBusSync>(&robot_sock.iface);
                robot = sync->bus();
            }
            if (wb_socketcan_open(&plant_sock, plant_if.c_str(), nullptr, nullptr, 0, 0, err,
                                  sizeof err) < 0)
                throw std::runtime_error(err);
            plant_open = true;
            plant = std::make_unique<wb::BusPlant>(&plant_sock.iface, nodes);
        }

        // Fault injection: the master's end of the robot bus loses frames (both directions).
        std::unique_ptr<wb::trial::LossyBus> lossy;
        if (frame_loss.p > 0 && robot) {
            lossy = std::make_unique<wb::trial::LossyBus>(robot, frame_loss);
            robot = lossy->bus();
        }
        wb::sim::Simulator sim(cfg);
        // The internal planner takes state messages from the publisher even without an LCM
        // URL: then they go to an in-process queue nobody reads.
        std::unique_ptr<lcm::LCM> lcm;
        // the summary's record is fed by the state publisher's hook: --summary needs it too
        const bool need_lcm = !lcm_url.empty() || planner_mode == "internal" ||
                              !event_log_path.empty() || !summary_path.empty();
        if (need_lcm) {
            lcm = std::make_unique<lcm::LCM>(lcm_url.empty() ? "memq://" : lcm_url);
            if (!lcm->good()) throw std::runtime_error("LCM: cannot open " + lcm_url);
        }
        lcm::LCM* out_lcm = lcm_url.empty() ? nullptr : lcm.get();
        std::unique_ptr<wb::sim::StatePublisher> pub;
        std::unique_ptr<wb::sim::EventLogWriter> event_log;
        if (!event_log_path.empty())
            event_log = std::make_unique<wb::sim::EventLogWriter>(event_log_path);
        if (event_log) {
            // stamps on the simulation's clock: the log replays at the simulated pace, however
            // fast the run was (max_speed 0)
            const int64_t start_us = std::chrono::duration_cast<std::chrono::microseconds>(
                                         std::chrono::system_clock::now().time_since_epoch())
                                         .count();
            event_log->set_clock(
                [start_us, &sim] { return start_us + std::llround(sim.time() * 1e6); });
        }
        if (lcm) pub = std::make_unique<wb::sim::StatePublisher>(*lcm, cfg.publish_rate);
        if (pub) pub->set_event_log(event_log.get());

        std::unique_ptr<wb::CanMaster> hold_master;
        std::unique_ptr<wb::trial::PlannerNode> node;
        std::unique_ptr<ExternalPlanner> external;
        std::unique_ptr<wb::trial::TickHooks> hooks;
        wb::trial::RobotBusSync* loop_sync = nullptr;
        wb::trial::StateRecord record(cfg);
        if (planner_mode == "none") {
            hold_master = std::make_unique<wb::CanMaster>(robot, nodes);
            hooks = std::make_unique<wb::trial::HoldMaster>(sim, *hold_master, nodes, hold);
            loop_sync = sync.get();
        } else {
            hooks = std::make_unique<NoHooks>();
            if (planner_mode == "internal") {
                node = std::make_unique<wb::trial::PlannerNode>(pcfg, robot, out_lcm, sync.get(), nodes);
                node->set_event_log(event_log.get());
            } else {
                external = std::make_unique<ExternalPlanner>(*lcm, planner_timeout);
            }
        }
        if (pub) {
            pub->set_state_hook([&](const wallbrace::robot_state_t& m) {
                record.on_state(m);
                if (node) node->on_state(m);
                if (external) external->wait_answer(m.seq);
            });
        }
        int64_t sim_event_seq = 0;
        if (external) signal(SIGUSR1, on_planner_lost);
        if (board_kill.node && transport == "vcan") signal(SIGUSR2, on_board_ready);
        bool board_off_done = false, board_on_done = false;
        // [faults] board_kill: the line the supervisor acts on, then the power and its event
        auto say_power = [&](const char* what, const char* note) {
            std::fprintf(stderr, "wb-sim: fault injection: board %d power %s at t = %.3f s%s\n",
                         board_kill.node, what, sim.time(), note);
        };
        auto set_power = [&](bool on) {
            plant->set_powered(board_kill.node, on);
            publish_sim_event(out_lcm, event_log.get(), &sim_event_seq, sim.time(),
                              on ? "board_power_on" : "board_power_off",
                              "board " + std::to_string(board_kill.node) +
                                  (on ? " powered again" : " loses power"));
        };
        bool planner_lost_published = false;
        if (external) external->wait_up();
        if (pub) {
            pub->publish_config(sim, config_text);
            pub->on_step(sim);
        }
        std::unique_ptr<wb::trial::TrajectoryWriter> out;
        if (!traj.empty()) {
            out = std::make_unique<wb::trial::TrajectoryWriter>(traj, sim);
            out->on_step(sim);
        }
        wb::trial::Lockstep loop(sim, *plant, *hooks, loop_sync);
        const auto t0 = std::chrono::steady_clock::now();
        int rc = 0;
        bool fall_published = false;
        double next_progress = 1.0;
        try {
            while (sim.time() < duration - 1e-9) {
                if (board_kill.node && !board_off_done && sim.time() + 1e-9 >= board_kill.off) {
                    // before the tick at T_OFF: that tick's SENSOR frame is the first it misses (the
                    // supervisor kills the process on this line: tools/trial/runner.py)
                    say_power("off", "");
                    set_power(false);
                    board_off_done = true;
                }
                if (board_kill.node && board_kill.on >= 0 && !board_on_done &&
                    sim.time() + 1e-9 >= board_kill.on) {
                    const bool vcan = transport == "vcan";
                    // vcan: the supervisor starts the new process on this line, SIGUSR2 when up
                    say_power("on", vcan ? ": waiting for its new process (SIGUSR2)" : "");
                    const auto w0 = std::chrono::steady_clock::now();
                    while (vcan && !g_board_ready) {
                        if (std::chrono::steady_clock::now() - w0 > std::chrono::seconds(120))
                            throw std::runtime_error(
                                "board " + std::to_string(board_kill.node) +
                                "'s new process did not come up within 120 s (no SIGUSR2)");
                        std::this_thread::sleep_for(std::chrono::milliseconds(5));
                    }
                    set_power(true);
                    board_on_done = true;
                }
                loop.tick();
                if (pub) pub->on_step(sim);
                if (out) out->on_step(sim);
                if (stall_at >= 0 && sim.time() + 1e-9 >= stall_at) {
                    std::fprintf(stderr, "wb-sim: fault injection: the plant stalls at t = %.3f "
                                 "s for %.3f s (no SENSOR frame)\n", sim.time(), stall_for);
                    publish_sim_event(out_lcm, event_log.get(), &sim_event_seq, sim.time(),
                                      "plant_stall", "no SENSOR frame for " +
                                      wb::trial::number_text(stall_for) + " s");
                    std::this_thread::sleep_for(std::chrono::duration<double>(stall_for));
                    stall_at = -1;
                }
                if (external && external->lost() && !planner_lost_published) {
                    std::fprintf(stderr, "wb-sim: at t = %.3f s: the planner process is gone "
                                 "(SIGUSR1): running on without it\n", sim.time());
                    publish_sim_event(out_lcm, event_log.get(), &sim_event_seq, sim.time(),
                                      "planner_lost", "the planner process is gone");
                    planner_lost_published = true;
                }
                const wb::sim::FallStatus& f = sim.fall();
                if (f.fallen && !fall_published) {
                    publish_sim_event(out_lcm, event_log.get(), &sim_event_seq, f.time, "fall",
                                      f.reason);
                    fall_published = true;
                }
                if (f.fallen && stop_after_fall >= 0 && sim.time() >= f.time + stop_after_fall - 1e-9)
                    break;
                if (max_speed > 0 && sim.steps() % 10 == 0) {
                    // Pacing only: sleeping never changes what the loop computes.
                    const auto due = t0 + std::chrono::duration<double>(sim.time() / max_speed);
                    if (due > std::chrono::steady_clock::now()) std::this_thread::sleep_until(due);
                }
                if (!quiet && sim.time() + 1e-9 >= next_progress) {
                    std::fprintf(stderr, "wb-sim: t = %.1f / %.1f s\n", sim.time(), duration);
                    next_progress += 1.0;
                }
            }
        } catch (const std::exception& e) {
            std::fprintf(stderr, "wb-sim: at t = %.3f s: %s\n", sim.time(), e.what());
            rc = 1;
        }
        publish_sim_event(out_lcm, event_log.get(), &sim_event_seq, sim.time(), "end",
                          rc == 0 ? "trial complete" : "run error");
        const double wall_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!summary_path.empty()) {
            Json summary;
            summary["sim"] = Json::parse(wb::trial::sim_summary_json(record, sim.fall()));
            summary["planner"] = node ? Json::parse(wb::trial::planner_summary_json(*node)) : Json();
            summary["transport"] = transport;
            summary["frame_loss"] = Json::parse(wb::trial::frame_loss_json(lossy.get()));
            summary["realtime_factor"] = rounded(sim.time() / wall_s, 4);
            summary["error"] = rc != 0;
            wb::trial::write_text_file(summary_path, dump(summary));
        }
        if (!quiet) {
            const wb::sim::FallStatus& f = sim.fall();
            const wb::CanMaster* m = hold_master ? hold_master.get() : node ? &node->master() : nullptr;
            std::vector<int> states;
            for (size_t i = 0; i < nodes.size(); ++i)
                states.push_back(loop.last_commands().empty() ? -1 : loop.last_commands()[i].state);
            const Json line = {{"transport", transport},
                               {"planner", planner_mode},
                               {"sim_seconds", rounded(sim.time(), 3)},
                               {"wall_seconds", rounded(wall_s, 4)},
                               {"realtime_factor", rounded(sim.time() / wall_s, 3)},
                               {"fallen", f.fallen},
                               {"fall_reason", f.reason},
                               {"board_states", states},
                               {"frames_sent", m ? m->frames_sent() : 0},
                               {"frames_received", m ? m->frames_received() : 0}};
            std::printf("%s\n", dump(line).c_str());
        }
        if (pil_link && !quiet) std::fprintf(stderr, "wb-sim: PIL bridge:\n%s", pil_link->report().c_str());
        if (hold_master)
            for (const wb::MasterEvent& e : hold_master->take_events())
                std::fprintf(stderr, "wb-sim: master at %.3f s: %s\n", e.t, e.what.c_str());
        if (node)
            for (const std::string& e : node->record().master_events)
                std::fprintf(stderr, "wb-sim: planner's master: %s\n", e.c_str());
        // the summary line is the run's answer: one that did not reach stdout is an error
        if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
            std::fprintf(stderr, "wb-sim: cannot write the summary line to stdout: %s\n",
                         std::strerror(errno));
            return 1;
        }
        return rc;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "wb-sim: %s\n", e.what());
        return 1;
    }
}
