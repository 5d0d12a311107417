"""A trial in Rerun: the 3-D replay and the paper's time series in one layout.

    python -m tools.trial.export_rerun LOG [--out FILE] [--force] [--quiet]
    python -m tools.trial.export_rerun --live URL [--save FILE] [--serve] [--quiet]

LOG is a trial folder (its trial.lcmlog) or an LCM log file; FILE defaults to trial.rrd beside
the log. Written with rerun-sdk and its URDF support (rerun.urdf.UrdfTree: the URDF with the
simulation's shapes as visuals, tools/trial/urdf_scene.py, and each joint's transform from
`compute_transform_columns`); the pelvis pose connects the URDF's root to `world`. The same scene
as the MCAP (tools/trial/export_mcap.py): floor, wall, contact forces (2 mm per N), planned hand
targets, K_Cd and alpha K_C ellipses (1 cm per 1000 N/m), the events as a text log; and the
paper's time series on the timeline `sim_time` (simulation seconds): pelvis and torso pitch with
the lean of eq. 1 and theta_th, the hand forces (wall normal and tangential), alpha per arm, the
joint stiffness K_qi. The blueprint lays them out: the 3-D view on the left, the plots on the
right, the events below.

--live URL subscribes to a running trial's LCM URL (what `make hil VIEW=1` starts before the
simulation: `tools/trial/run.py --view`) and logs each message as it comes: to a native viewer
where there is a display (rerun's own, spawned), otherwise (or with --serve) to Rerun's web
viewer, whose URL it prints (the viewer keeps the recording until it is stopped); --save FILE
writes it to an .rrd instead (the tests). It stops at the trial's end (WB_SIM_EVENT `end`).

Exit status: 0 written, 1 the log is missing, unreadable or has no WB_STATE (or the LCM types
are not found), 2 usage (an --out that exists without --force, or cannot be written). The .rrd is
written under a temporary name and renamed when complete.
"""
from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from . import urdf_scene

RRD_NAME = "trial.rrd"
TIMELINE = "sim_time"
APP_ID = "wallbrace_trial"

QUIET = False


def say(msg: str) -> None:
    if not QUIET or msg.startswith("WARNING"):
        print(f"export_rerun: {msg}", file=sys.stderr, flush=True)


def _rgba(name: str) -> list[int]:
    return [int(round(255 * c)) for c in urdf_scene.COLORS[name]]


def blueprint():
    import rerun as rr
    import rerun.blueprint as rrb

    plots = rrb.Vertical(
        rrb.TimeSeriesView(origin="/plots/pitch", name="pitch, eq. 1 lean and theta_th [rad]"),
        rrb.TimeSeriesView(origin="/plots/hand_force", name="wall force on the hands [N]"),
        rrb.TimeSeriesView(origin="/plots/alpha", name="alpha (eq. 20-23)"),
        rrb.TimeSeriesView(origin="/plots/k_qi", name="joint stiffness K_qi [Nm/rad]"))
    return rrb.Blueprint(
        rrb.Vertical(
            rrb.Horizontal(
                rrb.Spatial3DView(
                    origin="/world", name="COMAN and the wall",
                    # from behind the robot, to its right: the robot before the wall
                    eye_controls=rrb.EyeControls3D(position=[-0.9, -1.5, 1.1],
                                                   look_target=[0.15, 0.0, 0.55],
                                                   eye_up=[0.0, 0.0, 1.0]),
                    # solid shapes: the URDF loader's boxes, cylinders and spheres default to
                    # wire frames
                    defaults=[rr.Boxes3D.from_fields(fill_mode="solid"),
                              rr.Cylinders3D.from_fields(fill_mode="solid"),
                              rr.Ellipsoids3D.from_fields(fill_mode="solid")],
                    overrides={"/world/COMAN/collision_geometries":
                               rrb.EntityBehavior(visible=False)}),
                plots, column_shares=[3, 2]),
            rrb.TextLogView(origin="/events", name="events"), row_shares=[5, 1]),
        rrb.BlueprintPanel(state="collapsed"), rrb.SelectionPanel(state="collapsed"),
        # paused: the recording opens at the trial's start and the viewer redraws only when
        # asked (playing, it redraws every frame: heavy under a software rasterizer)
        rrb.TimePanel(timeline=TIMELINE, state="expanded", play_state="paused"))


