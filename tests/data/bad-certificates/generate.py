#!/usr/bin/env python3
"""Generates the hostile certificate corpus of issue 10 (Python 3, standard library only).

Run from the repository root:

    python3 tests/data/bad-certificates/generate.py

Every case starts from a committed certificate in certificates/ (so the corpus tracks the
schema: regenerate after a format change) and changes one thing. manifest.json lists, per
file, the exit code `slipcert verify` must give and a piece of its one-line reason:

* exit 1 ("the answer is no"): a claim made false; `reason` is in the first FAIL line;
* exit 0: a change that keeps every claim true (a weaker claim, an informational field,
  another order of the vertex list); `reason` is in the last line ("valid");
* exit 2 (malformed input): `reason` is in the single stderr line.

The test `hostile::bad_certificate_corpus` (tests/cli/hostile.rs) runs all of them, with a
time bound per file, and adds the cases too large to commit (a file over the read limit).
"""

import copy
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))


def load(name):
    with open(os.path.join(ROOT, "certificates", name), encoding="utf-8") as f:
        return json.load(f)


def member(doc, method):
    return copy.deepcopy(next(c for c in doc["certificates"] if c["method"] == method))


L1_E0 = load("e0-lemma1-admissible-mv0.6-msigma0.005.json")  # admissible: states u_b, basin
L1_E0_NOT = load("e0-lemma1-sim2-box.json")  # not admissible: u_b and basin_radius null
BOTH_E0 = load("e0-both-straight-v0.6-msigma0.1.json")
BOTH_E1 = load("e1-both-straight-v0.6-msigma0.05.json")
INFEASIBLE = load("e0-lemma1-infeasible-paper-box-msigma1.json")
SHELL = load("shell-quadratic-straight-v0.6-msigma0.08.json")
ELL_E0 = member(BOTH_E0, "ellipsoid")
ELL_E1 = member(BOTH_E1, "ellipsoid")
L1_E1 = member(BOTH_E1, "lemma1")

cases = []  # (file name, bytes, exit, reason, what)


def text(doc, pretty=False):
    """Compact JSON (the corpus stays small); pretty for the cases edited as text."""
    if pretty:
        return (json.dumps(doc, indent=2, ensure_ascii=False) + "\n").encode("utf-8")
    return (json.dumps(doc, ensure_ascii=False, separators=(",", ":")) + "\n").encode("utf-8")


def add(name, data, code, reason, what):
    if isinstance(data, (dict, list)):
        data = text(data)
    elif isinstance(data, str):
        data = data.encode("utf-8")
    cases.append((name, data, code, reason, what))


def tamper(base, name, code, reason, what, edit):
    doc = copy.deepcopy(base)
    edit(doc)
    add(name, doc, code, reason, what)


def setitem(path, value):
    def edit(doc):
        d = doc
        for k in path[:-1]:
            d = d[k]
        d[path[-1]] = value(d[path[-1]]) if callable(value) else value

    return edit


