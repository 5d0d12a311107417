// wall_spec.cpp - `--extra-wall SPEC` -> WallConfig (wall_spec.hpp).
#include "wb/trial/wall_spec.hpp"

#include <cmath>
#include <map>
#include <sstream>

#include "wb/trial/cli.hpp"

namespace wb::trial {

double yaw_from_degrees(double deg) { return deg * (M_PI / 180.0); }

namespace {

struct Key {
    double lo, hi;
    bool lo_open, required;
    const char* unit;
};

// Ranges as wb::sim::check_walls checks them (which the simulator applies again).
const std::map<std::string, Key>& keys() {
    static const std::map<std::string, Key> k = {
        {"distance", {0.0, 10.0, true, true, " [m]"}},
        {"yaw_deg", {-180.0, 180.0, false, true, " [deg]"}},
        {"incline", {-1.0, 1.0, false, false, ""}},
        {"friction", {0.0, 2.0, false, false, ""}},
    };
    return k;
}

}  // namespace

wb::sim::WallConfig parse_wall_spec(const std::string& spec) {
    const std::string where = "--extra-wall '" + spec + "': ";
    std::map<std::string, double> got;
    std::stringstream ss(spec);
    for (std::string item; std::getline(ss, item, ',');) {
        const size_t eq = item.find('=');
        if (eq == std::string::npos)
            throw WallSpecError(where + "item '" + item + "' is not key=value");
        const std::string key = item.substr(0, eq), text = item.substr(eq + 1);
        const auto k = keys().find(key);
        if (k == keys().end())
            throw WallSpecError(where + "unknown key '" + key +
                                "' (keys: distance, yaw_deg, incline, friction)");
        if (got.count(key)) throw WallSpecError(where + "key '" + key + "' given twice");
        double v = 0;
        std::string why;
        if (!parse_json_number(text, &v, &why)) throw WallSpecError(where + key + ": " + why);
        const Key& r = k->second;
        if (!((r.lo_open ? v > r.lo : v >= r.lo) && v <= r.hi))
            throw WallSpecError(where + key + ": " + number_text(v) +
                                " is out of range; expected a number in " +
                                (r.lo_open ? "(" : "[") + number_text(r.lo) + ", " +
                                number_text(r.hi) + "]" + r.unit);
        got[key] = v;
    }
    for (const auto& [key, r] : keys())
        if (r.required && !got.count(key)) throw WallSpecError(where + "missing key '" + key + "'");
    wb::sim::WallConfig w;
    w.distance = got.at("distance");
    w.yaw = yaw_from_degrees(got.at("yaw_deg"));
    if (got.count("incline")) w.incline = got.at("incline");
    if (got.count("friction")) w.friction = got.at("friction");
    return w;
}

}  // namespace wb::trial
