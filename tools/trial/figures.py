"""The figures of a trial, from the log alone (matplotlib, Agg: no display needed).

pitch.png       trunk pitch against time, theta_th, and the events (pushes, trigger, contacts,
                fall), with the stretches where WB_STATE messages are missing shaded
ellipses.png    Fig. 4: desired and obtained stiffness ellipses of each arm's WB_PLAN
hand_stiffness.png  Fig. 6: hand poses (x, z) from WB_ALPHA coloured by the joint stiffness
alpha_map.png   Fig. 7 as the paper draws it: alpha (eq. 22) as a function of dp over the plane
                from the plan's K_C and K_Cd (a ZX map and a side view of the surface), with
                the trial's in-contact samples on it
alpha_dp.png    alpha against |dp| while in contact
filmstrip.png   Fig. 8: stick-figure frames in the x-z plane with floor, wall and time, at the
                trial's events (pushes, trigger, contacts), the hands on the wall marked
filmstrip_top.png  the same frames seen from above (x-y plane), every wall at its yaw cut at
                the shoulders' height: where a push off the wall's normal takes the robot
trial.gif       the stick figure animated (subsampled, a few seconds)

Each function returns None when it wrote the file, else the reason it could not (no data of that
kind in the log), which the report prints in place of the figure.
"""
from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import animation  # noqa: E402

from .alpha_map import alpha_field  # noqa: E402
from .ellipses import draw_stiffness  # noqa: E402
from .metrics import force_spans  # noqa: E402
from .series import Trial  # noqa: E402

ARM_NAMES = {0: "right", 1: "left"}
ARM_COLORS = {0: "tab:red", 1: "tab:blue"}

# Stick-figure chains over robot_state_t.point_names; a chain with an unknown name is cut there.
CHAINS = {
    "right": ["r_sole", "r_ankle", "r_knee", "r_hip", "waist"],
    "left": ["l_sole", "l_ankle", "l_knee", "l_hip", "waist"],
    "trunk": ["waist", "torso"],
    "right arm": ["torso", "r_shoulder", "r_elbow", "r_wrist"],
    "left arm": ["torso", "l_shoulder", "l_elbow", "l_wrist"],
}
CHAIN_STYLE = {"right": ("tab:red", 2.5), "left": ("tab:blue", 2.5), "trunk": ("k", 3.5),
               "right arm": ("tab:red", 2.0), "left arm": ("tab:blue", 2.0)}


def _save(fig, out: Path) -> None:
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)


def event_times(tr: Trial) -> list[tuple[float, str, str]]:
    """(time, label, colour) of the events worth a vertical line, in time order."""
    out = []
    for p in tr.pushes:
        out.append((p.utime / 1e6, f"push {p.index} {'start' if p.started else 'end'}", "0.5"))
    trig = tr.first_event("trigger")
    if trig is not None:
        out.append((trig.utime / 1e6, "trigger", "tab:orange"))
    for arm, name in ARM_NAMES.items():
        c = tr.first_event("contact", arm)
        if c is not None:
            out.append((c.utime / 1e6, f"contact {name}", ARM_COLORS[arm]))
    if tr.fallen.any():
        out.append((float(tr.t[np.argmax(tr.fallen)]), "fall", "k"))
    return sorted(out)