# ---- Lemma 1 (E0 single file, E1 member): every claim key made false ------------------------
for tag, base in [("e0", L1_E0), ("e1", L1_E1)]:
    t = lambda n, c, r, w, e: tamper(base, f"lemma1-{tag}-{n}.json", c, r, w, e)
    t("p-asymmetric", 1, "P is symmetric", "P[0][1] changed, P[1][0] not",
      lambda d: d["p"][0].__setitem__(1, d["p"][0][1] * 1.5 + 1.0))
    t("c1-inflated", 1, "c1 I ≺ P", "c1 above λ_min(P)", setitem(["c1"], lambda x: x * 1.5))
    t("c2-deflated", 1, "P ≺ c2 I", "c2 below λ_max(P)", setitem(["c2"], lambda x: x * 0.5))
    t("c3-inflated", 1, "LMI", "c3 above what the vertex LMIs give", setitem(["c3"], lambda x: x * 2.0))
    t("c4-deflated", 1, "c4 ≥ 2 c2", "c4 below 2 c2", setitem(["c4"], lambda x: x * 0.9))
    t("rho-inflated", 1, "rho ≤ (c3/c4)·sqrt(c1/c2)", "rho above its formula", setitem(["rho"], lambda x: x * 1.01))
    t("delta-deflated", 1, "delta ≥ M_v·M_σ", "delta below M_v·M_σ", setitem(["delta"], lambda x: x * 0.5))
    t("delta-max-inflated", 1, "delta_max ≤ rho·beta·d", "delta_max above rho·beta·d",
      setitem(["delta_max"], lambda x: x * 1.01))
    t("delta-max-negative", 1, "delta_max > 0", "a negative delta_max", setitem(["delta_max"], lambda x: -x))
    if base["admissible"]:
        t("u-b-deflated", 1, "u_b ≥ M_v·M_σ/(rho·beta)", "u_b below δ/(ρβ)", setitem(["u_b"], lambda x: x * 0.5))
        t("u-b-zero", 1, "u_b > 0, or u_b = 0 with M_v·M_σ = 0", "u_b = 0 with slip", setitem(["u_b"], 0.0))
        t("basin-inflated", 1, "basin_radius ≤ sqrt(c1/c2)·d", "basin above sqrt(c1/c2) d",
          setitem(["basin_radius"], lambda x: x * 1.01))
        t("basin-negative", 1, "basin_radius > 0", "a negative basin radius",
          setitem(["basin_radius"], lambda x: -x))
        t("u-b-null", 2, "states u_b and basin_radius", "admissible, u_b null", setitem(["u_b"], None))
        t("admissible-false", 0, "valid", "admissible dropped with u_b and basin (weaker)",
          lambda d: d.update(admissible=False, u_b=None, basin_radius=None))
    else:
        t("admissible-true", 2, "states u_b and basin_radius", "admissible claimed, no bound stated",
          setitem(["admissible"], True))
        t("admissible-true-with-bounds", 1, "admissible: M_v·M_σ < rho·beta·d",
          "admissible claimed where δ ≥ ρβd, with u_b and basin",
          lambda d: d.update(admissible=True, u_b=2 * d["delta"] / (d["rho"] * d["beta"]),
                             basin_radius=1e-3))
        t("u-b-stated", 2, "null when admissible is false", "a u_b where Lemma 1 promises none",
          setitem(["u_b"], 25.0))
    t("decay-inflated", 1, "decay_rate ≤ (1 − beta)·c3/(2 c2)", "decay rate above its formula",
      setitem(["decay_rate"], lambda x: x * 1.01))
    t("decay-negative", 1, "decay_rate > 0", "a negative decay rate", setitem(["decay_rate"], lambda x: -x))
    t("beta-deflated", 1, "delta_max ≤ rho·beta·d", "beta lowered under the stated delta_max",
      setitem(["beta"], lambda x: x * 0.5))
    # E1: the stated intervals no longer contain the parameters' ranges, checked first
    t("box-widened", 1, "listed vertex matrices" if tag == "e0" else "sigma lower end",
      "M_σ raised: other vertices", setitem(["box", "m_sigma"], lambda x: x * 2.0))
    t("delta-max-deflated", 0, "valid", "delta_max halved (weaker)", setitem(["delta_max"], lambda x: x / 2))
    t("gains-changed", 1, "listed vertex matrices" if tag == "e0" else "omega lower end",
      "k2 changed: other vertices",
      setitem(["gains", "k2"], lambda x: x + 1.0))
    t("vertex-changed", 1, "listed vertex matrices", "one listed vertex entry changed",
      lambda d: d["vertices"][0][0].__setitem__(0, d["vertices"][0][0][0] - 0.5))
    t("validity-false", 1, "validity label of embedding", "validity label swapped",
      setitem(["validity"], "nonlinear" if tag == "e0" else "local"))
    # ... and changes that keep every claim true
    t("weaker-bounds", 0, "valid", "u_b larger, basin/decay/delta_max smaller (weaker claims)",
      lambda d: d.update(u_b=d["u_b"] and d["u_b"] * 2, basin_radius=d["basin_radius"] and d["basin_radius"] / 2,
                         decay_rate=d["decay_rate"] / 2, delta_max=d["delta_max"] / 2))
    t("vertices-reordered", 0, "valid", "vertex list reversed, 0.0 written -0.0",
      lambda d: d.update(vertices=[[[(-0.0 if x == 0 else x) for x in r] for r in m]
                                   for m in reversed(d["vertices"])]))
    t("informational-changed", 0, "valid", "margins, solver and tool_version (informational)",
      lambda d: (d["margins"].update(backoff=0.5), d["solver"].update(iterations=1, solves=1,
                 status="whatever"), d.update(tool_version="9.9.9")))

