// robot_shapes.cpp - see robot_shapes.hpp for the dimensions and their sources.
#include "wb/sim/robot_shapes.hpp"

#include <stdexcept>

namespace wb::sim {

void add_coman_shapes(ContactModel& c, const OdeRobot& robot) {
    const RobotModel& m = robot.model();
    auto body = [&](const char* name) {
        const int i = m.body_index(name);
        if (i < 0) throw std::runtime_error(std::string("no body ") + name);
        return i;
    };
    auto com = [&](int i) { return robot.link_in_body(i); };  // link frame in the ODE body

    const double sole = 0.09, toe = 0.13, heel = -0.07, thick = 0.02;
    for (const auto& [name, part] : {std::pair{"RFoot", Part::RightFoot},
                                     std::pair{"LFoot", Part::LeftFoot}}) {
        const int b = body(name);
        c.add_box(name, part, robot.body(b), com(b),
                  {0.5 * (toe + heel), 0, -sole + 0.5 * thick}, {toe - heel, 0.10, thick});
    }
    const int waist = body("Waist");
    c.add_box("pelvis", Part::Trunk, robot.body(waist), com(waist), {-0.01, 0, 0.05},
              {0.12, 0.18, 0.10});
    const int torso = body("DWYTorso");
    c.add_box("chest", Part::Trunk, robot.body(torso), com(torso), {-0.015, 0, 0.09},
              {0.14, 0.20, 0.22});
    for (const char* s : {"R", "L"}) {
        const std::string side(s);
        const Part hand = side == "R" ? Part::RightHand : Part::LeftHand;
        const int up = body((side + "Shy").c_str());
        c.add_capsule(side + "upper_arm", Part::Arm, robot.body(up), com(up),
                      {0.0075, 0, -0.0676}, 0.035, 0.135 - 2 * 0.035);
        const int fore = body((side + "Elb").c_str());
        const Frame& wrist = m.frame(side == "R" ? "r_wrist" : "l_wrist");
        if (wrist.body != fore) throw std::runtime_error("wrist frame not on the elbow link");
        const Eigen::Vector3d w = wrist.pose.translation();
        // Forearm capsule between elbow and wrist, stopping short of the hand sphere.
        c.add_capsule(side + "forearm", Part::Arm, robot.body(fore), com(fore), 0.5 * w, 0.03,
                      w.norm() - 2 * 0.03 - 0.03);
        c.add_sphere(side + "hand", hand, robot.body(fore), com(fore), w, 0.03);
    }
}

}  // namespace wb::sim
