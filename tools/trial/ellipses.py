"""Fig. 4 drawing: desired (blue) and obtained (green) Cartesian stiffness ellipses at the hand,
with the arm and the wall, in the arm's shoulder frame (x forward, z up) [m].

Shared by tools/plot_ellipses.py (one planner-solve result) and the trial analysis (the WB_PLAN
messages of a trial), so the two figures use one convention: axes along the eigenvectors of the
stiffness matrix, semi-axes proportional to the eigenvalues (the paper's: the major axis is the
stiffest direction), both ellipses at the same scale so their sizes compare.
"""
from __future__ import annotations

import numpy as np


def ellipse_points(k: np.ndarray, center, scale: float, n: int = 200) -> np.ndarray:
    """Points of the ellipse with axes along K's eigenvectors, semi-axes scale * eigenvalue."""
    w, v = np.linalg.eigh(k)
    a = np.linspace(0, 2 * np.pi, n)
    local = np.stack([scale * w[0] * np.cos(a), scale * w[1] * np.sin(a)])
    return (v @ local).T + np.asarray(center)


def usable(k) -> np.ndarray | None:
    """K as a 2x2 array, or None when it is missing or not finite (an infeasible plan)."""
    if k is None:
        return None
    a = np.array(k, dtype=float).reshape(2, 2)
    return a if np.all(np.isfinite(a)) else None


def draw_stiffness(ax, k_cd, k_c, hand, elbow, rho: float, mu: float,
                   longest: float = 0.12) -> None:
    """Draws wall, arm and both ellipses on ax; the largest semi-axis is `longest` metres."""
    k_cd, k_c = usable(k_cd), usable(k_c)
    hand, elbow = np.asarray(hand, float), np.asarray(elbow, float)
    lams = [np.linalg.eigvalsh(k).max() for k in (k_cd, k_c) if k is not None]
    scale = longest / max(lams) if lams and max(lams) > 0 else 0.0
    z = np.linspace(-0.45, 0.45, 2)
    ax.plot(mu * z + rho, z, color="0.4", lw=3, label="wall")
    if np.all(np.isfinite(hand)) and np.all(np.isfinite(elbow)):
        ax.plot([0, elbow[0], hand[0]], [0, elbow[1], hand[1]], "-o", color="k", lw=3, ms=7,
                label="arm")
        if k_cd is not None:
            d = ellipse_points(k_cd, hand, scale)
            ax.plot(d[:, 0], d[:, 1], color="tab:blue", lw=2, label="desired $K_{Cd}$")
        if k_c is not None:
            o = ellipse_points(k_c, hand, scale)
            ax.plot(o[:, 0], o[:, 1], color="tab:green", lw=2, label="obtained $K_C$")
    ax.set_aspect("equal")
    ax.set_xlim(-0.25, 0.6)
    ax.set_ylim(-0.45, 0.4)
    ax.grid(True, alpha=0.3)
    ax.set_xlabel("x [m] (forward)")
    ax.set_ylabel("z [m] (up)")
    ax.legend(loc="lower left", fontsize=8)
