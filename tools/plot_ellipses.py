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

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# The drawing is shared with the trial analysis (tools/trial/ellipses.py, Fig. 4 of a trial log).
sys.path.insert(0, os.path.join(ROOT, "tools"))
from trial.ellipses import draw_stiffness, ellipse_points  # noqa: E402,F401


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


def plot(res, out, title=None):
    k_c = None if any(v is None for v in res["k_c"]) else res["k_c"]
    fig, ax = plt.subplots(figsize=(6, 6))
    draw_stiffness(ax, res["kcd"], k_c, res["hand"], res["elbow"], res["rho"], res["mu"])
    q, qu, k = res["q"], res["q_urdf"], res["k_qi"]
    ax.set_title(title or (f"q = [{q[0]:.2f}, {q[1]:.2f}] (URDF [{qu[0]:.2f}, {qu[1]:.2f}]), "
                           f"K_qi = diag({k[0]:.2f}, {k[1]:.2f})\n{res['method']} method, "
                           f"{res['norm']} cost {res['cost']:.3g}, status {res['status']}"),
                 fontsize=9)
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
