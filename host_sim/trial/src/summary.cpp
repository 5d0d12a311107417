// summary.cpp - see summary.hpp.
#include "wb/trial/summary.hpp"

#include <algorithm>
#include <cmath>
#include <wallbrace/planner_status_t.hpp>
#include <wallbrace/robot_state_t.hpp>

#include "wb/planner/json.hpp"
#include "wb/planner/norm.hpp"

namespace wb::trial {

using planner::JsonWriter;

void StateRecord::on_state(const wallbrace::robot_state_t& s) {
  ++n_;
  t_ = static_cast<double>(s.utime) * 1e-6;
  max_pitch_ = std::max(max_pitch_, s.pelvis_pitch);
  final_pitch_ = s.pelvis_pitch;
  for (int h = 0; h < 2; ++h) {
    const double* f = s.hand_force[h];
    peak_force_[h] = std::max(peak_force_[h], std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]));
  }
}

namespace {

// A time that may not have happened: null when negative.
JsonWriter& maybe_time(JsonWriter& w, double t) {
  return t < 0 ? w.raw("null") : w.value(t);
}

}  // namespace

std::string sim_summary_json(const StateRecord& r, const sim::FallStatus& fall) {
  JsonWriter w;
  w.begin_object();
  w.key("fell").value(fall.fallen);
  w.key("fall_reason");
  if (fall.fallen) w.value(fall.reason); else w.raw("null");
  w.key("fall_time_s");
  maybe_time(w, fall.fallen ? fall.time : -1);
  w.key("duration_s").value(r.duration());
  w.key("max_trunk_pitch_rad").value(r.count() ? r.max_pitch() : 0.0);
  w.key("final_trunk_pitch_rad").value(r.final_pitch());
  w.key("peak_hand_force_N").begin_object();
  w.key("right").value(r.peak_hand_force()[0]);
  w.key("left").value(r.peak_hand_force()[1]);
  w.end_object();
  w.key("states").value(static_cast<int>(r.count()));
  w.end_object();
  return w.str();
}

std::string planner_summary_json(const PlannerNode& p) {
  const PlannerRecord& r = p.record();
  const wallbrace::planner_status_t& st = p.status();
  JsonWriter w;
  w.begin_object();
  w.key("theta_th_rad").value(p.planner().threshold());
  w.key("trigger_time_s");
  maybe_time(w, r.trigger_time);
  w.key("contact_time_s").begin_object();
  w.key("right");
  maybe_time(w, r.contact_time[0]);
  w.key("left");
  maybe_time(w, r.contact_time[1]);
  w.end_object();
  w.key("optimization");
  if (!r.optimized) {
    w.raw("null");
  } else {
    const planner::Result& o = r.result;
    w.begin_object();
    w.key("method").value(planner::method_name(o.method));
    w.key("norm").value(planner::norm_name(o.norm));
    w.key("status").value(planner::status_name(o.status));
    w.key("feasible").value(o.feasible);
    w.key("fallback").value(o.fallback);
    w.key("q").array(o.q.data(), 2);
    w.key("q_urdf").array(o.q_urdf.data(), 2);
    w.key("k_qi").array(o.k_qi.data(), 2);
    w.key("k_q").array(o.k_q.data(), 2);
    w.key("cost").value(o.cost);
    w.key("solve_time_us").value(o.solve_time_us);
    w.end_object();
  }
  w.key("alpha_range").begin_object();
  for (int arm = 0; arm < 2; ++arm) {
    w.key(arm == 0 ? "right" : "left");
    if (r.alpha_max[arm] < 0) {
      w.raw("null");
    } else {
      const double range[2] = {r.alpha_min[arm], r.alpha_max[arm]};
      w.array(range, 2);
    }
  }
  w.end_object();
  w.key("rejected_frames").begin_object();
  for (int k = 0; k < 4; ++k) w.key(std::to_string(k + 1)).value(st.board_rejected[k]);
  w.end_object();
  w.key("decode_errors").value(static_cast<int>(st.decode_errors));
  w.key("frames_sent").value(static_cast<int>(st.frames_sent));
  w.key("frames_received").value(static_cast<int>(st.frames_received));
  std::string list;
  for (size_t i = 0; i < r.master_events.size(); ++i)
    list += (i ? ", " : "") + planner::json_quote(r.master_events[i]);
  w.key("master_events").raw("[" + list + "]");
  w.end_object();
  return w.str();
}

}  // namespace wb::trial