def pitch(tr: Trial, theta_th: float | None, out: Path) -> str | None:
    """Pelvis (IMU) and torso pitch against time, the lean theta of eq. 1 that the trigger
    compares with theta_th (the planner's estimate, WB_PLANNER), and the events."""
    if not len(tr.t):
        return "no WB_STATE message"
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(tr.t, tr.pitch, color="k", lw=1.2, label="pelvis pitch (IMU)")
    ax.plot(tr.t, tr.torso_pitch, color="tab:brown", lw=1.0, label="torso pitch")
    if tr.statuses:
        ts = np.array([s.utime for s in tr.statuses], float) / 1e6
        ax.plot(ts, [s.lean for s in tr.statuses], color="tab:purple", lw=1.2,
                label="lean $\\theta$ = atan(x / h) (eq. 1)")
    if theta_th is not None:
        ax.axhline(theta_th, color="tab:purple", ls="--", lw=1.2,
                   label=f"$\\theta_{{th}}$ = {theta_th:.4f} rad")
    # Pushes as shaded spans, the other events as lines; labels above the axes.
    starts = {p.index: p.utime / 1e6 for p in tr.pushes if p.started}
    for p in tr.pushes:
        if not p.started and p.index in starts:
            ax.axvspan(starts.pop(p.index), p.utime / 1e6, color="0.85", zorder=0)
    for t0 in starts.values():  # a push whose end is not in the log: shade to the end
        ax.axvspan(t0, max(t0, float(tr.t[-1])), color="0.85", zorder=0)
    for t, label, color in event_times(tr):
        ax.axvline(t, color=color, lw=1, ls=":" if label.startswith("push") else "-")
        ax.text(t, 1.01, label, rotation=60, fontsize=7, color=color, ha="left", va="bottom",
                transform=ax.get_xaxis_transform())
    # Where WB_STATE messages are missing (sequence gaps), so a flat line is not mistaken for data.
    where = {s: i for i, s in enumerate(tr.log.seqs["WB_STATE"])}
    gap_label = "WB_STATE missing"
    for after, missing in tr.log.gaps.get("WB_STATE", []):
        i = where.get(after)
        if i is not None and i + 1 < len(tr.t):
            ax.axvspan(tr.t[i], tr.t[i + 1], color="tab:red", alpha=0.25, zorder=0,
                       label=gap_label)
            gap_label = None
    if tr.log.truncated:
        ax.axvline(tr.t[-1], color="tab:red", lw=2, ls="--")
        ax.text(tr.t[-1], 0.02, " log truncated", color="tab:red", fontsize=8,
                transform=ax.get_xaxis_transform())
    ax.set_xlabel("simulation time [s]")
    ax.set_ylabel("pitch [rad] (forward +)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    _save(fig, out)
    return None


def ellipses(tr: Trial, out: Path) -> str | None:
    """Fig. 4 for each arm that has a WB_PLAN (the first one of that arm)."""
    plans = {}
    for p in tr.plans:
        plans.setdefault(p.arm, p)
    if not plans:
        return ("no WB_PLAN message (the trigger did not fire, or no arm planned: a wall "
                "parallel to the arms)")
    arms = sorted(plans)
    fig, axes = plt.subplots(1, len(arms), figsize=(6 * len(arms), 6), squeeze=False)
    for ax, arm in zip(axes[0], arms):
        p = plans[arm]
        draw_stiffness(ax, p.k_cd, p.k_c, p.hand, p.elbow, p.rho, p.mu)
        ax.set_title(f"{ARM_NAMES.get(arm, arm)} arm, t = {p.utime / 1e6:.3f} s\n"
                     f"q = [{p.q[0]:.2f}, {p.q[1]:.2f}], K_qi = diag({p.k_qi[0]:.1f}, "
                     f"{p.k_qi[1]:.1f})\n{p.method}/{p.norm} cost {p.cost:.3g}, {p.status}"
                     + (" (fallback)" if p.fallback else ""), fontsize=9)
    _save(fig, out)
    return None


def hand_stiffness(tr: Trial, out: Path) -> str | None:
    """Fig. 6: each WB_ALPHA hand pose (x, z) coloured by the joint stiffness from telemetry (the
    mean of the two joints' k_q: eq. 24 scales both by the same alpha)."""
    arms = [a for a in (0, 1) if len(tr.alpha[a].t)]
    if not arms:
        return "no WB_ALPHA message"
    allk = np.concatenate([tr.alpha[a].k_q.mean(axis=1) for a in arms])
    allk = allk[np.isfinite(allk)]
    vmin, vmax = (allk.min(), allk.max()) if allk.size else (0.0, 1.0)
    if vmax - vmin < 1e-9:
        vmin, vmax = vmin - 1.0, vmax + 1.0
    fig, axes = plt.subplots(1, len(arms), figsize=(5.5 * len(arms), 5), squeeze=False,
                             layout="constrained")
    sc = None
    for ax, arm in zip(axes[0], arms):
        a = tr.alpha[arm]
        k = a.k_q.mean(axis=1)
        pre = ~a.in_contact
        ax.plot(a.hand[pre, 0], a.hand[pre, 1], ".", color="0.75", ms=3, label="before contact")
        sc = ax.scatter(a.hand[a.in_contact, 0], a.hand[a.in_contact, 1], c=k[a.in_contact],
                        cmap="coolwarm", vmin=vmin, vmax=vmax, s=12, label="in contact")
        cp = a.contact_point[a.in_contact]
        if len(cp):
            ax.plot(cp[0, 0], cp[0, 1], "kx", ms=9, mew=2, label="contact point")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, alpha=0.3)
        ax.set_xlabel("hand x [m] (shoulder frame)")
        ax.set_ylabel("hand z [m]")
        ax.set_title(f"{ARM_NAMES[arm]} arm: hand poses by joint stiffness", fontsize=9)
        ax.legend(loc="best", fontsize=7)
    fig.colorbar(sc, ax=axes[0].tolist(), label="joint stiffness $k_q$ [Nm/rad]")
    _save(fig, out)
    return None


