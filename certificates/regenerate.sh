#!/usr/bin/env bash
# Regenerates every committed certificate. Run from the repository root:
#   bash certificates/regenerate.sh
# The files are byte-identical for the same slipcert version (--reproducible leaves the
# solve times out); the test suite re-verifies each of them exactly.
set -euo pipefail
cargo build --release --quiet
bin=target/release/slipcert
if [ -n "${CARGO_TARGET_DIR:-}" ]; then bin="$CARGO_TARGET_DIR/release/slipcert"; fi
out=certificates
# Issue 2's reference box: straight-ish driving at up to 0.6 m/s, |σ| ≤ 0.1.
"$bin" certify --mu 0.1 --mv 0.6 --momega 0.7 --msigma 0.1 --reproducible --out "$out/e0-lemma1-mv0.6-msigma0.1.json" >/dev/null
# The reference trajectory (18) box at the largest M_σ with an E0 CQLF (bisection: 0.53125 certified, 0.53223 refuted).
"$bin" certify --msigma 0.53125 --reproducible --out "$out/e0-lemma1-paper-box-msigma0.53125.json" >/dev/null
# Simulation II's box: reference (18), σ = 0.1.
"$bin" certify --msigma 0.1 --reproducible --out "$out/e0-lemma1-sim2-box.json" >/dev/null
# An admissible Lemma 1 certificate (the others are not: δ ≥ ρβd, so they state no u_b and no basin):
# straight-ish driving at up to 0.6 m/s, |σ| ≤ 0.005 (δ = 0.003 < ρβd ≈ 0.0053).
"$bin" certify --mu 0.1 --mv 0.6 --momega 0.7 --msigma 0.005 --reproducible --out "$out/e0-lemma1-admissible-mv0.6-msigma0.005.json" >/dev/null
# Simulation V's box: straight line at v_ref = 0.3, σ = 0.5.
"$bin" certify --mu 0.3 --mv 0.3 --momega 0 --msigma 0.5 --reproducible --out "$out/e0-lemma1-sim5-box.json" >/dev/null
# Straight-line boxes of simulations II (v_ref = 0.6, σ = 0.1) and V (v_ref = 0.3, σ = 0.5):
# Lemma 1 and the invariant ellipsoid side by side (issue 4: the ellipsoid is ≥ 10× tighter).
"$bin" certify --mu 0.6 --mv 0.6 --momega 0 --msigma 0.1 --method both --reproducible --out "$out/e0-both-straight-v0.6-msigma0.1.json" >/dev/null
"$bin" certify --mu 0.3 --mv 0.3 --momega 0 --msigma 0.5 --method both --reproducible --out "$out/e0-both-straight-v0.3-msigma0.5.json" >/dev/null
# A certificate for the nonlinear robot (E1): straight line at 0.6 m/s, |σ| ≤ 0.05 (Lemma 1 on E1 at
# the radius maximizing ρ(d)·d, and the self-consistent invariant ellipsoid).
"$bin" certify --mu 0.6 --mv 0.6 --momega 0 --msigma 0.05 --embedding e1 --method both --reproducible --out "$out/e1-both-straight-v0.6-msigma0.05.json" >/dev/null 2>&1
# No Lemma 1 certificate exists for the paper's full box (M_v = 1.0425 as in the paper, M_σ = 1): the
# exactly checked Farkas proof that no CQLF exists for its E0 vertices (certify exits 1: no certificate).
"$bin" certify --mv 1.0425 --reproducible --out "$out/e0-lemma1-infeasible-paper-box-msigma1.json" >/dev/null || [ $? -eq 1 ]
# A shell certificate on the true dynamics (docs/math.md §9): straight line at 0.6 m/s, |σ| ≤ 0.08, beyond
# the E1 ellipsoid's reach (≈ 0.056): the E1 seed at M_σ = 0.04 carried to 0.08 by the homotopy in M_σ, proven
# by branch and bound; re-proven by verify in ~0.2 s.
"$bin" certify --nonlinear --mu 0.6 --mv 0.6 --momega 0 --msigma 0.08 --shrink 0 --reproducible --out "$out/shell-quadratic-straight-v0.6-msigma0.08.json" >/dev/null
# Quartic shell certificates from the continuation search (examples/shell_search.rs; docs/math.md §9),
# each exported by shell::export (proven, sound bounds, re-verified by verify) with no wall-clock field.
# The search is deterministic (Clarabel, and a verifier whose result does not depend on the threads).
cargo build --release --quiet --example shell_search
ex=target/release/examples/shell_search
if [ -n "${CARGO_TARGET_DIR:-}" ]; then ex="$CARGO_TARGET_DIR/release/examples/shell_search"; fi
# Simulation II's box (straight 0.6 m/s, |σ| ≤ 0.1): the quadratic homotopy from the E1 seed at M_σ = 0.05,
# lifted into the quartic basis and shrunk to ‖e‖ ≤ 0.54 (~1 min).
"$ex" --case II --shrink 40 --out "$out" >/dev/null
# Simulation V's box (straight 0.3 m/s, |σ| ≤ 0.5): the quadratic stalls at M_σ ≈ 0.417; lifted, the quartic
# homotopy reaches 0.5, then one shrinking step (~30 s).
"$ex" --case V --lift --shrink 8 --out "$out" >/dev/null
# The straight 0.6 m/s line at M_σ = 0.2 (issue 8's target; the E1 ellipsoid reaches ≈ 0.056): the quadratic
# homotopy stalls at M_σ ≈ 0.113; lifted, the quartic one with a wider trust region, α factors down to 0.5 and
# 2000 rays reaches 0.2 (9–12 min on 2 shared cores: 132 SDPs, each followed by a branch and bound).
"$ex" --case line0.6 --lift --shrink 0 --rho 0.1 --alpha-factors 1,0.7,1.4,0.5 --rays 2000 --out "$out" >/dev/null
# The reference (18) box (0.1 ≤ v_ref ≤ 0.1 + 0.3π, |ω_ref| ≤ 0.7) at M_σ = 0.038 (E1 certifies below 0.0033):
# the quadratic homotopy from the E1 seed at M_σ = 0.002 stalls at ≈ 0.0334; lifted, the quartic one (margin
# 0.5% of α, no guard rows) reaches 0.038 (~30 s). Beyond ≈ 0.0384 every step SDP was infeasible.
"$ex" --case paper18 --lift --shrink 0 --rho 0.1 --alpha-factors 1,0.7,1.4,0.5 --rays 2000 --margin 0.005 --no-guards --target 0.038 --out "$out" >/dev/null
# The straight 0.6 m/s line with gains tuned for the quadratic shell walk (README "Gain tuning": `slipcert tune
# --nonlinear --vref 0.6 --max 1 --budget 200 --k1-range 0.5,2 --k2-range 11,44 --k3-range 0.8,6.4 --grid 3
# --refine 30`, 27 + 19 walks, 54 min on 2 shared cores) at the best point it found: (k1, k2, k3) =
# (1.936…, 11, 6.4) certifies M_σ = 0.8454 in the quadratic basis, where the paper's gains stall at 0.104 (~30 s).
"$bin" tune --nonlinear --vref 0.6 --max 1.0 --budget 200 --k1-range 1.9360617934922943 --k2-range 11.000000000000002 --k3-range 6.4 --k1 1.9360617934922943 --k2 11.000000000000002 --k3 6.4 --refine 0 --quiet --reproducible --out "$out/shell-quadratic-straight-v0.6-msigma0.845-tuned.json" >/dev/null
# The reference (18) box at M_σ = 0.044875: that 0.038 certificate continued in the quartic class with the
# predictor (each step centred on the previous V dilated by λ = M_σ'/M_σ, docs/math.md §9), guard rows, margin
# 0.5% of α, 2000 rays, 60 SDPs (~15 min on 2 loaded cores). Without the predictor the same continuation stops at
# 0.0405; beyond 0.044875 every step (0.0469–0.05) was infeasible or refuted.
cargo build --release --quiet --example shell_probe
pr=target/release/examples/shell_probe
if [ -n "${CARGO_TARGET_DIR:-}" ]; then pr="$CARGO_TARGET_DIR/release/examples/shell_probe"; fi
"$pr" "$out/shell-quartic-paper-box-msigma0.038.json" --target 0.05 --rho 0.1 --alpha-factors 1,0.7,1.4,0.5 --rays 2000 --margin 0.005 --max-solves 60 --predictor 1 --out "$out/shell-quartic-paper-box-msigma0.044875.json" >/dev/null 2>&1
# The reference (18) box at M_σ = 0.04838: the 0.044875 certificate continued in four runs with the sampler's
# drift options (docs/math.md §9: outer guards at 1–1.6× the band, V growing outward there, points around each
# counterexample; rays from V's minimizer in the last run), the basin lowered to γ_b = 1.05 in the third
# (~6 min on 2 loaded cores; the intermediate candidates at 0.046875, 0.047375, 0.04788 are not kept).
tmp=$(mktemp -d)
c="--rays 2000 --predictor 1 --cex-rounds 6 --cex-shells 2 --outer-guards 1,1.1,1.2,1.35,1.6 --outer-monotone"
"$pr" "$out/shell-quartic-paper-box-msigma0.044875.json" --target 0.046875 --rho 0.1 --alpha-factors 1,0.7 --margin 0.005 --max-solves 40 --step 0.002 --min-step 0.001 --beta 0.2 $c --out "$tmp/a.json" >/dev/null 2>&1
"$pr" "$tmp/a.json" --target 0.05 --rho 0.3 --alpha-factors 1,0.7,0.5 --margin 0.002 --max-solves 40 --step 0.001 --min-step 0.0005 --beta 0.2 $c --out "$tmp/b.json" >/dev/null 2>&1
"$pr" "$tmp/b.json" --target 0.04788 --gamma-b 1.05 --rho 0.3 --alpha-factors 1,0.5 --margin 0.002 --max-solves 40 --step 0.001 --min-step 0.0005 --beta 0.2 $c --out "$tmp/c.json" >/dev/null 2>&1
"$pr" "$tmp/c.json" --target 0.05 --rho 0.1 --alpha-factors 1,0.5 --margin 0.002 --max-solves 60 --step 0.001 --min-step 0.0005 --beta 0.1 $c --rays-from-minimum --out "$out/shell-quartic-paper-box-msigma0.04838.json" >/dev/null 2>&1
# The reference (18) box at M_σ = 0.05: the 0.044875 quartic lifted into the sextic basis (the quartic's z
# plus the ten cubic monomials: the same V, proven again at once) and continued in two steps with the same
# drift options (~2 min on 2 loaded cores; 141,891 and 271,689 verifier cells with the shifted evaluation,
# docs/math.md §9; the intermediate 0.046875 candidate is not kept).
"$pr" "$out/shell-quartic-paper-box-msigma0.044875.json" --lift sextic --target 0.046875 --rho 0.1 --alpha-factors 1,0.7 --margin 0.005 --max-solves 40 --step 0.002 --min-step 0.001 --beta 0.2 $c --out "$tmp/s.json" >/dev/null 2>&1
"$pr" "$tmp/s.json" --target 0.05 --step 0.003125 --min-step 0.001 --rho 0.1 --alpha-factors 1,0.7 --margin 0.05 --max-solves 6 --beta 0.2 $c --out "$out/shell-sextic-paper-box-msigma0.05.json" >/dev/null 2>&1
rm -r "$tmp"
echo "regenerated: $(ls "$out"/*.json | wc -l) certificates"
