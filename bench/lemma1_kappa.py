"""The E0 Lemma 1 κ search as a user would write it with CVXPY + Clarabel (docs/math.md §3):
existence SDP (P ⪰ I, A_jᵀP + PA_j ⪯ −I, min t with P ⪯ tI), then golden section on log κ
over [0, ln κ0 + ln 1e3] of  max c3  s.t.  I ⪯ P ⪯ κI,  A_jᵀP + PA_j ⪯ −c3 I  (κ a CVXPY
Parameter, so the problem is compiled once), ρ = c3/(2 c2)·sqrt(c1/c2) from the eigenvalues.

Prints one JSON line: rho, solves, and the in-process search times (seconds) of `--repeat` runs.
"""

import argparse
import json
import math
import sys
import time

import cvxpy as cp
import numpy as np

from common import e0_vertices, golden_maximize

KAPPA_FLAT = 1e-5


def rho_of(p, verts):
    ev = np.linalg.eigvalsh(p)
    c1, c2 = ev[0], ev[-1]
    c3 = min(np.linalg.eigvalsh(-(a.T @ p + p @ a))[0] for a in verts)
    if c1 > 0 and c3 > 0:
        return c3 / (2 * c2) * math.sqrt(c1 / c2)
    return -math.inf


def search(verts, kappa_steps=14):
    eye = np.eye(3)
    # 1. existence
    P = cp.Variable((3, 3), symmetric=True)
    t = cp.Variable()
    cons = [P - eye >> 0, t * eye - P >> 0]
    cons += [-(a.T @ P + P @ a) - eye >> 0 for a in verts]
    prob = cp.Problem(cp.Minimize(t), cons)
    prob.solve(solver=cp.CLARABEL)
    if prob.status not in ("optimal", "optimal_inaccurate"):
        raise SystemExit(f"existence SDP: {prob.status}")
    solves = 1
    kappa0 = max(float(t.value), 1.0)
    best = [rho_of((P.value + P.value.T) / 2, verts)]

    # 2. quality, κ as a parameter
    kappa = cp.Parameter(nonneg=True, value=kappa0)
    Q = cp.Variable((3, 3), symmetric=True)
    c3 = cp.Variable()
    qcons = [Q - eye >> 0, kappa * eye - Q >> 0]
    qcons += [-(a.T @ Q + Q @ a) - c3 * eye >> 0 for a in verts]
    qprob = cp.Problem(cp.Maximize(c3), qcons)

    def f(log_k):
        nonlocal solves
        kappa.value = math.exp(log_k)
        qprob.solve(solver=cp.CLARABEL)
        solves += 1
        if qprob.status not in ("optimal", "optimal_inaccurate"):
            return -math.inf
        r = rho_of((Q.value + Q.value.T) / 2, verts)
        best[0] = max(best[0], r)
        return r

    def stop(_bracket, _interior, values):
        last = values[-4:]
        mn, mx = min(last), max(last)
        return len(last) == 4 and math.isfinite(mn) and mx - mn <= KAPPA_FLAT * abs(mx)

    golden_maximize(0.0, math.log(kappa0) + math.log(1e3), kappa_steps, f, stop)
    return best[0], solves


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--box", default="0.1,0.6,0.7,0.1", help="mu,m_v,m_omega,m_sigma")
    ap.add_argument("--repeat", type=int, default=1)
    a = ap.parse_args()
    box = [float(x) for x in a.box.split(",")]
    verts = e0_vertices(*box)
    times = []
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        rho, solves = search(verts)
        times.append(time.perf_counter() - t0)
    json.dump({"rho": rho, "solves": solves, "times": times}, sys.stdout)
    print()


if __name__ == "__main__":
    main()