def alpha_dp(tr: Trial, out: Path) -> str | None:
    """alpha against the size of the hand displacement |dp| in contact (eq. 22 depends on its
    direction only, Fig. 7 draws that)."""
    arms = [a for a in (0, 1) if tr.alpha[a].in_contact.any()]
    if not arms:
        return "no WB_ALPHA message in contact"
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for arm in arms:
        a = tr.alpha[arm]
        c = a.in_contact
        ax.plot(np.linalg.norm(a.dp[c], axis=1), a.alpha[c], ".", ms=4, color=ARM_COLORS[arm],
                label=f"{ARM_NAMES[arm]} arm")
    ax.set_xlabel("|$\\Delta p$| [m]")
    ax.set_ylabel("$\\alpha$")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    _save(fig, out)
    return None


def _alpha_min(tr: Trial) -> float:
    from .config import SCHEMA
    return float(tr.config["alpha"]["min"]) if tr.config else SCHEMA["alpha"]["min"].default


def alpha_map(tr: Trial, out: Path) -> str | None:
    """Fig. 7 (the paper's (a) ZX view and (b) side view): per arm in contact, eq. 22 over the
    plane of displacements dp from the plan in force (its K_C and the desired K_Cd, bounded to
    [alpha_min, 1]), and the trial's in-contact samples (dp, alpha) on it."""
    from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers the 3d projection)
    arms = [a for a in (0, 1) if tr.alpha[a].in_contact.any()]
    if not arms:
        return "no WB_ALPHA message in contact"
    lo = _alpha_min(tr)
    fig = plt.figure(figsize=(11, 4.6 * len(arms)), layout="constrained")
    for row, arm in enumerate(arms):
        a = tr.alpha[arm]
        c = a.in_contact
        t_first = float(a.t[c][0])
        plans = [p for p in tr.plans if p.arm == arm and p.utime / 1e6 <= t_first + 1e-9]
        if not plans:
            return f"no WB_PLAN of the {ARM_NAMES[arm]} arm before its contact"
        p = plans[-1]
        dp = a.dp[c]
        r = max(0.01, 1.15 * float(np.abs(dp).max()))
        g = np.linspace(-r, r, 241)
        dx, dz = np.meshgrid(g, g)
        field, _ = alpha_field(p.k_c, p.k_cd, dx, dz, lo)
        ax = fig.add_subplot(len(arms), 2, 2 * row + 1)
        im = ax.pcolormesh(1e3 * dx, 1e3 * dz, field, cmap="viridis", vmin=lo, vmax=1.0,
                           shading="auto")
        ax.plot(1e3 * dp[:, 0], 1e3 * dp[:, 1], ".", color="tab:red", ms=3,
                label=f"trial, in contact ({c.sum()} cycles)")
        ax.set_aspect("equal")
        ax.set_xlabel("$\\Delta p_x$ [mm] (toward the wall)")
        ax.set_ylabel("$\\Delta p_z$ [mm] (up)")
        ax.set_title(f"(a) {ARM_NAMES[arm]} arm: $\\alpha(\\Delta p)$, ZX view", fontsize=9)
        ax.legend(loc="lower left", fontsize=7)
        fig.colorbar(im, ax=ax, label="$\\alpha$ (eq. 22, in [$\\alpha_{min}$, 1])")
        ax3 = fig.add_subplot(len(arms), 2, 2 * row + 2, projection="3d")
        ax3.plot_surface(1e3 * dx[::6, ::6], 1e3 * dz[::6, ::6], field[::6, ::6],
                         cmap="viridis", vmin=lo, vmax=1.0, linewidth=0, alpha=0.75)
        ax3.scatter(1e3 * dp[:, 0], 1e3 * dp[:, 1], a.alpha[c], color="tab:red", s=4)
        ax3.view_init(elev=8, azim=-60)
        ax3.set_xlabel("$\\Delta p_x$ [mm]", fontsize=8)
        ax3.set_ylabel("$\\Delta p_z$ [mm]", fontsize=8)
        ax3.set_zlabel("$\\alpha$", fontsize=8)
        ax3.set_zlim(0, 1.05)
        ax3.set_title(f"(b) side view; plan at {p.utime / 1e6:.3f} s, "
                      f"$K_C$ = [[{p.k_c[0][0]:.0f}, {p.k_c[0][1]:.0f}], [{p.k_c[1][0]:.0f}, "
                      f"{p.k_c[1][1]:.0f}]] N/m", fontsize=8)
    _save(fig, out)
    return None