# E0 Lemma 1 domain: a smaller ball breaks delta_max and the basin
tamper(L1_E0, "lemma1-e0-domain-shrunk.json", 1, "delta_max ≤ rho·beta·d", "domain d halved",
       setitem(["domain", "ball"], lambda x: x / 2))
# E1 Lemma 1: the model's intervals must contain the parameters' ranges over the domain
tamper(L1_E1, "lemma1-e1-interval-shrunk.json", 1, "omega lower end", "an omega interval too narrow",
       lambda d: d["model"]["intervals"].__setitem__("omega", [x / 2 for x in d["model"]["intervals"]["omega"]]))
tamper(L1_E1, "lemma1-e1-domain-grown.json", 1, "lower end", "domain grown past the intervals",
       setitem(["domain", "box"], lambda b: [x * 2 for x in b]))

# ---- ellipsoids (E0 and E1) ---------------------------------------------------------------------
for tag, base in [("e0", ELL_E0), ("e1", ELL_E1)]:
    t = lambda n, c, r, w, e: tamper(base, f"ellipsoid-{tag}-{n}.json", c, r, w, e)
    t("p-asymmetric", 1, "P is symmetric", "P[0][2] changed, P[2][0] not",
      lambda d: d["p"][0].__setitem__(2, d["p"][0][2] + 1.0))
    t("p-shrunk", 1, "P ≻ I/radius²", "P halved: the ellipsoid grows past the radius",
      setitem(["p"], lambda p: [[x * 0.5 for x in r] for r in p]))
    t("alpha-inflated", 1, "LMI", "alpha tripled", setitem(["alpha"], lambda x: x * 3))
    t("alpha-negative", 1, "alpha > 0", "a negative decay rate", setitem(["alpha"], lambda x: -x))
    t("w-bar-deflated", 1, "w_bar ≥ M_v·M_σ", "w_bar below M_v·M_σ", setitem(["w_bar"], lambda x: x * 0.5))
    t("radius-deflated", 1, "P ≻ I/radius²", "radius halved", setitem(["radius"], lambda x: x * 0.5))
    t("radius-negative", 1, "radius > 0", "a negative radius", setitem(["radius"], lambda x: -x))
    t("component-bound-deflated", 1, "component_bounds[1]² ≥ (P⁻¹)_11", "|e2| bound halved",
      lambda d: d["component_bounds"].__setitem__(1, d["component_bounds"][1] * 0.5))
    t("component-bounds-negated", 1, "component_bounds[0] > 0", "every component bound negated",
      setitem(["component_bounds"], lambda b: [-x for x in b]))
    t("box-widened", 1, "listed vertex matrices" if tag == "e0" else "sigma lower end",
      "M_σ raised", setitem(["box", "m_sigma"], lambda x: x * 2.0))
    t("weaker-bounds", 0, "valid", "radius and component bounds doubled (weaker claims)",
      lambda d: d.update(radius=d["radius"] * 2, component_bounds=[x * 2 for x in d["component_bounds"]]))
    t("informational-changed", 0, "valid", "objective, backoff and solver (informational)",
      lambda d: (d.update(objective="e2", backoff=0.25), d["solver"].update(iterations=7)))
    t("vertices-reordered", 0, "valid", "vertex list reversed",
      setitem(["vertices"], lambda v: list(reversed(v))))
tamper(ELL_E1, "ellipsoid-e1-basin-inflated.json", 1, "basin inside the domain",
       "basin_gamma doubled: the basin leaves the domain", setitem(["basin_gamma"], lambda g: g * 2))
tamper(ELL_E1, "ellipsoid-e1-basin-below-one.json", 1, "basin_gamma ≥ 1", "basin_gamma below 1",
       setitem(["basin_gamma"], 0.5))
tamper(ELL_E1, "ellipsoid-e1-basin-smaller.json", 0, "valid", "basin_gamma lowered towards 1 (weaker)",
       setitem(["basin_gamma"], lambda g: (1 + g) / 2))
tamper(ELL_E1, "ellipsoid-e1-no-model.json", 2, "needs its model", "E1 without its model",
       lambda d: d.pop("model"))
tamper(ELL_E0, "ellipsoid-e0-with-domain.json", 2, "an E0 ellipsoid certificate has domain",
       "E0 ellipsoid with a box domain", setitem(["domain"], {"box": [1.0, 1.0, 1.0]}))

