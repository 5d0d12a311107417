// robot_shapes.hpp - the primitive collision shapes that replace COMAN's meshes.
//
// Dimensions (link frames of the 2013 URDF, all axes parallel at q = 0, x forward, z up):
//   feet     box 0.20 x 0.10 x 0.02 on R/LFoot: toe +0.13, heel -0.07 from the ankle axis,
//            sole 0.09 m below it (models/coman/README.md "foot box", the l_sole frame)
//   pelvis   box 0.12 x 0.18 x 0.10 on Waist, hip axes to the waist joint (design)
//   chest    box 0.14 x 0.20 x 0.22 on DWYTorso, up to the shoulder axes (design)
//   upper    capsule r 0.035 on R/LShy, shoulder to elbow (0.135 m below the yaw frame)
//   forearm  capsule r 0.03 on R/LElb, elbow to wrist
//   hands    sphere r 0.03 centred on the r_wrist/l_wrist frame, 0.22 m below the elbow
// The legs carry no shapes: they can only meet the floor after a fall has been declared.
#pragma once

#include "wb/sim/contact.hpp"
#include "wb/sim/ode_robot.hpp"

namespace wb::sim {

void add_coman_shapes(ContactModel& contacts, const OdeRobot& robot);

}  // namespace wb::sim
