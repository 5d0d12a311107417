"""Eq. 20-23 over the plane of hand displacements: the map of the paper's Fig. 7.

The planner computes alpha for the one displacement dp it measures (host_sim/planner alpha.cpp);
Fig. 7 draws it for every dp, from the plan's obtained stiffness K_C and the desired K_Cd:

    f_C* = K_C dp, f_Cd = K_Cd dp (eq. 20, 21),
    alpha = |f_Cd| / |f_C*| cos(theta) = (f_Cd . f_C*) / |f_C*|^2 (eq. 22, 23),

bounded to [alpha_min, 1], and 1 where f_C* vanishes (dp = 0: theta undefined; the planner's
rule). Eq. 22 is homogeneous of degree 0 in dp: alpha depends on the direction of the
displacement only, so the map is a fan of rays. Written here in numpy, independently of the C++
(the test compares the two at the trial's own samples).
"""
from __future__ import annotations

import numpy as np


def alpha_field(k_c, k_cd, dx, dz, alpha_min: float, force_epsilon: float = 1e-9):
    """Eq. 22 at displacements (dx, dz) (arrays of one shape, metres): (bounded alpha, eq. 22
    before the bounds). k_c, k_cd: 2x2 [N/m] in the arm's (x, z) frame."""
    k_c = np.asarray(k_c, float).reshape(2, 2)
    k_cd = np.asarray(k_cd, float).reshape(2, 2)
    dx, dz = np.broadcast_arrays(np.asarray(dx, float), np.asarray(dz, float))
    fs = (k_c[0, 0] * dx + k_c[0, 1] * dz, k_c[1, 0] * dx + k_c[1, 1] * dz)   # eq. 20
    fd = (k_cd[0, 0] * dx + k_cd[0, 1] * dz, k_cd[1, 0] * dx + k_cd[1, 1] * dz)
    n2 = fs[0] ** 2 + fs[1] ** 2
    defined = np.sqrt(n2) > force_epsilon
    with np.errstate(invalid="ignore", divide="ignore"):
        raw = np.where(defined, (fd[0] * fs[0] + fd[1] * fs[1]) / np.where(defined, n2, 1.0), 1.0)
    return np.clip(raw, alpha_min, 1.0), raw