class Scene:
    """Logs a trial into a Rerun recording: `static` once, then the messages (in batches for a
    file, one at a time live); the same calls for both."""

    def __init__(self, rec, workdir: Path):
        import rerun as rr

        self.rr, self.rec = rr, rec
        self.robot = urdf_scene.Robot()
        self.frames = urdf_scene.arm_frames(self.robot)
        self.urdf_file = workdir / "coman_primitives.urdf"
        self.urdf_file.write_text(self.robot.primitive_urdf())
        self.tree = rr.urdf.UrdfTree.from_file_path(str(self.urdf_file), entity_path_prefix="world")
        self.plan_of: dict[int, object] = {}
        self.last_ellipse: dict[int, float] = {}
        self.wrist_y = {arm: f.y for arm, f in self.frames.items()}
        self.k_qf: dict[int, list] = {}
        self.wall_done = False
        self.k_scale = None  # ellipse scale [m per N/m] (urdf_scene.stiffness_scale)

    def _time(self, sim_us: float) -> None:
        self.rec.set_time(TIMELINE, duration=sim_us / 1e6)

    def static(self) -> None:
        rr, rec = self.rr, self.rec
        rec.log("/world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        self.tree.log_urdf_to_recording(rec)
        rec.log("/world/floor", rr.Boxes3D(centers=[[0.2, 0.0, -0.005]], half_sizes=[[1.0, 1.0, 0.005]],
                                           colors=[_rgba("floor")], fill_mode="solid"), static=True)
        for arm, name in urdf_scene.ARMS.items():  # the planner's points live in the torso frame
            for what in ("targets", "stiffness"):
                rec.log(f"/world/{what}/{name}", rr.CoordinateFrame(urdf_scene.TORSO_LINK),
                        static=True)
        rec.log("/plots/pitch/theta_th", rr.SeriesLines(names="theta_th (eq. 1)", colors=[[200, 0, 0]]),
                static=True)
        for arm, name in urdf_scene.ARMS.items():
            for comp in ("normal", "tangential"):
                rec.log(f"/plots/hand_force/{name}_{comp}",
                        rr.SeriesLines(names=f"{name} hand, {comp}"), static=True)
            rec.log(f"/plots/alpha/{name}", rr.SeriesLines(names=f"alpha, {name} arm"), static=True)
            for j, joint in enumerate(("shoulder", "elbow")):
                rec.log(f"/plots/k_qi/{name}_{joint}",
                        rr.SeriesLines(names=f"K_qi {name} {joint} (telemetry k_q, eq. 17)"),
                        static=True)

    def wall(self, config_msg, first_state) -> None:
        if self.wall_done or config_msg is None or first_state is None:
            return
        self.wall_done = True
        # every wall at its yaw: /world/wall the primary, /world/wall_<k> the extra ones
        for w in urdf_scene.walls_of(config_msg, first_state,
                                     urdf_scene.wall_present(config_msg.config_text)):
            if not w.present:
                continue
            path = "/world/wall" if w.index == 0 else f"/world/wall_{w.index}"
            c, q, size = w.box()
            self.rec.log(path, self.rr.Boxes3D(
                centers=[c], half_sizes=[[0.5 * s for s in size]], quaternions=[q],
                colors=[_rgba("wall")], fill_mode="solid"), static=True)
            self.rec.log(path, self.rr.AnyValues(**w.metadata()), static=True)

    def states(self, sim_us: np.ndarray, msgs: list) -> None:
        """A batch of WB_STATE messages (with their sim times [us])."""
        rr, rec = self.rr, self.rec
        kin = urdf_scene.kinematics(self.robot, msgs)
        times = [rr.TimeColumn(TIMELINE, duration=np.asarray(sim_us) / 1e6)]
        n = len(msgs)
        rec.send_columns("/transforms/pelvis", times, rr.Transform3D.columns(
            translation=kin.base[:, :3, 3], quaternion=kin.base_quat,
            parent_frame=["tf#/world"] * n, child_frame=[self.robot.base] * n))
        for j in self.robot.joints:
            if j.type == "fixed":
                continue  # log_urdf_to_recording logged those (static)
            joint = self.tree.get_joint_by_name(j.name)
            rec.send_columns(f"/transforms/{j.name}", times,
                             joint.compute_transform_columns(_angles(msgs, j.name), clamp=False))
        for arm in self.frames:
            self.wrist_y[arm] = float(kin.wrist_y[arm][-1])
        # contact forces: a variable number of arrows per state
        vec, org, lengths = [], [], []
        for i, m in enumerate(msgs):
            fs = urdf_scene.contact_forces(m, kin, i)
            lengths.append(len(fs))
            for f in fs:
                vec.append(f.force * urdf_scene.FORCE_SCALE_M_PER_N)
                org.append(f.point)
        rec.send_columns("/world/contact_forces", times, rr.Arrows3D.columns(
            vectors=np.array(vec).reshape(-1, 3), origins=np.array(org).reshape(-1, 3),
            colors=[_rgba("force")] * len(vec), radii=[0.004] * len(vec)).partition(lengths))
        cols = {"/plots/pitch/pelvis": [m.pelvis_pitch for m in msgs],
                "/plots/pitch/torso": [m.torso_pitch for m in msgs]}
        wall_n = self.wall_normal()
        for arm, name in urdf_scene.ARMS.items():
            f = np.array([m.hand_wall_force[arm] for m in msgs], float)
            normal = f @ wall_n
            cols[f"/plots/hand_force/{name}_normal"] = normal
            cols[f"/plots/hand_force/{name}_tangential"] = np.linalg.norm(
                f - np.outer(normal, wall_n), axis=1)
        for path, v in cols.items():
            rec.send_columns(path, times, rr.Scalars.columns(scalars=np.asarray(v, float)))

    def wall_normal(self) -> np.ndarray:
        """The primary wall's normal toward the robot (from WB_CONFIG's incline and yaw; a flat
        wall square to x before WB_CONFIG). The hand force is the sum over every wall
        (robot_state_t), split here along the primary's normal."""
        mu = getattr(self, "_incline", 0.0)
        yaw = getattr(self, "_yaw", 0.0)
        return (np.array([0.0, 0.0, mu]) - np.array([np.cos(yaw), np.sin(yaw), 0.0])) \
            / np.hypot(1.0, mu)

    def statuses(self, sim_us, msgs) -> None:
        rr = self.rr
        times = [rr.TimeColumn(TIMELINE, duration=np.asarray(sim_us) / 1e6)]
        self.rec.send_columns("/plots/pitch/lean", times,
                              rr.Scalars.columns(scalars=[m.lean for m in msgs]))
        self.rec.send_columns("/plots/pitch/theta_th", times,
                              rr.Scalars.columns(scalars=[m.theta_th for m in msgs]))

    def alphas(self, sim_us, msgs) -> None:
        """A batch of WB_ALPHA messages: alpha and K_qi per arm (the plans they follow must have
        been logged first: K_qi needs the plan's k_qf)."""
        rr = self.rr
        for arm, name in urdf_scene.ARMS.items():
            sel = [(t, m) for t, m in zip(sim_us, msgs) if int(m.arm) == arm]
            if not sel:
                continue
            times = [rr.TimeColumn(TIMELINE, duration=np.array([t for t, _ in sel]) / 1e6)]
            self.rec.send_columns(f"/plots/alpha/{name}", times,
                                  rr.Scalars.columns(scalars=[m.alpha for _, m in sel]))
            kqf = self.k_qf.get(arm)
            for j, joint in enumerate(("shoulder", "elbow")):
                k = np.array([m.k_q[j] for _, m in sel], float)
                # eq. 17 inverted: the active stiffness behind the series stiffness k_q
                kqi = (kqf[j] * k / (kqf[j] - k)) if kqf else k
                self.rec.send_columns(f"/plots/k_qi/{name}_{joint}", times,
                                      rr.Scalars.columns(scalars=kqi))

    def ellipses(self, t: float, m) -> None:
        """The stiffness ellipses of one WB_ALPHA message's arm, at most every 10 ms per arm."""
        arm = int(m.arm)
        if arm not in self.plan_of or arm not in self.frames or \
                t - self.last_ellipse.get(arm, -1e18) < 10_000:
            return
        self.last_ellipse[arm] = t
        self.frames[arm].y = self.wrist_y[arm]
        if self.k_scale is None:  # live: the first plan's (a file: every plan's)
            self.k_scale = urdf_scene.stiffness_scale([self.plan_of[arm]])
        ell = urdf_scene.stiffness_ellipses(self.plan_of[arm], m, self.frames[arm], self.k_scale)
        self._time(t)
        self.rec.log(f"/world/stiffness/{urdf_scene.ARMS[arm]}", self.rr.LineStrips3D(
            [np.vstack([p, p[:1]]) for p in ell.lines.values()],
            colors=[_rgba(k) for k in ell.lines], radii=0.002))

    def plan(self, sim_us: float, m) -> None:
        arm = int(m.arm)
        self.plan_of[arm] = m
        self.k_qf[arm] = [float(v) for v in m.k_qf]
        if arm not in self.frames:
            return
        self.frames[arm].y = self.wrist_y[arm]
        self._time(sim_us)
        name = urdf_scene.ARMS[arm]
        self.rec.log(f"/world/targets/{name}", self.rr.Points3D(
            [self.frames[arm].point(m.hand)], radii=float(m.hand_radius or urdf_scene.HAND_RADIUS_M),
            colors=[_rgba("target")]))

    def event(self, sim_us: float, channel: str, m) -> None:
        from .export_mcap import event_text

        text, level = event_text(channel, m)
        if text is None:
            return
        self._time(sim_us)
        self.rec.log("/events", self.rr.TextLog(text, level=level))

    def config(self, m) -> None:
        self._incline = float(m.wall_incline)
        self._yaw = float(m.wall_yaw)


def _angles(msgs, joint: str) -> list[float]:
    out = []
    for m in msgs:
        names = list(m.joint_names)
        if joint not in names:
            raise KeyError(f"WB_STATE seq {m.seq} has no angle for the URDF joint {joint}")
        out.append(float(m.q[names.index(joint)]))
    return out


def export(log_path: Path, out: Path, progress=say) -> dict:
    """Writes the .rrd of log_path to out (through a temporary file)."""
    import rerun as rr

    from .export_mcap import ExportError, assign_times, read_events
    from .logread import LogUnreadable

    t0 = time.monotonic()
    try:
        events, log, _ = read_events(log_path)
    except LogUnreadable as e:
        raise ExportError(str(e)) from None
    assign_times(events)
    by_ch: dict[str, list] = {}
    for e in events:
        if e.msg is not None:
            by_ch.setdefault(e.channel, []).append(e)
    states = by_ch.get("WB_STATE", [])
    if not states:
        raise ExportError(f"{log_path}: no WB_STATE message could be read ({log.message()}); "
                          "nothing to export")
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.partial-{os.getpid()}")
    work = Path(tempfile.mkdtemp(prefix="wb-rerun-"))
    try:
        rec = rr.RecordingStream(APP_ID, recording_id=f"{log_path.resolve()}")
        # one timeline, the simulation's: no wall-clock log_time or log_tick beside it
        rr.set_log_time_enabled(False, recording=rec)
        rr.set_log_tick_enabled(False, recording=rec)
        rec.save(str(tmp), default_blueprint=blueprint())
        sc = Scene(rec, work)
        sc.k_scale = urdf_scene.stiffness_scale([e.msg for e in by_ch.get("WB_PLAN", [])])
        sc.static()
        cfg = next((e.msg for e in by_ch.get("WB_CONFIG", [])), None)
        if cfg is not None:
            sc.config(cfg)
        sc.wall(cfg, states[0].msg)
        try:
            sc.states(np.array([e.sim_us for e in states]), [e.msg for e in states])
        except KeyError as err:
            raise ExportError(f"{log_path}: {err.args[0]}") from None
        st = by_ch.get("WB_PLANNER", [])
        if st:
            sc.statuses([e.sim_us for e in st], [e.msg for e in st])
        # plans and alpha in log order: each ellipse uses the plan in force
        for e in events:
            if e.msg is None:
                continue
            if e.channel == "WB_PLAN":
                sc.plan(e.sim_us, e.msg)
            elif e.channel == "WB_ALPHA":
                sc.ellipses(e.sim_us, e.msg)
            elif e.channel in ("WB_EVENT", "WB_SIM_EVENT", "WB_PUSH"):
                sc.event(e.sim_us, e.channel, e.msg)
        al = by_ch.get("WB_ALPHA", [])
        if al:
            sc.alphas([e.sim_us for e in al], [e.msg for e in al])
        rec.flush()
        rec.disconnect()
        del rec
        os.replace(tmp, out)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return {"out": str(out), "seconds": time.monotonic() - t0, "states": len(states)}


def main(argv: list[str] | None = None) -> int:
    doc = __doc__.split("\n\n")
    ap = argparse.ArgumentParser(prog="python -m tools.trial.export_rerun", description=doc[0],
                                 epilog="\n\n".join(doc[2:]),
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("log", metavar="LOG", nargs="?", help="trial folder or LCM log file")
    ap.add_argument("--out", metavar="FILE", help=f"the .rrd (default: {RRD_NAME} beside the log)")
    ap.add_argument("--force", action="store_true", help="replace an existing --out")
    ap.add_argument("--quiet", action="store_true", help="no progress messages")
    ap.add_argument("--live", metavar="URL", help="stream a running trial from its LCM URL")
    ap.add_argument("--save", metavar="FILE", help="--live: write an .rrd instead of a viewer")
    ap.add_argument("--serve", action="store_true",
                    help="--live: Rerun's web viewer even where there is a display")
    ap.add_argument("--ready-file", metavar="FILE", help=argparse.SUPPRESS)  # run.py --view
    args = ap.parse_args(argv)
    global QUIET
    QUIET = args.quiet
    if args.live:
        if args.log:
            ap.error("--live takes no LOG")
        from .live_rerun import live

        return live(args.live, args.save, args.serve, args.ready_file, say)
    if not args.log:
        ap.error("LOG is required (or --live URL)")
    from .export_mcap import ExportError, UsageError, check_paths
    from .lcmtypes import TypesNotFound

    try:
        log_path, out = check_paths(args.log, args.out, RRD_NAME, args.force)
    except UsageError as e:
        print(f"export_rerun: {e}", file=sys.stderr)
        return e.status
    say(f"exporting {log_path} -> {out}")
    try:
        r = export(log_path, out)
    except (ExportError, TypesNotFound) as e:
        print(f"export_rerun: {e}", file=sys.stderr)
        return 1
    except OSError as e:
        print(f"export_rerun: {out}: cannot write it: {e.strerror or e}", file=sys.stderr)
        return 1
    say(f"wrote {out} ({out.stat().st_size} bytes, {r['states']} states) in {r['seconds']:.1f} s")
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
