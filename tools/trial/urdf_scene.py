"""The 3-D scene of a trial for the viewers (tools/trial/export_mcap.py, export_rerun.py): the
robot from the URDF and WB_STATE, its drawn shapes, the wall, the floor, the contact forces, the
planned hand targets and the stiffness ellipses. Viewer-independent: plain numpy.

Kinematics: the URDF is read with yourdfpy (joint tree, origins, axes, types); each joint's
transform is the URDF's definition, its origin times the rotation of its angle about its axis
(what yourdfpy's `URDF._forward_kinematics_joint` computes, for all states at once with scipy;
tests/trial/test_export_mcap.py holds the two equal); a state's base pose is WB_STATE's pelvis
pose (`pelvis_pos`, `imu_quat`: the Waist link, which the URDF's root `base_link` carries at
identity). Rigid held joints are in WB_STATE at their posture (host_sim/sim/README.md), so every
joint angle comes from the message.

Shapes: COMAN's STL meshes are not shipped, so the links are drawn as the simulation's own
collision shapes (host_sim/sim/src/robot_shapes.cpp: feet and trunk boxes, arm capsules, hand
spheres; the wrist offset read from the URDF as the simulation reads it), plus thin leg cylinders
that are drawn only (the simulation gives the legs no shape: they meet the floor only after a
fall). A capsule is a cylinder with a sphere at each end (no viewer here has capsules).

Frames: world x forward (toward the wall), y left, z up, as WB_STATE.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .walls import WallPlane, wall_planes

ROOT = Path(__file__).resolve().parents[2]
MODEL_DIR = ROOT / "host_sim" / "models" / "coman"
URDF_PATH = MODEL_DIR / "coman_2013-11-07_63aa576.urdf"
LICENSE_PATH = MODEL_DIR / "LICENSE_iit-coman-ros-pkg.txt"
WORLD = "world"

# Drawing scales, stated in every viewer's metadata and in tools/trial/README.md "Viewers".
FORCE_SCALE_M_PER_N = 0.002       # a contact-force arrow is 2 mm long per newton
# The stiffness ellipses share one scale per trial, as in Fig. 4 (tools/trial/ellipses.py): the
# largest eigenvalue of any plan's K_Cd or K_C is drawn ELLIPSE_LONGEST_M long (a fixed scale
# drew a near-straight arm's K_C metres long); the scale is in each viewer's metadata.
ELLIPSE_LONGEST_M = 0.15
FORCE_MIN_N = 0.5                 # smaller contact forces are not drawn (no contact)

# RGBA 0..1. Distinct hues so that a screenshot can tell the robot from the scene
# (tests/trial/test_browser.py looks for the trunk's orange).
COLORS = {"trunk": (0.95, 0.45, 0.05, 1.0), "arm": (0.15, 0.45, 0.90, 1.0),
          "hand": (0.90, 0.10, 0.10, 1.0), "foot": (0.10, 0.65, 0.25, 1.0),
          "leg": (0.55, 0.55, 0.60, 1.0), "wall": (0.75, 0.75, 0.72, 0.55),
          "floor": (0.35, 0.35, 0.38, 1.0), "force": (1.0, 0.85, 0.0, 1.0),
          "target": (0.95, 0.2, 0.85, 0.6), "k_cd": (0.12, 0.47, 0.71, 1.0),
          "k_c": (0.17, 0.63, 0.17, 1.0)}

ARMS = {0: "right", 1: "left"}
SHOULDER_JOINT = {0: "RShSag", 1: "LShSag"}  # the planner's shoulder frame (host_sim/planner)
WRIST_LINK = {0: "r_wrist", 1: "l_wrist"}
TORSO_LINK = "DWYTorso"  # its axes are the planner's shoulder-frame axes (metrics.reach)
HAND_RADIUS_M = 0.03     # robot_shapes.cpp; WB_PLAN's hand_radius says the same


@dataclass
class Shape:
    """A drawn primitive on a link frame: box (size), sphere (radius) or cylinder (radius,
    length, along the link's z axis), centred at `center` in the link frame."""
    name: str
    link: str
    kind: str
    center: tuple
    part: str
    size: tuple = ()
    radius: float = 0.0
    length: float = 0.0
    collision: bool = True  # False: drawn only (the legs)


class Robot:
    """COMAN's URDF, read with yourdfpy: the joint tree in parent-first order and each joint's
    transform at an angle."""

    def __init__(self, path: Path = URDF_PATH):
        import yourdfpy

        self.path = Path(path)
        self.urdf = yourdfpy.URDF.load(str(self.path), **_no_meshes())
        self.base = self.urdf._determine_base_link()
        children: dict[str, list] = {}
        for j in self.urdf.robot.joints:
            children.setdefault(j.parent, []).append(j)
        self.joints = []  # parent before child, so poses compose in one pass
        todo = [self.base]
        while todo:
            link = todo.pop(0)
            for j in children.get(link, []):
                self.joints.append(j)
                todo.append(j.child)
        self.links = [self.base] + [j.child for j in self.joints]
        self.joint = {j.name: j for j in self.joints}

    def batch_local(self, q: dict[str, np.ndarray], n: int) -> dict[str, np.ndarray]:
        """Per joint the (n, 4, 4) child-in-parent poses for n states at once (the exporters'
        path; `joint_transform` is the one-state form): the joint's URDF origin times the
        rotation of q about its URDF axis (revolute joints; fixed ones at their origin), the
        definition `_forward_kinematics_joint` implements, vectorized with scipy."""
        from scipy.spatial.transform import Rotation

        out = {}
        for j in self.joints:
            origin = np.eye(4) if j.origin is None else np.asarray(j.origin, float)
            if j.type == "fixed":
                out[j.name] = np.broadcast_to(origin, (n, 4, 4))
                continue
            if j.type not in ("revolute", "continuous"):
                raise ValueError(f"URDF joint {j.name}: type {j.type} is not drawn")
            if j.name not in q:
                raise KeyError(f"WB_STATE has no angle for the URDF joint {j.name}")
            axis = np.asarray(j.axis, float) / np.linalg.norm(j.axis)
            m = np.tile(np.eye(4), (n, 1, 1))
            m[:, :3, :3] = Rotation.from_rotvec(np.outer(q[j.name], axis)).as_matrix()
            out[j.name] = origin @ m
        return out

    def batch_poses(self, base: np.ndarray, local: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """World poses (n, 4, 4) of every link from the base poses and batch_local's output."""
        poses = {self.base: base}
        for j in self.joints:
            poses[j.child] = poses[j.parent] @ local[j.name]
        return poses

    def origin(self, joint: str) -> np.ndarray:
        """Translation of a joint's origin in its parent link."""
        return np.array(self.joint[joint].origin[:3, 3], float)

    def shapes(self) -> list[Shape]:
        """The drawn primitives (robot_shapes.cpp's numbers; see the module docstring)."""
        sole, toe, heel, thick = 0.09, 0.13, -0.07, 0.02
        out = [Shape(f"{s}foot", f"{s}Foot", "box", (0.5 * (toe + heel), 0.0, -sole + 0.5 * thick),
                     "foot", size=(toe - heel, 0.10, thick)) for s in ("R", "L")]
        out.append(Shape("pelvis", "Waist", "box", (-0.01, 0.0, 0.05), "trunk",
                         size=(0.12, 0.18, 0.10)))
        out.append(Shape("chest", "DWYTorso", "box", (-0.015, 0.0, 0.09), "trunk",
                         size=(0.14, 0.20, 0.22)))
        for s, wrist in (("R", "r_wrist_joint"), ("L", "l_wrist_joint")):
            out += capsule(f"{s}upper_arm", f"{s}Shy", (0.0075, 0.0, -0.0676), 0.035,
                           0.135 - 2 * 0.035, "arm")
            w = self.origin(wrist)  # the wrist frame in the forearm link, from the URDF
            out += capsule(f"{s}forearm", f"{s}Elb", tuple(0.5 * w), 0.03,
                           float(np.linalg.norm(w)) - 2 * 0.03 - 0.03, "arm")
            out.append(Shape(f"{s}hand", f"{s}Elb", "sphere", tuple(w), "hand",
                             radius=HAND_RADIUS_M))
            # the legs, drawn only: thigh from the hip roll frame to the knee, shank to the ankle
            thigh = self.origin(f"{s}HipYaw") + self.origin(f"{s}KneeSag")
            out.append(Shape(f"{s}thigh", f"{s}ThighUpLeg", "cylinder", tuple(0.5 * thigh), "leg",
                             radius=0.025, length=float(np.linalg.norm(thigh)), collision=False))
            shank = self.origin(f"{s}AnkLat")
            out.append(Shape(f"{s}shank", f"{s}LowLeg", "cylinder", tuple(0.5 * shank), "leg",
                             radius=0.022, length=float(np.linalg.norm(shank)), collision=False))
        return out

    def primitive_urdf(self) -> str:
        """The URDF with the drawn shapes as each link's visuals and the simulation's collision
        shapes as its collisions (for a viewer's URDF layer: the original's meshes are not
        shipped); kinematics and inertias unchanged."""
        import copy

        import yourdfpy

        robot = copy.deepcopy(self.urdf.robot)
        by_link: dict[str, list[Shape]] = {}
        for s in self.shapes():
            by_link.setdefault(s.link, []).append(s)
        for link in robot.links:
            link.visuals, link.collisions = [], []
            for s in by_link.get(link.name, []):
                origin = np.eye(4)
                origin[:3, 3] = s.center
                geo = (yourdfpy.Geometry(box=yourdfpy.Box(size=np.array(s.size))) if s.kind == "box"
                       else yourdfpy.Geometry(sphere=yourdfpy.Sphere(radius=s.radius))
                       if s.kind == "sphere"
                       else yourdfpy.Geometry(cylinder=yourdfpy.Cylinder(radius=s.radius,
                                                                         length=s.length)))
                if s.collision:  # the simulation's shapes are also the URDF's collision
                    link.collisions.append(yourdfpy.Collision(name=s.name, origin=origin,
                                                              geometry=geo))
                link.visuals.append(yourdfpy.Visual(
                    name=s.name, origin=origin, geometry=geo,
                    material=yourdfpy.Material(name=s.part,
                                               color=yourdfpy.Color(rgba=np.array(COLORS[s.part])))))
        out = yourdfpy.URDF(robot=robot, **_no_meshes()).write_xml_string()
        return out.decode() if isinstance(out, bytes) else out  # lxml gives bytes


def _no_meshes() -> dict:
    """yourdfpy options: no meshes (not shipped; their package:// names are not even resolved)
    and no trimesh scene graph: only the kinematic tree is used."""
    import yourdfpy

    return {"load_meshes": False, "build_scene_graph": False,
            "build_collision_scene_graph": False, "filename_handler": yourdfpy.filename_handler_null}


def capsule(name: str, link: str, center: tuple, radius: float, length: float,
            part: str) -> list[Shape]:
    """An ODE capsule (along the link's z, `length` between the cap centres) as a cylinder and
    two spheres."""
    c = np.array(center, float)
    half = np.array([0.0, 0.0, 0.5 * length])
    return [Shape(name, link, "cylinder", tuple(c), part, radius=radius, length=length),
            Shape(name + "_cap0", link, "sphere", tuple(c - half), part, radius=radius),
            Shape(name + "_cap1", link, "sphere", tuple(c + half), part, radius=radius)]


def rotation(q_wxyz) -> np.ndarray:
    """3x3 rotation of a unit quaternion (w, x, y, z): WB_STATE's convention."""
    w, x, y, z = (float(v) for v in q_wxyz)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def pose(rot: np.ndarray, pos) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = rot
    t[:3, 3] = pos
    return t


def quaternions_xyzw(t: np.ndarray) -> np.ndarray:
    """(n, 4) quaternions (x, y, z, w: the viewers' order) of (n, 4, 4) or (n, 3, 3) poses."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(np.asarray(t)[..., :3, :3]).as_quat()


def base_poses(states) -> np.ndarray:
    """(n, 4, 4) world poses of the URDF root for a list of WB_STATE messages."""
    from scipy.spatial.transform import Rotation

    q = np.array([s.imu_quat for s in states], float)  # w x y z
    out = np.tile(np.eye(4), (len(states), 1, 1))
    out[:, :3, :3] = Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_matrix()
    out[:, :3, 3] = np.array([s.pelvis_pos for s in states], float)
    return out


def arrow_quaternion_xyzw(d) -> tuple[float, float, float, float]:
    """The rotation taking +x onto the direction d (an arrow's orientation)."""
    d = np.asarray(d, float)
    n = np.linalg.norm(d)
    if n == 0:
        return 0.0, 0.0, 0.0, 1.0
    d = d / n
    x = np.array([1.0, 0.0, 0.0])
    c = float(x @ d)
    if c < -1 + 1e-12:  # opposite: half a turn about z
        return 0.0, 0.0, 1.0, 0.0
    axis = np.cross(x, d)
    w = 1.0 + c
    q = np.array([axis[0], axis[1], axis[2], w])
    q /= np.linalg.norm(q)
    return tuple(float(v) for v in q)


@dataclass
class Force:
    name: str          # right_hand, left_hand, right_foot, left_foot, trunk
    point: np.ndarray  # where it is drawn (world)
    force: np.ndarray  # [N] on the robot (world)


def contact_forces(state, kin: Kinematics, i: int) -> list[Force]:
    """The contact forces of a WB_STATE message (state i of kin) that are large enough to draw:
    each hand at its wrist frame (the hand sphere's centre), each foot at its sole frame, the
    trunk's wall force at the chest box's centre."""
    poses = {link: kin.poses[link][i] for link in ("r_sole", "l_sole", TORSO_LINK)}
    out = []
    for arm, name in ARMS.items():
        out.append(Force(f"{name}_hand", np.array(state.hand_pos[arm], float),
                         np.array(state.hand_force[arm], float)))
    for k, (name, sole) in enumerate((("right", "r_sole"), ("left", "l_sole"))):
        out.append(Force(f"{name}_foot", poses[sole][:3, 3].copy(),
                         np.array(state.foot_force[k], float)))
    chest = poses[TORSO_LINK] @ np.array([-0.015, 0.0, 0.09, 1.0])
    out.append(Force("trunk", chest[:3], np.array(state.trunk_wall_force, float)))
    return [f for f in out if np.linalg.norm(f.force) >= FORCE_MIN_N]


@dataclass
class Wall:
    """A wall's slab as the simulation places the plane (tools/trial/walls.py, the one Python
    definition; host_sim/sim/README.md "Walls"): n_h . (p - O) = distance + incline (p_z - O_z),
    n_h = (cos yaw, sin yaw, 0), O = shoulder0 (the shoulder midpoint of the first state);
    normal (incline z - n_h) / sqrt(1 + incline^2) toward the robot. For yaw 0:
    x = x_sh0 + L + mu (z - z_sh0), normal (-1, 0, mu) / sqrt(1 + mu^2)."""
    distance: float
    incline: float
    friction: float
    shoulder0: np.ndarray
    present: bool = True
    height: float = 1.6
    width: float = 1.6
    thickness: float = 0.02
    yaw: float = 0.0
    index: int = 0       # 0 the primary wall, k the (k-1)-th extra wall

    @property
    def plane(self) -> WallPlane:
        return WallPlane(self.index, self.distance, self.yaw, self.incline, self.friction,
                         np.asarray(self.shoulder0, float), self.present)

    @property
    def name(self) -> str:
        return self.plane.name

    def x_at(self, z: float) -> float:
        """World x of the wall straight ahead of O at height z (the yaw-0 wall's line)."""
        return float(self.plane.point_at(z)[0])

    @property
    def normal(self) -> np.ndarray:
        return self.plane.normal

    def box(self) -> tuple[np.ndarray, tuple, tuple]:
        """(centre, quaternion xyzw, size) of a slab whose face toward the robot is the wall
        plane, from the floor up to `height`, `width` wide along the wall, centred on the line
        through O along n_h."""
        zc = 0.5 * self.height
        face = self.plane.point_at(zc)
        centre = face - self.normal * 0.5 * self.thickness
        # The slab's x across the wall (along -normal), y along it, z up it: a rotation about y
        # by atan(incline) (the top away from the robot for incline > 0), then about z by yaw.
        a = math.atan(self.incline)
        sy, cy = math.sin(0.5 * a), math.cos(0.5 * a)
        sz, cz = math.sin(0.5 * self.yaw), math.cos(0.5 * self.yaw)
        q = (-sz * sy, cz * sy, cy * sz, cz * cy)  # q_z(yaw) * q_y(a)
        return centre, q, (self.thickness, self.width, self.height / math.cos(a))

    def metadata(self) -> dict[str, str]:
        o = np.asarray(self.shoulder0, float)
        return {"name": self.name, "distance_m": repr(self.distance),
                "incline_mu": repr(self.incline), "yaw_rad": repr(self.yaw),
                "friction": repr(self.friction),
                "definition": "n_h . (p - O) = distance + incline (p_z - O_z), n_h = (cos yaw, "
                              "sin yaw, 0), O the shoulder midpoint of the first state "
                              f"({o[0]:.4f}, {o[1]:.4f}, {o[2]:.4f})"}


def _shoulder0(first_state) -> np.ndarray | None:
    names = list(first_state.point_names)
    if "r_shoulder" not in names or "l_shoulder" not in names:
        return None
    return 0.5 * (np.array(first_state.points[names.index("r_shoulder")], float)
                  + np.array(first_state.points[names.index("l_shoulder")], float))


def walls_of(config_msg, first_state, present: bool = True) -> list[Wall]:
    """Every wall from WB_CONFIG (the primary, then the extra walls) and the first WB_STATE's
    shoulder points; the primary with present=False when the trial has none; [] when either
    message is missing."""
    if config_msg is None or first_state is None:
        return []
    sh = _shoulder0(first_state)
    if sh is None:
        return []
    return [Wall(w.distance, w.incline, w.friction, sh, w.present, yaw=w.yaw, index=w.index)
            for w in wall_planes(config_msg, sh, present)]


def wall_of(config_msg, first_state, present: bool = True) -> Wall | None:
    """The primary wall (walls_of's first); None when a message is missing."""
    w = walls_of(config_msg, first_state, present)
    return w[0] if w else None


def wall_present(config_text: str) -> bool:
    """Whether the trial has a wall: the config's wall.present (True when it cannot be told)."""
    from .series import parse_config

    cfg, _, _ = parse_config(config_text)
    return bool(cfg["wall"]["present"]) if cfg else True


@dataclass
class ArmFrame:
    """Where the planner's shoulder frame of one arm sits in the torso link: origin at the
    shoulder pitch joint, x and z the torso's (metrics.reach maps WB_PLAN's hand the same way)."""
    origin: np.ndarray   # in the torso link
    y: float = 0.0       # the torso-frame y at which the arm's points are drawn (its wrist's)

    def point(self, xz) -> np.ndarray:
        return np.array([self.origin[0] + float(xz[0]), self.y, self.origin[2] + float(xz[1])])


def arm_frames(robot: Robot) -> dict[int, ArmFrame]:
    return {arm: ArmFrame(robot.origin(j), float(robot.origin(j)[1]))
            for arm, j in SHOULDER_JOINT.items()}


@dataclass
class Kinematics:
    """The robot of every WB_STATE of a trial at once: per link its world poses, per joint its
    child-in-parent poses and their quaternions (x, y, z, w), each (n, ...)."""
    robot: Robot
    base: np.ndarray                 # (n, 4, 4) world pose of the URDF root
    local: dict[str, np.ndarray]     # joint name -> (n, 4, 4)
    poses: dict[str, np.ndarray]     # link name -> (n, 4, 4)
    base_quat: np.ndarray            # (n, 4)
    local_quat: dict[str, np.ndarray]
    wrist_y: dict[int, np.ndarray]   # arm -> (n,) the wrist's y in the torso frame: where
                                     # that arm's shoulder-plane points are drawn


def kinematics(robot: Robot, states) -> Kinematics:
    """Kinematics of a list of WB_STATE messages (joint angles by name, so a state's joint
    order does not matter; a URDF joint missing from a state raises KeyError naming it)."""
    n = len(states)
    movable = [j.name for j in robot.joints if j.type != "fixed"]
    q = {name: np.empty(n) for name in movable}
    for i, st in enumerate(states):
        by_name = dict(zip(st.joint_names, st.q))
        for name in movable:
            if name not in by_name:
                raise KeyError(f"WB_STATE seq {st.seq} has no angle for the URDF joint {name}")
            q[name][i] = by_name[name]
    base = base_poses(states)
    local = robot.batch_local(q, n)
    poses = robot.batch_poses(base, local)
    inv_torso = np.linalg.inv(poses[TORSO_LINK])
    wrist_y = {arm: (inv_torso @ poses[WRIST_LINK[arm]])[:, 1, 3] for arm in ARMS}
    return Kinematics(robot, base, local, poses, quaternions_xyzw(base),
                      {j: quaternions_xyzw(t) for j, t in local.items()}, wrist_y)


@dataclass
class Ellipses:
    """K_Cd (desired) and K_C (obtained, times alpha) at one hand, in the torso frame."""
    k_cd: np.ndarray | None
    k_c: np.ndarray | None
    centre_xz: tuple
    alpha: float
    lines: dict = field(default_factory=dict)  # name -> (n, 3) torso-frame points


def stiffness_scale(plans) -> float:
    """[m per N/m] ELLIPSE_LONGEST_M over the largest eigenvalue of the plans' K_Cd and K_C."""
    from .ellipses import usable

    lam = [float(np.linalg.eigvalsh(k).max()) for p in plans for k in (usable(p.k_cd), usable(p.k_c))
           if k is not None]
    lam = [v for v in lam if v > 0]
    return ELLIPSE_LONGEST_M / max(lam) if lam else 1e-5


def stiffness_ellipses(plan, alpha_msg, frame: ArmFrame, scale: float, n: int = 48) -> Ellipses:
    """The ellipses of one arm: K_Cd and K_C of its plan in force (WB_PLAN), K_C scaled by the
    arm's alpha (WB_ALPHA: eq. 24 scales both joints' series stiffness by alpha, so the hand's
    stiffness at the planned posture is alpha K_C), centred at the hand the planner computes
    from the telemetry (WB_ALPHA.hand, shoulder frame). Semi-axes: `scale` times each eigenvalue
    (stiffness_scale), along its eigenvector (Fig. 4's convention, tools/trial/ellipses.py)."""
    from .ellipses import ellipse_points, usable

    k_cd, k_c = usable(plan.k_cd), usable(plan.k_c)
    alpha = float(alpha_msg.alpha) if alpha_msg is not None else 1.0
    centre = tuple(alpha_msg.hand) if alpha_msg is not None else tuple(plan.hand)
    e = Ellipses(k_cd, None if k_c is None else alpha * k_c, centre, alpha)
    for name, k in (("k_cd", e.k_cd), ("k_c", e.k_c)):
        if k is None or not np.all(np.linalg.eigvalsh(k) > 0):
            continue
        xz = ellipse_points(k, centre, scale, n)
        e.lines[name] = np.array([frame.point(p) for p in xz])
    return e
