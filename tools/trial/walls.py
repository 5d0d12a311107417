"""The walls of a trial, from its WB_CONFIG (trial_config_t), as the simulation places them
(host_sim/sim/README.md "Walls"; wb::sim::wall_plane is the one C++ definition, this the one
Python one).

A wall is a plane. Its horizontal unit normal from the robot toward the wall is
n_h = (cos yaw, sin yaw, 0) (yaw about +z from +x; positive toward +y, the robot's left); O is the
midpoint of the two shoulder pitch axes at the initial posture (the first WB_STATE's r_shoulder
and l_shoulder points). The wall is the set of points p with

    n_h . (p - O) = distance + incline (p_z - O_z),

i.e. n . p = d with the unit normal n = (incline z - n_h) / sqrt(1 + incline^2) pointing back
toward the robot and d = n . (O + distance n_h). Wall 0 is the primary (wall_distance,
wall_incline, wall_friction, wall_yaw), walls 1.. the extra_walls rows (distance, yaw, incline,
friction).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass
class WallPlane:
    index: int          # 0 the primary, k the (k-1)-th extra wall
    distance: float     # [m] from O along n_h at O's height
    yaw: float          # [rad]
    incline: float      # mu
    friction: float
    origin: np.ndarray  # O, world [m]
    present: bool = True

    @property
    def name(self) -> str:
        return "wall" if self.index == 0 else f"extra_walls[{self.index - 1}]"

    @property
    def n_h(self) -> np.ndarray:
        """Horizontal unit normal from the robot toward the wall."""
        return np.array([math.cos(self.yaw), math.sin(self.yaw), 0.0])

    @property
    def normal(self) -> np.ndarray:
        """Unit normal of the plane, toward the robot (the direction the wall pushes)."""
        return (np.array([0.0, 0.0, self.incline]) - self.n_h) / math.hypot(1.0, self.incline)

    @property
    def offset(self) -> float:
        """d of the plane n . p = d."""
        return float(self.normal @ (self.origin + self.distance * self.n_h))

    def along(self) -> np.ndarray:
        """Horizontal unit vector in the wall, z x n_h (to the left of n_h)."""
        return np.array([-math.sin(self.yaw), math.cos(self.yaw), 0.0])

    def up(self) -> np.ndarray:
        """t1 of the friction pyramid: world z projected on the plane, unit (up the wall)."""
        n = self.normal
        t = np.array([0.0, 0.0, 1.0]) - n[2] * n
        return t / np.linalg.norm(t)

    def point_at(self, z: float) -> np.ndarray:
        """The wall's point at height z straight ahead of O along n_h."""
        o = self.origin
        return o + (self.distance + self.incline * (z - o[2])) * self.n_h + \
            np.array([0.0, 0.0, z - o[2]])

    def as_dict(self) -> dict:
        """The figures' view: the config values and the plane n . p = d in the world."""
        return {"index": self.index, "name": self.name, "distance": self.distance,
                "yaw": self.yaw, "incline": self.incline, "friction": self.friction,
                "present": self.present, "n": [float(v) for v in self.normal],
                "d": self.offset}


class OldConfigMessage(ValueError):
    """A trial_config_t without the wall fields (cannot happen through logread, which refuses
    such logs; a hand-made message object may lack them)."""


def wall_planes(config_msg, origin, primary_present: bool = True) -> list[WallPlane]:
    """Every wall of WB_CONFIG in the simulation's order, the primary first (included with
    present=False when the trial has none: its index stays 0)."""
    if not hasattr(config_msg, "wall_yaw") or not hasattr(config_msg, "extra_walls"):
        raise OldConfigMessage("WB_CONFIG has no wall_yaw / extra_walls: a trial_config_t from "
                               "before the walls change")
    o = np.asarray(origin, float)
    out = [WallPlane(0, float(config_msg.wall_distance), float(config_msg.wall_yaw),
                     float(config_msg.wall_incline), float(config_msg.wall_friction), o,
                     primary_present)]
    n = int(config_msg.num_extra_walls)
    for k, row in enumerate(list(config_msg.extra_walls)[:n]):
        d, yaw, mu, f = (float(v) for v in row)
        out.append(WallPlane(k + 1, d, yaw, mu, f, o, True))
    return out
