#!/usr/bin/env python3
"""SciPy SLSQP multi-start baseline for the arm posture/stiffness problem (eq. 19).

The same problem as the C++ planner (host_sim/planner, README.md there): a 2R sagittal arm,
paper angle convention, hand on the wall x = mu z + rho (eq. 13), elbow behind it (eq. 16),
joint limits (eq. 15), eps <= k_qi <= k_qimax (eq. 18), series stiffness (eq. 17), cost = the
compliance-weighted Frobenius norm sqrt(tr(A W A^T)), A = C_C K_Cd - I, W = 2 C_Cd / tr(C_Cd).
Variables x = [q1, q2, u1, u2], u = k_qi / k_qimax; objective cost^2 with analytic gradient;
scipy.optimize.minimize(method="SLSQP") from several seeded random starts; each end point is
projected exactly onto the wall (as the C++ paper method does), re-checked, best feasible kept.

Reads problems in the planner-solve --batch JSONL format (fields rho, mu, kcd, and optionally
kqf, kqimax, kqimin, l1, l2, qlim; defaults = COMAN 2013 as in the C++ code) and writes one JSON
result per line: id, cost, feasible, q, k_qi, time_us (wall time of all starts, perf_counter).

    scipy_baseline.py --problems problems.jsonl --out scipy.jsonl [--starts 8] [--seed 1]
"""
import argparse
import json
import math
import sys
import time

import numpy as np
from scipy.optimize import minimize

# COMAN 2013 defaults, identical to host_sim/planner/src/arm2r.cpp and problem.hpp.
DELTA1 = math.atan2(0.015, 0.180)
DELTA2 = math.atan2(0.015, 0.220)
URDF_LIMITS = (-3.4034, 1.6581, -2.3562, 0.0)  # ShSag lo, hi, Elbj lo, hi
TOL_WALL, TOL_ELBOW, TOL_JOINT = 1e-6, 1e-9, 1e-9  # feasibility/Tolerances in feasibility.hpp


def paper_limits(urdf):
    """q = c - a (README.md): the URDF upper limit is the paper's lower limit."""
    c1, c2 = -math.pi / 2 + DELTA1, -(DELTA1 + DELTA2)
    return (c1 - urdf[1], c1 - urdf[0], c2 - urdf[3], c2 - urdf[2])


def spd_sqrt(k):
    s = math.sqrt(np.linalg.det(k))
    return (k + s * np.eye(2)) / math.sqrt(np.trace(k) + 2 * s)


def pair(v, default):
    if v is None:
        return np.array([default, default], float)
    v = np.atleast_1d(np.asarray(v, float))
    return np.array([v[0], v[0]]) if v.size == 1 else v[:2].copy()


