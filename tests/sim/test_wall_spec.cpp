// test_wall_spec.cpp - wb-sim's `--extra-wall SPEC` (wall_spec.hpp): a good spec gives the wall
// it says (yaw converted from degrees, defaults for the optional keys); every bad spec (unknown,
// missing or repeated key, a value that is not a number or out of range, an item without '=')
// is refused with the key or item named.
#include <cmath>
#include <cstdio>
#include <string>

#include "check.hpp"
#include "wb/trial/wall_spec.hpp"

using wb::trial::parse_wall_spec;

namespace {

void good_specs() {
    const wb::sim::WallConfig w = parse_wall_spec("distance=0.35,yaw_deg=90");
    CHECK(w.enabled);
    CHECK(w.distance == 0.35);
    CHECK(w.yaw == M_PI / 2);
    CHECK(w.incline == 0.0);
    CHECK(w.friction == wb::sim::WallConfig{}.friction);
    const wb::sim::WallConfig v =
        parse_wall_spec("friction=0.4,incline=-0.2,yaw_deg=-45,distance=1e-1");
    CHECK(v.distance == 0.1 && v.incline == -0.2 && v.friction == 0.4);
    CHECK_NEAR(v.yaw, -M_PI / 4, 1e-15);
    CHECK(parse_wall_spec("distance=0.3,yaw_deg=0").yaw == 0.0);  // exactly the primary's 0
    CHECK(parse_wall_spec("distance=0.3,yaw_deg=180").yaw == M_PI);
}

// The error message of parse_wall_spec(spec), "" when it parses.
std::string refusal(const std::string& spec) {
    try {
        parse_wall_spec(spec);
    } catch (const wb::trial::WallSpecError& e) {
        std::printf("  %s\n", e.what());
        return e.what();
    }
    return "";
}

bool has(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

void bad_specs_name_the_key() {
    CHECK(has(refusal("distance=0.3,yaw_deg=90,height=2"), "unknown key 'height'"));
    CHECK(has(refusal("yaw_deg=90"), "missing key 'distance'"));
    CHECK(has(refusal("distance=0.3"), "missing key 'yaw_deg'"));
    CHECK(has(refusal("distance=0.3,distance=0.4,yaw_deg=0"), "key 'distance' given twice"));
    CHECK(has(refusal("distance=abc,yaw_deg=0"), "distance: 'abc' is not a number"));
    CHECK(has(refusal("distance=0.3,yaw_deg=0x10"), "yaw_deg: '0x10' is not a number"));
    CHECK(has(refusal("distance=0.3,yaw_deg=0,friction="), "friction: "));
    CHECK(has(refusal("distance=0,yaw_deg=0"), "distance: 0 is out of range"));
    CHECK(has(refusal("distance=-0.2,yaw_deg=0"), "distance: -0.2 is out of range"));
    CHECK(has(refusal("distance=0.3,yaw_deg=181"), "yaw_deg: 181 is out of range"));
    CHECK(has(refusal("distance=0.3,yaw_deg=0,incline=1.5"), "incline: 1.5 is out of range"));
    CHECK(has(refusal("distance=0.3,yaw_deg=0,friction=-1"), "friction: -1 is out of range"));
    CHECK(has(refusal("distance=0.3,yaw_deg=0,friction=1e999"), "friction: "));
    CHECK(has(refusal("distance=0.3,yaw_deg"), "item 'yaw_deg' is not key=value"));
    CHECK(has(refusal(""), "missing key 'distance'"));
    // Every message starts with the option and the spec as given.
    CHECK(has(refusal("distance=0.3,yaw_deg=0,mu=1"), "--extra-wall 'distance=0.3,yaw_deg=0,mu=1': "));
}

}  // namespace

int main() {
    RUN(good_specs);
    RUN(bad_specs_name_the_key);
    return check::summary("sim_wall_spec");
}
