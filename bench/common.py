"""Shared pieces of the peer scripts: the E0 vertices (docs/math.md §2), golden section."""

import itertools
import math

import numpy as np

K1, K2, K3 = 1.0, 22.0, 0.8  # the paper's gains


def e0_vertices(mu, m_v, m_omega, m_sigma, k=(K1, K2, K3)):
    """A(θ) of the linearization at the corners of Θ, repeated corners once."""
    k1, k2, k3 = k
    out = []
    seen = set()
    for v, w, s in itertools.product(
        sorted({mu, m_v}), sorted({-m_omega, m_omega}), sorted({-m_sigma, m_sigma})
    ):
        key = (v, w, s)
        if key in seen:
            continue
        seen.add(key)
        out.append(
            np.array(
                [[-k1, w, 0.0], [-k1 * s - w, 0.0, v], [0.0, -k2 * v, -k3]], dtype=float
            )
        )
    return out


def golden_maximize(lo, hi, steps, f, stop):
    """Golden section for the maximum of f on [lo, hi] (at most `steps` evaluations);
    `stop(bracket, interior, values)` ends it early. The same probe sequence as slipcert's."""
    g = 0.5 * (math.sqrt(5.0) - 1.0)
    x1 = hi - g * (hi - lo)
    x2 = lo + g * (hi - lo)
    f1, f2 = f(x1), f(x2)
    values = [f1, f2]
    while len(values) < steps:
        if stop((lo, hi), (f1, f2), values):
            break
        if f1 >= f2:
            hi, x2, f2 = x2, x1, f1
            x1 = hi - g * (hi - lo)
            f1 = f(x1)
            values.append(f1)
        else:
            lo, x1, f1 = x1, x2, f2
            x2 = lo + g * (hi - lo)
            f2 = f(x2)
            values.append(f2)
    return len(values)


def median(xs):
    s = sorted(xs)
    return s[len(s) // 2]