# ---- proofs that no Lemma 1 certificate exists --------------------------------------------------
t = lambda n, c, r, w, e: tamper(INFEASIBLE, f"infeasibility-{n}.json", c, r, w, e)
t("z-negative", 1, "Z_1 ⪰ 0", "Z_1's diagonal negated",
  lambda d: [d["z"][0][i].__setitem__(i, -abs(d["z"][0][i][i]) - 1.0) for i in range(3)])
t("z-asymmetric", 1, "Z_1 is symmetric", "Z_1[0][1] changed",
  lambda d: d["z"][0][0].__setitem__(1, d["z"][0][0][1] + 1.0))
t("z-missing", 1, "one multiplier Z_j per vertex", "one multiplier dropped", lambda d: d["z"].pop())
t("z-zero", 1, "tr Z_0 + Σ_j tr Z_j > 0", "every multiplier zero",
  setitem(["z"], lambda z: [[[0.0] * 3 for _ in range(3)] for _ in z]))
t("box-narrowed", 1, "listed vertex matrices", "M_σ lowered: other vertices",
  setitem(["box", "m_sigma"], lambda x: x / 2))
t("scaled", 0, "valid", "every Z_j doubled (the proof is homogeneous)",
  setitem(["z"], lambda z: [[[x * 2 for x in r] for r in m] for m in z]))
t("reordered", 0, "valid", "vertices and their Z_j reversed together",
  lambda d: d.update(vertices=list(reversed(d["vertices"])), z=list(reversed(d["z"]))))
t("ray-changed", 0, "valid", "ray statistics (informational)",
  lambda d: d["ray"].update(trace=1.0, residual=0.5))

# ---- shell certificates --------------------------------------------------------------------------
t = lambda n, c, r, w, e: tamper(SHELL, f"shell-{n}.json", c, r, w, e)
t("alpha-inflated", 1, "psi", "alpha ×1.3: a counterexample", setitem(["alpha"], lambda x: x * 1.3))
t("gamma-b-inflated", 1, "boundary of R", "gamma_b ×1.5: V ≤ γ_b reaches ∂R",
  setitem(["gamma_b"], lambda x: x * 1.5))
t("gamma-b-below-one", 1, "gamma_b > 1", "gamma_b = 0.5", setitem(["gamma_b"], 0.5))
t("radius-deflated", 1, "radius ≥ sound bound", "radius ×0.9", setitem(["radius"], lambda x: x * 0.9))
t("component-bound-deflated", 1, "component_bounds[2] ≥ sound bound", "|e3| bound halved",
  lambda d: d["component_bounds"].__setitem__(2, d["component_bounds"][2] * 0.5))
t("w-bar-deflated", 1, "w_bar ≥ M_v·M_σ", "w_bar halved", setitem(["w_bar"], lambda x: x * 0.5))
t("p-asymmetric", 1, "P is symmetric", "P[0][1] changed",
  lambda d: d["p"][0].__setitem__(1, d["p"][0][1] + 1.0))
t("region-negative", 1, "region half-widths > 0", "a negative half-width",
  lambda d: d["region"].__setitem__(0, -d["region"][0]))
t("budget-exhausted", 1, "not verified (budget)", "verify_max_cells = 10",
  setitem(["proof", "verify_max_cells"], 10))
t("embedding-e0", 1, "validity label of embedding e0", "embedding e0 (no polytope was used)",
  setitem(["embedding"], "e0"))
t("weaker-bounds", 0, "valid", "radius and component bounds doubled",
  lambda d: d.update(radius=d["radius"] * 2, component_bounds=[x * 2 for x in d["component_bounds"]]))
t("informational-changed", 0, "valid", "proof statistics (informational)",
  lambda d: d["proof"].update(cells=1, region_cells=1, bound_cells=1, margin=-1.0, time_s=99.0))
t("budget-uncapped", 2, "exceeds the limit 500000", "verify_max_cells = 20 million (64 s, 830 MB)",
  setitem(["proof", "verify_max_cells"], 20000000))
t("tolerance-zero", 2, "bound_tolerance", "bound_tolerance = 0", setitem(["proof", "bound_tolerance"], 0.0))
t("tolerance-tiny", 2, "violates the rule 1e-4 <= bound_tolerance < 1", "bound_tolerance = 1e-9 (7.5 s)",
  setitem(["proof", "bound_tolerance"], 1e-9))