def _segments(tr: Trial, i: int,
              plane: tuple[int, int] = (0, 2)) -> list[tuple[np.ndarray, str]]:
    """(polyline in the world plane of the two axes `plane`, x-z by default; chain name) of
    state i."""
    idx = {n: k for k, n in enumerate(tr.point_names)}
    out = []
    for name, chain in CHAINS.items():
        ks = [idx[n] for n in chain if n in idx]
        if len(ks) >= 2:
            out.append((tr.points[i, ks][:, list(plane)], name))
    return out


def _frame_label(tr: Trial, k: int, i: int) -> str:
    """A filmstrip panel's text: its number, time, what happened last, what is on the wall."""
    return "\n".join([f"{k + 1}: t = {tr.t[i]:.3f} s"] +
                     [x for x in (_phase(tr, tr.t[i]), _on_wall(tr, i)) if x])


def _scene_limits(tr: Trial) -> tuple[tuple[float, float], tuple[float, float]]:
    xs = tr.points[:, :, 0]
    zs = tr.points[:, :, 2]
    x0, x1 = np.nanmin(xs), np.nanmax(xs)
    if tr.wall_x(np.array([0.0])) is not None:
        wx = tr.wall_x(np.array([0.0, 1.2]))
        x1 = max(x1, float(np.nanmax(wx)))
    z1 = max(float(np.nanmax(zs)), 0.5)
    return (x0 - 0.15, x1 + 0.1), (-0.05, z1 + 0.1)


def _draw_scene(ax, tr: Trial, i: int, xlim, zlim, label: str) -> list:
    """Floor, wall and the stick figure of state i; returns the artists (for the animation)."""
    arts = []
    arts += ax.plot(xlim, [0, 0], color="0.3", lw=2)
    z = np.array(zlim)
    wx = tr.wall_x(z)
    if wx is not None:
        arts += ax.plot(wx, z, color="0.45", lw=4, solid_capstyle="butt")
    for xz, name in _segments(tr, i):
        color, lw = CHAIN_STYLE[name]
        arts += ax.plot(xz[:, 0], xz[:, 1], "-o", color=color, lw=lw, ms=2.5)
    arts.append(ax.text(0.03, 0.96, label, transform=ax.transAxes, fontsize=8, va="top"))
    ax.set_xlim(*xlim)
    ax.set_ylim(*zlim)
    ax.set_aspect("equal")
    return arts


