// test_sim_freefall.cpp - the integrator: a dropped free body follows z0 - g t^2 / 2, in the
// simulator's own world settings (dWorldStep, 1 ms, double precision).
#include <ode/ode.h>

#include "check.hpp"

namespace {

void free_body() {
    dInitODE2(0);
    CHECK(dCheckConfiguration("ODE_double_precision") == 1);
    dWorldID w = dWorldCreate();
    const double g = 9.81, h = 0.001, z0 = 10.0;
    dWorldSetGravity(w, 0, 0, -g);
    dBodyID b = dBodyCreate(w);
    dMass m;
    dMassSetSphereTotal(&m, 1.0, 0.1);
    dBodySetMass(b, &m);
    dBodySetPosition(b, 0, 0, z0);
    for (int i = 1; i <= 1000; ++i) {
        dWorldStep(w, h);
        const double t = i * h, want = g * t * t / 2;
        const double fall = z0 - dBodyGetPosition(b)[2];
        if (i % 100 == 0) CHECK_NEAR(fall, want, 0.01 * want);  // 1 %
    }
    dWorldDestroy(w);
}

}  // namespace

int main() {
    RUN(free_body);
    return check::summary("sim_freefall");
}