t("alpha-lowered-still-true", 0, "valid",
  "alpha ×0.9: a weaker claim (on the shell V ≥ 1, so a smaller α(V − 1) only lowers ψ)",
  setitem(["alpha"], lambda x: x * 0.9))
t("p-wrong-shape", 2, "must be", "P of the wrong size", lambda d: d["p"].pop())
# found by fuzz/ (fuzz/findings/): one huge entry of P makes the shell a slab ~1e-9 thin, which
# the cells' centres never hit: the proof split until its budget was spent ("not verified
# (budget)", 13 s before the sublevel bounds were skipped after a failed claim); the probes of
# the branch and bound now find a point of the slab with ψ > 0 at once ("refuted")
def huge_p11(d):
    d["p"][1][1] = 1.07e17
    d["proof"]["verify_max_cells"] = 50000
t("p-entry-huge-budget-spent", 1, "refuted (violated at a point",
  "P[1][1] = 1.07e17 (fuzz finding), budget 50,000 cells: the thin shell is refuted by a probe "
  "(it spent the budget before the probes)", huge_p11)

# ---- sets ----------------------------------------------------------------------------------------
s = copy.deepcopy(BOTH_E0)
s["admissible"] = True
add("set-extra-key.json", s, 2, "unknown key `admissible` in a certificate set", "a claim next to the list")
s = copy.deepcopy(BOTH_E0)
s["certificates"][1]["radius"] *= 0.5
add("set-one-false.json", s, 1, "P ≻ I/radius²", "second member's radius halved")
add("set-empty.json", {"schema": BOTH_E0["schema"], "certificates": []}, 2, "empty `certificates` list", "no member")
add("set-not-a-list.json", {"schema": BOTH_E0["schema"], "certificates": {}}, 2, "must be a list", "an object")
s = copy.deepcopy(BOTH_E0)
s["certificates"][0]["schema"] = "slipcert-certificate/3"
add("set-member-future-schema.json", s, 2, "unsupported schema", "a member of a future schema")
s = copy.deepcopy(BOTH_E0)
s["certificates"] = s["certificates"] * 3
add("set-repeated.json", s, 0, "valid", "the same members three times")

# ---- the format -----------------------------------------------------------------------------------
single = text(L1_E0_NOT, pretty=True).decode("utf-8")
add("duplicate-key-top.json", single.replace('"admissible": false,', '"admissible": true,\n  "admissible": false,', 1),
    2, "duplicate key `admissible`", "admissible twice (serde_json kept the last)")
add("duplicate-key-nested.json", single.replace('"m_sigma": 0.1', '"m_sigma": 0.2,\n    "m_sigma": 0.1', 1),
    2, "duplicate key `m_sigma`", "m_sigma twice inside box")
add("duplicate-key-set.json", text(BOTH_E0, pretty=True).decode("utf-8").replace('"schema"', '"schema": "x",\n  "schema"', 1),
    2, "duplicate key `schema`", "schema twice at the top of a set")
tamper(L1_E0, "unknown-key-top.json", 2, "unknown field `ultimate_bound`", "an unread claim key",
       setitem(["ultimate_bound"], 0.001))
tamper(L1_E0, "unknown-key-nested.json", 2, "unknown field `k4`", "gains.k4", setitem(["gains", "k4"], 1.0))
tamper(L1_E1, "unknown-interval.json", 2, "not a parameter of factorization", "model.intervals.zeta",
       lambda d: d["model"]["intervals"].__setitem__("zeta", [0.0, 1.0]))
tamper(L1_E0, "future-schema.json", 2, "unsupported schema", "slipcert-certificate/3",
       setitem(["schema"], "slipcert-certificate/3"))
tamper(L1_E0, "schema-missing.json", 2, "missing string field `schema`", "no schema", lambda d: d.pop("schema"))
tamper(L1_E0, "schema-not-string.json", 2, "missing string field `schema`", "schema 2", setitem(["schema"], 2))
tamper(L1_E0, "method-unknown.json", 2, "lemma2", "method lemma2", setitem(["method"], "lemma2"))
tamper(L1_E0, "embedding-unknown.json", 2, "e7", "embedding e7", setitem(["embedding"], "e7"))
tamper(L1_E0, "field-mistyped.json", 2, "invalid type", "beta a string", setitem(["beta"], "0.9"))
tamper(L1_E0, "field-missing.json", 2, "missing field `rho`", "no rho", lambda d: d.pop("rho"))
tamper(L1_E0, "beta-out-of-range.json", 2, "0 < beta < 1", "beta = 1.5", setitem(["beta"], 1.5))
tamper(L1_E0, "gain-negative.json", 2, "k2", "k2 = -22", setitem(["gains", "k2"], -22.0))
add("denormal-entry.json", single.replace('"beta": 0.9', '"beta": 5e-324', 1), 2,
    "magnitude in [1e-100, 1e100]", "a denormal (1074-bit rational)")
