// trigger.hpp - the fall trigger of eq. 1: the arms move when the trunk pitch measured by the
// IMU exceeds theta_th = atan((L - x*) / h), debounced against IMU noise.
#pragma once

namespace wb::planner {

// Eq. 1. L: wall distance, x_star: distance from the wall at which the arms move, h: CoM
// height (taken constant, the paper's linear inverted pendulum). Throws std::invalid_argument
// for h <= 0 or x_star >= L (the trigger would never or always fire).
double trigger_threshold(double L, double x_star, double h);

// Latches once the pitch has stayed above the threshold for debounce_s of sim time: a single
// noisy sample above it does not fire, a real fall does, debounce_s late at most. Pitch is
// positive when the trunk leans toward the wall.
class FallTrigger {
 public:
  FallTrigger(double theta_th, double debounce_s);
  // One IMU sample at sim time t; returns true on the sample that fires (once).
  bool update(double t, double pitch);
  bool fired() const { return fired_; }
  double fire_time() const { return fire_time_; }     // sim time it fired, or -1
  double crossing_time() const { return above_since_; }  // start of the run that fired
  double threshold() const { return theta_th_; }

 private:
  double theta_th_, debounce_s_;
  double above_since_ = -1, fire_time_ = -1;
  bool fired_ = false;
};

}  // namespace wb::planner