class Problem:
    def __init__(self, d):
        self.id = d.get("id")
        self.rho, self.mu = float(d["rho"]), float(d.get("mu", 0.0))
        self.k = np.array(d["kcd"], float).reshape(2, 2)
        self.kqf = pair(d.get("kqf"), 120.0)
        self.kqimax = pair(d.get("kqimax"), 120.0)
        self.kqimin = pair(d.get("kqimin"), 1.0)
        self.l1, self.l2 = float(d.get("l1", 0.1806)), float(d.get("l2", 0.2205))
        q = d.get("qlim") or paper_limits(d.get("qlim_urdf") or URDF_LIMITS)
        self.qmin = np.array([q[0], q[2]])
        self.qmax = np.array([q[1], q[3]])
        self.length = self.l1 + self.l2
        # weighted Frobenius: ||M1 C - B||_F, M1 = sqrt(s) K^1/2, B = sqrt(s) K^-1/2
        cd = np.linalg.inv(self.k)
        rs = math.sqrt(2.0 / np.trace(cd))
        kh = spd_sqrt(self.k)
        self.m1 = rs * kh
        self.b = rs * np.linalg.inv(kh)
        self.lo = np.array([self.qmin[0], self.qmin[1], self.kqimin[0] / self.kqimax[0],
                            self.kqimin[1] / self.kqimax[1]])
        self.hi = np.array([self.qmax[0], self.qmax[1], 1.0, 1.0])

    def pose(self, q1, q2):
        e = np.array([self.l1 * math.cos(q1), self.l1 * math.sin(q1)])
        f = np.array([self.l2 * math.cos(q1 + q2), self.l2 * math.sin(q1 + q2)])
        return e, e + f

    def compliance(self, x):
        e, p = self.pose(x[0], x[1])
        j1 = np.array([-p[1], p[0]])
        j2 = np.array([-(p - e)[1], (p - e)[0]])
        kqi = x[2:4] * self.kqimax
        c = 1.0 / self.kqf + 1.0 / kqi  # eq. 17 in compliances
        return e, p, j1, j2, c, np.outer(j1, j1) * c[0] + np.outer(j2, j2) * c[1]

    def cost_sq(self, x):
        return float(np.sum((self.m1 @ self.compliance(x)[5] - self.b) ** 2))

    def cost_sq_grad(self, x):
        e, p, j1, j2, c, cc = self.compliance(x)
        r = self.m1 @ cc - self.b
        g = 2 * self.m1.T @ r
        g = 0.5 * (g + g.T)
        fore = p - e
        gj1, gj2 = g @ j1, g @ j2
        return np.array([
            -2 * (c[0] * gj1 @ p + c[1] * gj2 @ fore),
            -2 * (c[0] * gj1 @ fore + c[1] * gj2 @ fore),
            (j1 @ gj1) * (-1.0 / (x[2] ** 2 * self.kqimax[0])),
            (j2 @ gj2) * (-1.0 / (x[3] ** 2 * self.kqimax[1])),
        ])

    def wall(self, x):  # eq. 13 / L
        p = self.pose(x[0], x[1])[1]
        return (p[0] - self.mu * p[1] - self.rho) / self.length

    def wall_grad(self, x):
        e, p = self.pose(x[0], x[1])
        j1, j2 = np.array([-p[1], p[0]]), np.array([-(p - e)[1], (p - e)[0]])
        return np.array([j1[0] - self.mu * j1[1], j2[0] - self.mu * j2[1], 0, 0]) / self.length

    def elbow(self, x):  # eq. 16 / L, <= 0
        e = self.pose(x[0], x[1])[0]
        return (e[0] - self.mu * e[1] - self.rho) / self.length

    def elbow_grad(self, x):
        e = self.pose(x[0], x[1])[0]
        return np.array([-e[1] - self.mu * e[0], 0, 0, 0]) / self.length

    def wall_projections(self, x, max_move=0.05):
        """Exact projections of x onto the wall (eq. 13), as in the C++ paper method: keep q1
        and move the forearm, or keep q2 and turn the arm about the shoulder. SLSQP stops within
        its tolerance of the constraint; without this its cost would be compared at a slightly
        infeasible point (a few 1e-7 m off the wall lowers the cost by ~1e-6 relative)."""
        root = math.sqrt(1 + self.mu ** 2)
        n, t_dir, d = np.array([1, -self.mu]) / root, np.array([self.mu, 1]) / root, self.rho / root
        out = []
        e, p = self.pose(x[0], x[1])
        gap = d - n @ e
        if self.l2 ** 2 >= gap ** 2:
            for s in (1, -1):
                hand = e + gap * n + s * math.sqrt(self.l2 ** 2 - gap ** 2) * t_dir
                f = hand - e
                q2 = math.remainder(math.atan2(f[1], f[0]) - x[0], 2 * math.pi)
                if abs(q2 - x[1]) < max_move:
                    out.append(np.array([x[0], q2, x[2], x[3]]))
        r2 = p @ p - d * d
        if r2 >= 0:
            for s in (1, -1):
                target = d * n + s * math.sqrt(r2) * t_dir
                dq1 = math.remainder(math.atan2(target[1], target[0]) - math.atan2(p[1], p[0]),
                                     2 * math.pi)
                if abs(dq1) < max_move:
                    out.append(np.array([x[0] + dq1, x[1], x[2], x[3]]))
        return out

    def feasible(self, x):
        e, p = self.pose(x[0], x[1])
        return (abs(p[0] - self.mu * p[1] - self.rho) <= TOL_WALL
                and e[0] - self.mu * e[1] - self.rho <= TOL_ELBOW
                and np.all(x[:2] >= self.qmin - TOL_JOINT)
                and np.all(x[:2] <= self.qmax + TOL_JOINT)
                and np.all(x[2:] >= self.lo[2:] - 1e-12) and np.all(x[2:] <= 1 + 1e-12))


def solve(prob, starts, rng):
    cons = [{"type": "eq", "fun": prob.wall, "jac": prob.wall_grad},
            {"type": "ineq", "fun": lambda x: -prob.elbow(x), "jac": lambda x: -prob.elbow_grad(x)}]
    bounds = list(zip(prob.lo, prob.hi))
    best = None
    nfev = 0
    t0 = time.perf_counter()
    for _ in range(starts):
        x0 = prob.lo + rng.random(4) * (prob.hi - prob.lo)
        r = minimize(prob.cost_sq, x0, jac=prob.cost_sq_grad, method="SLSQP", bounds=bounds,
                     constraints=cons, options={"ftol": 1e-12, "maxiter": 300})
        nfev += r.nfev
        x = np.clip(r.x, prob.lo, prob.hi)
        cands = [y for y in prob.wall_projections(x) if prob.feasible(y)]
        if not cands and prob.feasible(x):
            cands = [x]
        for y in cands:
            f = prob.cost_sq(y)
            if best is None or f < best[0]:
                best = (f, y)
    t = (time.perf_counter() - t0) * 1e6
    if best is None:
        return {"id": prob.id, "feasible": False, "cost": None, "time_us": t, "evaluations": nfev}
    f, x = best
    return {"id": prob.id, "feasible": True, "cost": math.sqrt(max(f, 0.0)), "q": list(x[:2]),
            "k_qi": list(x[2:] * prob.kqimax), "time_us": t, "evaluations": nfev}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--problems", required=True, help="JSONL problems (planner-solve --batch)")
    ap.add_argument("--out", required=True, help="JSONL results")
    ap.add_argument("--starts", type=int, default=8, help="random starts per problem")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args(argv)
    rng = np.random.default_rng(a.seed)
    with open(a.problems) as fin, open(a.out, "w") as fout:
        for line in fin:
            if line.strip():
                fout.write(json.dumps(solve(Problem(json.loads(line)), a.starts, rng)) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