def _phase(tr: Trial, t: float) -> str:
    """What has happened by time t (for frame labels)."""
    last = ""
    for te, label, _ in event_times(tr):
        if te <= t + 1e-9:
            last = label
    return last


def frame_indices(tr: Trial, n: int) -> list[int]:
    """n states evenly spaced in time over the trial."""
    if len(tr.t) <= n:
        return list(range(len(tr.t)))
    times = np.linspace(tr.t[0], tr.t[-1], n)
    return [int(min(np.searchsorted(tr.t, tt), len(tr.t) - 1)) for tt in times]


def key_frame_indices(tr: Trial, n: int) -> list[int]:
    """Up to n states at what happens in the trial: the start, each push's start and middle,
    the trigger, the hands' contacts (just after each touch, the middle of each stay on the
    wall), the fall and the end; filled with evenly spaced states, thinned evenly when there
    are more, none two within 50 ms."""
    if not len(tr.t):
        return []
    t0, t1 = float(tr.t[0]), float(tr.t[-1])
    starts = {p.index: p.utime / 1e6 for p in tr.pushes if p.started}
    want = [t0, t1]
    for p in tr.pushes:
        if not p.started and p.index in starts:
            a = starts[p.index]
            want += [a, 0.5 * (a + p.utime / 1e6)]
    trig = tr.first_event("trigger")
    if trig is not None:
        want.append(trig.utime / 1e6)
    for arm in (0, 1):
        spans, on = [], None
        for e in tr.events:
            if e.arm == arm and e.kind == "contact":
                on = e.utime / 1e6
            elif e.arm == arm and e.kind == "contact_lost" and on is not None:
                spans.append((on, e.utime / 1e6))
                on = None
        if on is not None:
            spans.append((on, t1))
        for a, b in spans:
            want += [a + 0.02, 0.5 * (a + b)]
    # an arm link (not a hand) meeting a wall: a side wall the planar arms cannot reach
    for a, _ in force_spans(tr.t, np.linalg.norm(tr.arm_wall_force, axis=1) > 0)[:2]:
        want.append(a + 0.01)
    if tr.fallen.any():
        want.append(float(tr.t[np.argmax(tr.fallen)]))
    want = sorted(w for w in want if t0 <= w <= t1)
    picked: list[float] = []
    for w in want:
        if not picked or w - picked[-1] >= 0.05:
            picked.append(w)
    if len(picked) > n:
        keep = np.linspace(0, len(picked) - 1, n).round().astype(int)
        picked = [picked[k] for k in keep]
    for w in np.linspace(t0, t1, n + 2)[1:-1]:
        if len(picked) >= n:
            break
        if all(abs(w - p) >= 0.05 for p in picked):
            picked.append(float(w))
    picked.sort()
    return [int(min(np.searchsorted(tr.t, w), len(tr.t) - 1)) for w in picked]


def _on_wall(tr: Trial, i: int) -> str:
    """Which hands the wall pushes on in state i (ground truth)."""
    f = np.linalg.norm(tr.hand_wall_force[i], axis=1) > 0
    hands = [name for arm, name in ARM_NAMES.items() if f[arm]]
    text = "hands on the wall" if len(hands) == 2 else (f"{hands[0]} hand on the wall"
                                                       if hands else "")
    if np.linalg.norm(tr.arm_wall_force[i]) > 0:  # an upper arm or forearm (NaN: unknown)
        text = ", ".join(x for x in (text, "arm on the wall") if x)
    return text


