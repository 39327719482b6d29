"""The E0 invariant-ellipsoid α search as a user would write it with CVXPY + Clarabel
(docs/math.md §4): for fixed α the SDP  max s  s.t.  P ⪰ sI  and, at every vertex,
[[A_jᵀP + PA_j + αP, PB], [BᵀP, −α/w̄²]] ⪯ 0  (α a CVXPY Parameter); α by golden section on
log α over [α_max·1e-3, α_max(1 − 1e-6)], α_max = 2 min_j min_i −Re λ_i(A_j); the bound is
‖e‖ ≤ 1/sqrt(λ_min(P)).

Prints one JSON line: bound, alpha, solves, and the in-process search times of `--repeat` runs.
"""

import argparse
import json
import math
import sys
import time

import cvxpy as cp
import numpy as np

from common import e0_vertices, golden_maximize

BOUND_FLAT = 1e-3


def search(verts, w_bar, steps=24):
    amax = 2 * min(min(-np.linalg.eigvals(a).real) for a in verts)
    alpha = cp.Parameter(pos=True, value=amax / 2)
    inv_w2 = 1.0 / (w_bar * w_bar)
    P = cp.Variable((3, 3), symmetric=True)
    s = cp.Variable()
    b = np.array([[0.0], [1.0], [0.0]])
    cons = [P - s * np.eye(3) >> 0]
    for a in verts:
        top = a.T @ P + P @ a + alpha * P
        m = cp.bmat([[top, P @ b], [b.T @ P, cp.reshape(-alpha * inv_w2, (1, 1), order="C")]])
        cons.append(-m >> 0)
    prob = cp.Problem(cp.Maximize(s), cons)
    best = [math.inf, None]
    solves = 0

    def f(log_a):
        nonlocal solves
        alpha.value = math.exp(log_a)
        prob.solve(solver=cp.CLARABEL)
        solves += 1
        if prob.status != "optimal":
            return -math.inf
        p = (P.value + P.value.T) / 2
        lmin = np.linalg.eigvalsh(p)[0]
        if lmin <= 0:
            return -math.inf
        bound = 1 / math.sqrt(lmin)
        if bound < best[0]:
            best[:] = [bound, alpha.value]
        return -bound

    def stop(bracket, interior, values):
        bv = max(values)
        worst = min(interior)
        return (bracket[1] - bracket[0]) < 1e-4 or (bv - worst) <= BOUND_FLAT * (-bv)

    top = amax * (1 - 1e-6)
    lo = amax * 1e-3
    golden_maximize(math.log(lo), math.log(top), steps, f, stop)
    return best[0], best[1], solves


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--box", default="0.6,0.6,0.0,0.1", help="mu,m_v,m_omega,m_sigma")
    ap.add_argument("--repeat", type=int, default=1)
    a = ap.parse_args()
    box = [float(x) for x in a.box.split(",")]
    verts = e0_vertices(*box)
    w_bar = box[1] * box[3]
    times = []
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        bound, alpha, solves = search(verts, w_bar)
        times.append(time.perf_counter() - t0)
    json.dump({"bound": bound, "alpha": alpha, "solves": solves, "times": times}, sys.stdout)
    print()


if __name__ == "__main__":
    main()
