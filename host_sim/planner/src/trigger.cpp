#include "wb/planner/trigger.hpp"

#include <cmath>
#include <stdexcept>

namespace wb::planner {

double trigger_threshold(double L, double x_star, double h) {
  if (!(h > 0)) throw std::invalid_argument("trigger: CoM height h must be > 0");
  if (!(x_star < L)) throw std::invalid_argument("trigger: x* must be less than L");
  return std::atan((L - x_star) / h);  // eq. 1
}

FallTrigger::FallTrigger(double theta_th, double debounce_s)
    : theta_th_(theta_th), debounce_s_(debounce_s) {
  if (!(debounce_s >= 0)) throw std::invalid_argument("trigger: debounce must be >= 0");
}

bool FallTrigger::update(double t, double pitch) {
  if (fired_) return false;
  if (!(pitch > theta_th_)) {  // a NaN sample counts as below: it never fires the arms
    above_since_ = -1;
    return false;
  }
  if (above_since_ < 0) above_since_ = t;
  if (t - above_since_ + 1e-12 >= debounce_s_) {
    fired_ = true;
    fire_time_ = t;
    return true;
  }
  return false;
}

}  // namespace wb::planner
