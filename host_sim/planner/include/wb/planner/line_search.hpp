// line_search.hpp - 1-D tools of the posture search: Brent's minimiser and boundary bisection.
#pragma once

#include <functional>

namespace wb::planner {

struct LineMinimum {
    double x = 0, f = 0;
    int iterations = 0;
    int evaluations = 0;
};

// Brent's method (golden section + parabolic steps) on [a, b]; f may return +inf for
// infeasible points, in which case only golden-section steps are taken around it.
// Stops when the bracket is below tol_abs + tol_rel * |x|, or after max_iterations.
LineMinimum brent_minimize(const std::function<double(double)>& f, double a, double b,
                           double tol_abs, int max_iterations = 100);

// Given ok(good) == true and ok(bad) == false, returns a point on the good side within tol of
// the switch between them (bisection on the predicate; needs no continuity of anything).
double bisect_boundary(const std::function<bool(double)>& ok, double good, double bad,
                       double tol, int* evaluations);

}  // namespace wb::planner
