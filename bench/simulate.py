"""The paper's five simulations (Table 1; src/sim/scenario.rs) as a user would write them with
SciPy: the six-state closed loop (reference unicycle, robot with lateral slip, Fierro–Lewis
law), `solve_ivp(method="DOP853", rtol=atol=1e-12)` between the breakpoints of the reference
(18) (5, 20, 25, ..., 50 s), each piece with its own formula, to t = 800 s.

Prints one JSON line per scenario: e(800), steps (rhs evaluations) and the in-process times.
"""

import argparse
import json
import math
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

from common import K1, K2, K3

PI = math.pi
BREAKS = [5.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0]


def paper18(t, piece):
    if piece == 0:
        return 0.1 + 0.25 * (1 - math.cos(PI * t / 5)), 0.0
    if piece in (1, 8):
        return 0.6, 0.0
    if piece in (2, 7):
        return 0.1 + 0.25 * (1 + math.cos(PI * t / 5)), 0.0
    bump = 1 - math.cos(2 * PI * t / 5)
    w = 0.1 * PI * bump
    return 0.1 + 0.15 * PI * bump, (-w if piece in (3, 5) else w)


def sinc_slip(t):
    x = PI * (t - 35.0)
    return -2.8 * math.exp(-0.03 * t) * (1.0 if x == 0 else math.sin(x) / x)


SCENARIOS = {
    "I": ("paper18", sinc_slip),
    "II": ("paper18", 0.1),
    "III": ("paper18", 0.5),
    "IV": ("paper18", 1.0),
    "V": ("line", 0.5),
}


def error(y):
    dx, dy = y[0] - y[3], y[1] - y[4]
    s, c = math.sin(y[5]), math.cos(y[5])
    return [c * dx + s * dy, -s * dx + c * dy, y[2] - y[5]]


def run(name, t_end=800.0):
    ref, slip = SCENARIOS[name]
    y = np.array([0.0, 0.0, 0.0, 0.5, -0.75, -PI / 6])
    knots = [0.0] + (BREAKS if ref == "paper18" else []) + [t_end]
    nfev = 0
    for piece, (a, b) in enumerate(zip(knots[:-1], knots[1:])):
        if ref == "paper18":
            inputs = lambda t, p=piece: paper18(t, p)
        else:
            inputs = lambda t: (0.3, 0.0)
        sig = slip if callable(slip) else (lambda t, s=slip: s)

        def rhs(t, q):
            v_ref, w_ref = inputs(t)
            e1, e2, e3 = error(q)
            v_x = v_ref + K1 * e1
            om = w_ref + K2 * e2 * v_ref + K3 * e3
            sg = sig(t)
            cr, sr = math.cos(q[2]), math.sin(q[2])
            cp_, sp = math.cos(q[5]), math.sin(q[5])
            return [v_ref * cr, v_ref * sr, w_ref,
                    v_x * (cp_ - sg * sp), v_x * (sp + sg * cp_), om]

        sol = solve_ivp(rhs, (a, b), y, method="DOP853", rtol=1e-12, atol=1e-12)
        if sol.status != 0:
            raise SystemExit(f"{name}: solve_ivp failed on [{a}, {b}]: {sol.message}")
        nfev += sol.nfev
        y = sol.y[:, -1]
    return error(y), nfev


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenario", action="append", help="I..V (repeatable; default all)")
    ap.add_argument("--repeat", type=int, default=1)
    a = ap.parse_args()
    for name in a.scenario or list(SCENARIOS):
        times = []
        for _ in range(a.repeat):
            t0 = time.perf_counter()
            e, nfev = run(name)
            times.append(time.perf_counter() - t0)
        json.dump({"scenario": name, "e800": e, "nfev": nfev, "times": times}, sys.stdout)
        print()


if __name__ == "__main__":
    main()