def filmstrip(tr: Trial, out: Path, n: int = 12) -> str | None:
    """Fig. 8: n stick-figure frames at the trial's events (sagittal plane, right side red, left
    blue), each with its time, what happened last and whether the hands are on the wall."""
    if not len(tr.t) or not tr.point_names:
        return "no stick-figure points in WB_STATE"
    idx = key_frame_indices(tr, n)
    cols = min(len(idx), 6)
    rows = math.ceil(len(idx) / cols)
    xlim, zlim = _scene_limits(tr)
    w = 3.2 * (xlim[1] - xlim[0]) / (zlim[1] - zlim[0]) + 0.3  # panels as wide as the scene
    fig, axes = plt.subplots(rows, cols, figsize=(w * cols, 3.5 * rows), squeeze=False)
    for k, ax in enumerate(axes.flat):
        if k >= len(idx):
            ax.axis("off")
            continue
        i = idx[k]
        _draw_scene(ax, tr, i, xlim, zlim, _frame_label(tr, k, i))
        ax.tick_params(labelsize=6)
    fig.suptitle("stick figure, x-z plane (x toward the wall) [m]", fontsize=9)
    _save(fig, out)
    return None


def _wall_segments_xy(tr: Trial, z: float, xlim, ylim) -> list[tuple[np.ndarray, str]]:
    """Every present wall's line n . p = d at height z, clipped to the view (world x-y)."""
    out = []
    for w in tr.walls:
        if not w.get("present", True):
            continue
        nx, ny, nz = w["n"]
        h = math.hypot(nx, ny)
        if h < 1e-9:
            continue  # a horizontal plane (not a wall)
        c = (w["d"] - nz * z) / h  # the line u . p = c, u the horizontal unit normal
        u = np.array([nx, ny]) / h
        t = np.array([-u[1], u[0]])
        p0 = c * u
        span = 2 * (xlim[1] - xlim[0] + ylim[1] - ylim[0])
        out.append((np.array([p0 - span * t, p0 + span * t]), w["name"]))
    return out


def filmstrip_top(tr: Trial, out: Path, n: int = 12) -> str | None:
    """The filmstrip's frames seen from above: the stick figure in the x-y plane (right side
    red, left blue), every wall at its yaw at the shoulders' starting height."""
    if not len(tr.t) or not tr.point_names:
        return "no stick-figure points in WB_STATE"
    idx = key_frame_indices(tr, n)
    pts = tr.points
    xs, ys = pts[:, :, 0], pts[:, :, 1]
    xlim = (float(np.nanmin(xs)) - 0.15, float(np.nanmax(xs)) + 0.15)
    ylim = (float(np.nanmin(ys)) - 0.15, float(np.nanmax(ys)) + 0.15)
    names = {nm: k for k, nm in enumerate(tr.point_names)}
    z_sh = (float(np.mean([pts[0, names[k], 2] for k in ("r_shoulder", "l_shoulder")
                           if k in names])) if "r_shoulder" in names else 0.8)
    walls = _wall_segments_xy(tr, z_sh, xlim, ylim)
    # the view shows each wall where it is nearest the robot's start (its foot from O)
    o = np.array([np.mean(xlim), np.mean(ylim)])
    if "r_shoulder" in names and "l_shoulder" in names:
        o = 0.5 * (pts[0, names["r_shoulder"], :2] + pts[0, names["l_shoulder"], :2])
    for seg, _ in walls:
        a, b = seg
        t = b - a
        foot = a + t * float((o - a) @ t / (t @ t))
        xlim = (min(xlim[0], foot[0] - 0.05), max(xlim[1], foot[0] + 0.05))
        ylim = (min(ylim[0], foot[1] - 0.05), max(ylim[1], foot[1] + 0.05))
    cols = min(len(idx), 6)
    rows = math.ceil(len(idx) / cols)
    w = 3.0 * (xlim[1] - xlim[0]) / (ylim[1] - ylim[0]) + 0.3
    fig, axes = plt.subplots(rows, cols, figsize=(w * cols, 3.3 * rows), squeeze=False)
    for k, ax in enumerate(axes.flat):
        if k >= len(idx):
            ax.axis("off")
            continue
        i = idx[k]
        for seg, _ in walls:
            ax.plot(seg[:, 0], seg[:, 1], color="0.45", lw=4, solid_capstyle="butt")
        for xy, name in _segments(tr, i, (0, 1)):
            color, lw = CHAIN_STYLE[name]
            ax.plot(xy[:, 0], xy[:, 1], "-o", color=color, lw=lw, ms=2.5)
        ax.text(0.03, 0.96, _frame_label(tr, k, i), transform=ax.transAxes, fontsize=8,
                va="top")
        ax.set_xlim(*xlim)
        ax.set_ylim(*ylim)
        ax.set_aspect("equal")
        ax.tick_params(labelsize=6)
    fig.suptitle("stick figure seen from above, x-y plane (y to the robot's left) [m]; walls "
                 f"at the shoulders' height ({z_sh:.2f} m)", fontsize=9)
    _save(fig, out)
    return None


