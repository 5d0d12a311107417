#!/usr/bin/env python3
"""Plot desired (blue) and obtained (green) Cartesian stiffness ellipses at the hand, with the
arm and the wall, as in Fig. 4 of Mingo Hoffman et al. (Humanoids 2013).

Input is the JSON object that planner-solve prints (one result), read from a file, from stdin
('-'), or produced by running planner-solve with the arguments given after '--':

    plot_ellipses.py --json result.json --out fig.png
    planner-solve --rho 0.3 --kcd 2000,0,0,10000 | plot_ellipses.py --json - --out fig.png
    plot_ellipses.py --out build/planner/fig4a.png -- --rho 0.30 --mu 0 --kcd 2000,0,0,10000

Each ellipse has its axes along the eigenvectors of the stiffness matrix with lengths
proportional to the eigenvalues (the paper's convention: the major axis is the stiffest
direction); both use the same scale, so their sizes compare. Frame: shoulder at the origin,
x forward towards the wall, z up [m].
"""
import argparse
import json
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def find_planner_solve():
    env = os.environ.get("PLANNER_BIN")
    candidates = ([os.path.join(env, "planner-solve")] if env else []) + [
        os.path.join(ROOT, "build", d, "bin", "planner-solve")
        for d in ("host", "bench", "planner-dev")]
    for c in candidates:
        if os.access(c, os.X_OK):
            return c
    sys.exit("plot_ellipses: planner-solve not found (set PLANNER_BIN to its directory)")


def load_result(args, solve_args):
    if solve_args:
        exe = args.planner_solve or find_planner_solve()
        r = subprocess.run([exe] + solve_args, capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"plot_ellipses: planner-solve failed ({r.returncode}): {r.stderr.strip()}")
        text = r.stdout
    elif args.json == "-":
        text = sys.stdin.read()
    elif args.json:
        with open(args.json) as f:
            text = f.read()
    else:
        sys.exit("plot_ellipses: give --json FILE|- or planner-solve arguments after '--'")
    lines = [l for l in text.splitlines() if l.strip()]
    if len(lines) != 1:
        sys.exit(f"plot_ellipses: expected one JSON result, got {len(lines)} lines")
    res = json.loads(lines[0])
    if "error" in res:
        sys.exit(f"plot_ellipses: the result is an error: {res['error']}")
    return res


def ellipse_points(k, center, scale, n=200):
    """Points of the ellipse with axes along K's eigenvectors, semi-axes scale * eigenvalue."""
    w, v = np.linalg.eigh(k)
    a = np.linspace(0, 2 * np.pi, n)
    local = np.stack([scale * w[0] * np.cos(a), scale * w[1] * np.sin(a)])
    return (v @ local).T + center


def plot(res, out, title=None):
    k_cd = np.array(res["kcd"], float).reshape(2, 2)
    k_c = None if any(v is None for v in res["k_c"]) else np.array(res["k_c"], float).reshape(2, 2)
    hand, elbow = np.array(res["hand"]), np.array(res["elbow"])
    lam_max = np.linalg.eigvalsh(k_cd).max()
    if k_c is not None:
        lam_max = max(lam_max, np.linalg.eigvalsh(k_c).max())
    scale = 0.12 / lam_max  # the largest semi-axis drawn 0.12 m long

    fig, ax = plt.subplots(figsize=(6, 6))
    z = np.linspace(-0.45, 0.45, 2)
    ax.plot(res["mu"] * z + res["rho"], z, color="0.4", lw=3, label="wall")
    ax.plot([0, elbow[0], hand[0]], [0, elbow[1], hand[1]], "-o", color="k", lw=3, ms=7,
            label="arm")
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
    q, qu, k = res["q"], res["q_urdf"], res["k_qi"]
    ax.set_title(title or (f"q = [{q[0]:.2f}, {q[1]:.2f}] (URDF [{qu[0]:.2f}, {qu[1]:.2f}]), "
                           f"K_qi = diag({k[0]:.2f}, {k[1]:.2f})\n{res['method']} method, "
                           f"{res['norm']} cost {res['cost']:.3g}, status {res['status']}"),
                 fontsize=9)
    ax.legend(loc="lower left", fontsize=8)
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    fig.savefig(out, dpi=120, bbox_inches="tight")
    plt.close(fig)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    solve_args = []
    if "--" in argv:
        i = argv.index("--")
        argv, solve_args = argv[:i], argv[i + 1:]
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 epilog=__doc__.split("\n\n", 1)[1],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--json", help="planner-solve result file, or '-' for stdin")
    ap.add_argument("--out", required=True, help="PNG file to write")
    ap.add_argument("--title", help="figure title (default: the solution summary)")
    ap.add_argument("--planner-solve", help="planner-solve executable (default: searched)")
    args = ap.parse_args(argv)
    plot(load_result(args, solve_args), args.out, args.title)
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