tamper(L1_E0, "huge-entry.json", 2, "magnitude in [1e-100, 1e100]", "c2 = 1e308", setitem(["c2"], 1e308))
add("number-overflow.json", single.replace('"beta": 0.9', '"beta": 1e400', 1), 2, "number out of range", "1e400")
add("nan-literal.json", single.replace('"beta": 0.9', '"beta": NaN', 1), 2, "malformed certificate", "NaN")
add("truncated.json", single[: len(single) // 2], 2, "EOF", "cut in the middle")
add("empty.json", "", 2, "EOF", "an empty file")
add("not-json.json", "certificate: yes\n", 2, "malformed certificate", "YAML")
add("non-utf8.json", single.encode("utf-8").replace(b'"fierro-lewis"', b'"fierro\xff-lewis"', 1), 2,
    "not UTF-8", "a 0xff byte in a string")
add("deep-nesting.json", "[" * 10000 + "]" * 10000, 2, "recursion limit", "10000 nested arrays")
add("deep-nesting-in-field.json", single.replace('"beta": 0.9', '"beta": ' + "[" * 1000 + "]" * 1000, 1), 2,
    "recursion limit", "1000 nested arrays as a claim")

# The 2.7 KB E1 certificate of issue 10 (64 vertices, entries 5e-324 … 1e308, every LMI failing:
# 15 s), and the same shape within the magnitude rule (it must still finish fast).
stall = copy.deepcopy(L1_E1)
stall["model"] = {"factorization": "moved-k3",
                  "intervals": {k: [-1e308, 1e308] for k in ["v", "omega", "sigma", "omega1", "s", "r1"]}}
stall["p"] = [[1e308, 5e-324, 1e-300], [5e-324, 1e300, 3e-310], [1e-300, 3e-310, 7e307]]
stall.update(c1=5e-324, c2=1.5e308, c3=1e300, vertices=[])
add("stall-e1-64-vertices.json", stall, 2, "magnitude in [1e-100, 1e100]", "issue 10's 15 s stall")
stall = copy.deepcopy(L1_E1)
stall["model"] = {"factorization": "moved-k3",
                  "intervals": {k: [-1e100, 1e100] for k in ["v", "omega", "sigma", "omega1", "s", "r1"]}}
stall["p"] = [[1e100, 1e-100, 3e-99], [1e-100, 7e99, 3.3e-100], [3e-99, 3.3e-100, 7.7e99]]
stall.update(c1=1.1e-100, c2=9e99, c3=1e100, vertices=[])
add("stall-e1-64-vertices-in-range.json", stall, 1, "listed vertex matrices",
    "64 vertices, every LMI failing, magnitudes at the limits")
add("stall-e1-in-range-x3.json", {"schema": BOTH_E1["schema"], "certificates": [stall, stall, stall]}, 1,
    "listed vertex matrices", "three of them in one set")


def main():
    # an optional folder argument writes the corpus there (the test compares it with the
    # committed one); by default the corpus is rewritten in place
    out = sys.argv[1] if len(sys.argv) > 1 else HERE
    os.makedirs(out, exist_ok=True)
    keep = {"generate.py"}
    for f in os.listdir(out):
        if f not in keep:
            os.remove(os.path.join(out, f))
    names = set()
    manifest = []
    for name, data, code, reason, what in cases:
        assert name not in names, name
        names.add(name)
        with open(os.path.join(out, name), "wb") as f:
            f.write(data)
        manifest.append({"file": name, "exit": code, "reason": reason, "what": what})
    with open(os.path.join(out, "manifest.json"), "w", encoding="utf-8") as f:
        json.dump(manifest, f, indent=1, ensure_ascii=False)
        f.write("\n")
    print(f"wrote {len(manifest)} cases to {out}", file=sys.stderr)


if __name__ == "__main__":
    main()