def gif(tr: Trial, out: Path, seconds: float = 4.0, fps: int = 12) -> str | None:
    """The stick figure animated: at most seconds * fps frames evenly spaced over the trial."""
    if not len(tr.t) or not tr.point_names:
        return "no stick-figure points in WB_STATE"
    idx = frame_indices(tr, max(2, int(seconds * fps)))
    xlim, zlim = _scene_limits(tr)
    fig, ax = plt.subplots(figsize=(3.6, 3.6))
    # Draw the scene once and move its lines frame by frame; no tick labels (their layout is most
    # of a frame's cost), the floor and the wall give the scale.
    _draw_scene(ax, tr, idx[0], xlim, zlim, "")
    label = ax.texts[-1]
    chains = ax.lines[-len(_segments(tr, idx[0])):]

    def draw(k: int) -> None:
        i = idx[k]
        for line, (xz, _) in zip(chains, _segments(tr, i)):
            line.set_data(xz[:, 0], xz[:, 1])
        ph = _phase(tr, tr.t[i])
        label.set_text(f"t = {tr.t[i]:.2f} s" + (f"  {ph}" if ph else ""))

    ax.set_xticks([])
    ax.set_yticks([])
    out.parent.mkdir(parents=True, exist_ok=True)
    writer = animation.PillowWriter(fps=fps)
    with writer.saving(fig, str(out), dpi=70):  # one render per frame (FuncAnimation does two)
        for k in range(len(idx)):
            draw(k)
            writer.grab_frame()
    plt.close(fig)
    return None


def make_all(tr: Trial, theta_th: float | None, outdir: Path, with_gif: bool = True,
             progress=None) -> dict[str, tuple[Path, str | None]]:
    """Writes every figure; name -> (path, None if written else the reason it was not)."""
    fdir = outdir / "figures"
    jobs = [("pitch", fdir / "pitch.png", lambda p: pitch(tr, theta_th, p)),
            ("ellipses", fdir / "ellipses.png", lambda p: ellipses(tr, p)),
            ("hand_stiffness", fdir / "hand_stiffness.png", lambda p: hand_stiffness(tr, p)),
            ("alpha_map", fdir / "alpha_map.png", lambda p: alpha_map(tr, p)),
            ("alpha_dp", fdir / "alpha_dp.png", lambda p: alpha_dp(tr, p)),
            ("filmstrip", fdir / "filmstrip.png", lambda p: filmstrip(tr, p)),
            ("filmstrip_top", fdir / "filmstrip_top.png", lambda p: filmstrip_top(tr, p))]
    if with_gif:
        jobs.append(("gif", outdir / "trial.gif", lambda p: gif(tr, p)))
    res = {}
    for name, path, fn in jobs:
        res[name] = (path, fn(path))
        if progress:  # said once drawn (or why not), never announced before
            reason = res[name][1]
            progress(f"figure {name}: {path}" if reason is None else
                     f"figure {name} not drawn: {reason}")
    return res
