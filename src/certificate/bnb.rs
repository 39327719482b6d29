//! The rigorous verifier: interval branch and bound over `e` proving
//! `ψ(θ, e) = ∇V(e)·F(θ, e) + α (V(e) − 1) ≤ 0` on the shell (`docs/math.md §9`), and sound
//! bounds of the sublevel set `{V ≤ 1} ∩ R`.
//!
//! # What is proven
//!
//! For a [`ShellCandidate`] (`V = z(e)ᵀPz(e)`, `α`, `γ_b`, gains, box Θ) the verifier proves:
//!
//! 1. a box `R = [−r1, r1] × [−r2, r2] × [−r3, r3]` with `V > γ_b` on all of `∂R`
//!    ([`find_region`]: half-widths guessed by marching along rays, then proven by a branch
//!    and bound over the six faces — the same interval enclosure of V as below; if that fails,
//!    the cube from `V ≥ t‖e‖²` with `P − t E_lin ⪰ 0` checked in exact rationals,
//!    [`lin_bound_region`]);
//! 2. `ψ(θ, e) ≤ 0` for every `e ∈ S = {e ∈ R : 1 ≤ V(e) ≤ γ_b}` and every `θ ∈ Θ`
//!    ([`verify_shell`]).
//!
//! Then `K = {V ≤ γ_b} ∩ R` is forward invariant (a trajectory leaving `R` from `K` would
//! cross `∂R`, where `V > γ_b`, so it would first have to reach `V > γ_b` inside `R`, which
//! `V̇ ≤ −α (V − 1) < 0` on `{V = γ_b} ∩ R` forbids) and on `K ∖ {V < 1}`,
//! `d/dt (V − 1) ≤ −α (V − 1)`: `{V ≤ 1} ∩ R` is invariant and every trajectory from `K`
//! enters it at the exponential rate α. No component argument is needed: the claim covers
//! every point of `R`, including other components of `{V ≤ γ_b}` in `R` if any. `R` bounds the
//! set for every basis, including the trigonometric one, whose `V` is 2π-periodic in `e3`.
//!
//! # Why the 8 corners of Θ suffice
//!
//! For fixed `e`, with `Ω = ω + k2 v e2 + k3 e3`,
//!
//! ```text
//! F1 = −k1 e1 + e2 Ω + v (cos e3 − 1)          monomials in θ: 1, v, ω
//! F2 = −e1 (Ω + k1 σ) + v sin e3 − v σ         monomials in θ: 1, v, ω, σ, vσ
//! F3 = −k2 v e2 − k3 e3                        monomials in θ: 1, v
//! ```
//!
//! so `ψ = ∇V(e)·F + α (V − 1)` is a polynomial in `(v, ω, σ)` in which no variable appears
//! with degree above 1 (no `v²`, `ω²`, `σ²`; `w = −vσ` is bilinear): ψ is affine in each of
//! `v, ω, σ` when the other two are fixed. An affine function of one variable on an interval
//! is maximal at an end point, so for any `θ = (v, ω, σ) ∈ Θ`:
//! `ψ(v, ω, σ) ≤ max_{v' ∈ {μ, M_v}} ψ(v', ω, σ) ≤ max_{v', ω' ∈ {±M_ω}} ψ(v', ω', σ)
//! ≤ max over the 8 corners`. Hence `ψ ≤ 0` at the 8 corners (for every `e` of a cell)
//! implies `ψ ≤ 0` on all of Θ. The corners are the box's f64 end points, exactly.
//!
//! # The branch and bound
//!
//! Cells are boxes `X ⊆ R`, processed generation by generation (all cells of a generation in
//! parallel with rayon, results merged in cell order, so counts and the verdict do not depend
//! on the thread count). For a cell with centre `c` (an f64 point of `X`):
//!
//! * For the polynomial bases (lifted, quartic, sextic) `V`, `∇V`, `∇²V` on `X` come from
//!   the **shifted** evaluator: `V(c + d) = z(d)ᵀ Q z(d)`, `Q = T(c)ᵀ P T(c)` formed per cell
//!   in f64 with a rigorous radius and evaluated on `D = X − c` (`eval::VEval::shifted`,
//!   `docs/math.md §9`): the cancellations between entries of `P` happen once, in `Q`, instead
//!   of between interval terms that each carry the cell's width, so a cell is decided while
//!   larger; below, "`V(X)`" etc. mean those enclosures.
//! * `z(X)`, `J_z(X)` by interval duals, `V(X) ⊆ zᵀ(Pz)` (natural) `∩ (V(c) + ∇V(X)·(X − c))`
//!   (mean value theorem: `V(e) = V(c) + ∇V(ξ)·(e − c)` with `ξ ∈ X`). If `V > γ_b` or
//!   `V < 1` on all of `X` the cell holds no shell point: pruned.
//! * Else, with `∇²V(X)` (nested duals; computed with `V(X)`, `∇V(X)` in one pass), for each
//!   distinct corner θ: `F(θ, X)`, `∂F/∂e(θ, X)` by one
//!   dual evaluation (`sin X3`, `cos X3` computed once per cell), the natural enclosure
//!   `∇V(X)·F(θ, X) + α (V(X) − 1)`, and the centred form
//!   `ψ(θ, c) + ∇_eψ(θ, X)·(X − c)` with `∇_eψ = ∇²V F + (∂F/∂e)ᵀ ∇V + α ∇V` (again the mean
//!   value theorem). The upper end of their intersection bounds ψ on `X`. If it is `≤ 0` for
//!   all 8 corners the cell is proven; its bound enters the reported margin.
//!   In the natural enclosure `V(X)` may be replaced by `V(X) ∩ [1, γ_b]`: only points of
//!   the shell need `ψ ≤ 0`.
//! * Else, if `c` lies in the shell (`1 ≤ V(c) ≤ γ_b` rigorously) and `ψ(θ, c) > 0`
//!   rigorously for a corner, `c` is a **counterexample**: the inequality is false there and
//!   the proof fails. Otherwise the cell is bisected along its widest scaled side (side
//!   length divided by the side of `R`); a cell below [`BnbOptions::min_scaled_width`]
//!   ends the run as inconclusive, as does the cell budget. Never "false" without a point.
//! * **Probes** (early refutation, [`BnbOptions::probes_per_generation`]): after each
//!   generation, the split cells with the largest `ψ` at their centre (ties in cell order)
//!   are probed: f64 Newton steps on `V` from the centre towards the middle of the shell,
//!   clamped to `R`, propose a point `e`; it is a counterexample if, by intervals on the
//!   degenerate box `[e, e]`, `1 ≤ V(e) ≤ γ_b` and `ψ(θ, e) > 0` at a corner. This refutes a
//!   thin shell (a huge entry of `P`) that the cells' centres would only hit after the
//!   budget; it never changes the outcome for a true claim.
//!
//! The per-cell evaluation (`eval`) writes `z`, `J_z`, `∇²z` in closed form into fixed
//! arrays, forms `P z` and `P ∂z/∂e_a` in midpoint-radius form with a rigorous bound of the
//! f64 rounding ([`crate::interval::PointMatrix`]), and `∂F/∂e` by hand — no allocation.
//! All arithmetic is outward-rounded ([`Interval`]), sin and cos enclosures do not rely on
//! libm, and every f64 datum (P, gains, θ corners, α, γ_b) is used as the exact number it is.

use super::basis::{error_rhs_with_trig, v_gradient, Basis, ShellCandidate, ShellError};
use super::rays::{fibonacci_direction, RayMarch};
use crate::exact::{check_positive_semidefinite, q as exact_q, QMat};
use crate::interval::{sin_cos_point, Interval};
use crate::model::Theta;
use eval::{rhs_jacobian, VEval};
use rayon::prelude::*;
use std::time::Instant;

/// Limits of a branch and bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BnbOptions {
    /// Budget: at most this many cells are processed before "inconclusive".
    pub max_cells: u64,
    /// Smallest scaled side (side / side of `R`) a cell may be split to.
    pub min_scaled_width: f64,
    /// Relative tolerance of the sublevel-set bounds ([`sublevel_bounds`]).
    pub bound_tolerance: f64,
    /// Budget of cells for each of the four sublevel-set bounds.
    pub bound_max_cells: u64,
    /// Most counterexamples kept in [`ShellReport::counterexamples`] (all from the
    /// generation in which the first was found, in cell order).
    pub max_counterexamples: usize,
    /// Early refutation: per generation, this many of the split cells with the largest
    /// `ψ` at their centre are *probed* — from the centre, f64 Newton steps on `V` towards the
    /// middle of the shell (a proposal only), then, at the point reached, the rigorous
    /// interval check of a counterexample (`1 ≤ V ≤ γ_b` and `ψ > 0` at a corner of Θ, the
    /// point in `R`). A thin shell whose cells' centres never land in it is refuted at once.
    /// Probes never change the proof of a true claim (they only look for a point). 0 disables.
    pub probes_per_generation: usize,
}

impl Default for BnbOptions {
    fn default() -> Self {
        BnbOptions {
            max_cells: 20_000_000,
            min_scaled_width: 1e-7,
            bound_tolerance: 1e-3,
            bound_max_cells: 2_000_000,
            max_counterexamples: 32,
            probes_per_generation: 8,
        }
    }
}

/// A point of the shell where the inequality fails (proven with interval arithmetic).
#[derive(Debug, Clone, PartialEq)]
pub struct Counterexample {
    /// The error `e`.
    pub e: [f64; 3],
    /// The corner θ of Θ where `ψ > 0`.
    pub theta: Theta,
    /// Enclosure of `ψ(θ, e)`; its lower end is `> 0`.
    pub psi: Interval,
    /// Enclosure of `V(e)`, inside `[1, γ_b]`.
    pub v: Interval,
    /// The cell it was found in (its centre is `e`), or the degenerate box `[e, e]` for a
    /// point found by a probe ([`BnbOptions::probes_per_generation`]).
    pub cell: [Interval; 3],
}

/// How a verification ended.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Verdict {
    /// `ψ ≤ 0` on the whole shell in `R`, for all θ ∈ Θ.
    Proven,
    /// A rigorous violation.
    Counterexample(Counterexample),
    /// Neither within the limits, and why; never a claim that the inequality is false.
    Inconclusive(Inconclusive),
}

/// Why a branch and bound ended without proof or counterexample. Callers decide by the
/// variant; the `Display` text is for people.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Inconclusive {
    /// [`verify_shell`]: [`find_region`] found no box `R` with `V > γ_b` on its boundary.
    NoRegion {
        /// The level `γ_b` the faces were to exceed.
        gamma_b: f64,
    },
    /// The face proof of `V > γ_b` on `∂R` spent its cell budget.
    FacesBudget {
        /// The budget ([`BnbOptions::max_cells`]).
        max_cells: u64,
    },
    /// The face proof of `V > γ_b` on `∂R` failed within its budget: a face cell whose centre
    /// is not shown to have `V > γ_b`, or a face cell too narrow to split.
    FacesNotProven,
    /// The shell proof spent its cell budget.
    ShellBudget {
        /// The budget ([`BnbOptions::max_cells`]).
        max_cells: u64,
    },
    /// A shell cell reached [`BnbOptions::min_scaled_width`] without a violation at its centre.
    WidthFloor,
}

impl std::fmt::Display for Inconclusive {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Inconclusive::NoRegion { gamma_b } => write!(
                f,
                "no box R with V > γ_b = {gamma_b} on its boundary was found"
            ),
            Inconclusive::FacesBudget { max_cells } => write!(
                f,
                "V > γ_b on ∂R not proven: cell budget of {max_cells} exhausted"
            ),
            Inconclusive::FacesNotProven => write!(f, "V > γ_b on ∂R not proven"),
            Inconclusive::ShellBudget { max_cells } => {
                write!(f, "cell budget of {max_cells} exhausted")
            }
            Inconclusive::WidthFloor => write!(
                f,
                "a cell reached the width floor without a violation at its centre"
            ),
        }
    }
}

impl Verdict {
    /// `"proven"`, `"counterexample"` or `"inconclusive"`.
    pub fn name(&self) -> &'static str {
        match self {
            Verdict::Proven => "proven",
            Verdict::Counterexample(_) => "counterexample",
            Verdict::Inconclusive(_) => "inconclusive",
        }
    }
}

/// What [`verify_shell`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct ShellReport {
    /// The verdict.
    pub verdict: Verdict,
    /// The region half-widths `r` (`R = Π [−r_i, r_i]`), if one was proven.
    pub region: Option<[f64; 3]>,
    /// Cells processed by the face proof of `R`.
    pub region_cells: u64,
    /// Cells processed by the shell branch and bound.
    pub cells: u64,
    /// Of those, proven (`ψ ≤ 0` on the cell).
    pub proven_cells: u64,
    /// Of those, pruned with `V > γ_b` throughout.
    pub outside_cells: u64,
    /// Of those, pruned with `V < 1` throughout.
    pub inside_cells: u64,
    /// The worst (largest) certified upper bound of ψ over proven cells (`≤ 0`; `−∞` if
    /// none): the margin of the proof.
    pub margin: f64,
    /// The largest `ψ(θ, c)` (f64 value of the rigorous enclosure's midpoint) at the centres
    /// `c` of non-pruned cells that lie in the shell, over the 8 corners: a sampled lower
    /// estimate of `max ψ` (not a proof), to set beside [`ShellReport::margin`]. The certified
    /// margin of the last proven cells is close to 0 by construction (cells are split only
    /// until their bound is `≤ 0`); this value says how close to 0 the true maximum is.
    pub sampled_max: f64,
    /// With a counterexample verdict: every counterexample of that generation (the verdict's
    /// first), at most [`BnbOptions::max_counterexamples`] — cutting planes for a search.
    pub counterexamples: Vec<Counterexample>,
    /// Wall-clock seconds (region + shell).
    pub time_s: f64,
}

/// Sound upper bounds over `{V ≤ level} ∩ R`.
#[derive(Debug, Clone, PartialEq)]
pub struct SublevelBounds {
    /// Upper bound of `max ‖e‖`.
    pub radius: f64,
    /// Upper bounds of `max |e_i|`.
    pub component_bounds: [f64; 3],
    /// Lower estimates (points with `V ≤ level` found; not rigorous), for the same four.
    pub found: [f64; 4],
    /// Whether every bound met the relative tolerance (else it is sound but looser).
    pub converged: bool,
    /// Cells processed, all four bounds.
    pub cells: u64,
}

type Cell = [Interval; 3];

fn mid3(x: &Cell) -> [f64; 3] {
    [x[0].mid(), x[1].mid(), x[2].mid()]
}

fn scaled_widest(x: &Cell, scale: &[f64; 3]) -> (usize, f64) {
    let mut best = (0, -1.0);
    for a in 0..3 {
        let w = (x[a].hi - x[a].lo) / scale[a];
        if w > best.1 {
            best = (a, w);
        }
    }
    best
}

fn bisect(x: &Cell, a: usize) -> [Cell; 2] {
    let m = x[a].mid();
    let mut l = *x;
    let mut r = *x;
    l[a] = Interval { lo: x[a].lo, hi: m };
    r[a] = Interval { lo: m, hi: x[a].hi };
    [l, r]
}

fn dot3(a: &[Interval; 3], b: &[Interval; 3]) -> Interval {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn offsets(x: &Cell, c: &[f64; 3]) -> [Interval; 3] {
    [0, 1, 2].map(|a| x[a] - Interval::point(c[a]))
}

/// The enclosure of V on a cell (natural ∩ mean value) and the centre values.
struct VCell {
    v: Interval,
    c: [f64; 3],
    vc: Interval,
    gc: [Interval; 3],
}

fn v_cell(ev: &VEval, x: &Cell) -> VCell {
    let (vn, grad) = ev.v_grad(x, None);
    let c = mid3(x);
    let (vc, gc) = ev.v_grad(&c.map(Interval::point), None);
    let mv = vc + dot3(&grad, &offsets(x, &c));
    VCell {
        v: vn.meet(&mv),
        c,
        vc,
        gc,
    }
}

/// Outcome of one shell cell.
enum Step {
    Outside,
    Inside,
    /// certified bound, sampled centre value
    Proven(f64, f64),
    /// the halves, the sampled centre value (in the shell) and the largest centre value of
    /// ψ over the corners (wherever the centre is: the probes' ranking)
    Split([Cell; 2], f64, f64),
    Counter(Box<Counterexample>),
    Floor,
}

struct Problem<'a> {
    cand: &'a ShellCandidate,
    ev: VEval,
    corners: Vec<Theta>,
    scale: [f64; 3],
    min_w: f64,
}

impl Problem<'_> {
    /// The rigorous check of a counterexample at the f64 point `e`: `1 ≤ V(e) ≤ γ_b` and
    /// `ψ(θ, e) > 0` at a corner θ, both by intervals on the degenerate box `e`.
    fn point_counterexample(&self, e: &[f64; 3], cell: &Cell) -> Option<Counterexample> {
        let cand = self.cand;
        let cpt = e.map(Interval::point);
        let (sc, cc) = sin_cos_point(e[2]);
        let (vc, gc) = self.ev.v_grad(&cpt, Some((sc, cc)));
        if !(vc.lo >= 1.0 && vc.hi <= cand.gamma_b) {
            return None;
        }
        let vterm = Interval::point(cand.alpha) * (vc - Interval::point(1.0));
        for th in &self.corners {
            let fc = error_rhs_with_trig(&cand.gains, th, &cpt, sc, cc);
            let psi = dot3(&gc, &fc) + vterm;
            if psi.lo > 0.0 {
                return Some(Counterexample {
                    e: *e,
                    theta: *th,
                    psi,
                    v: vc,
                    cell: *cell,
                });
            }
        }
        None
    }

    /// Early refutation from the cell `x` (see [`BnbOptions::probes_per_generation`]): f64
    /// Newton steps `e ← e − (V(e) − L) ∇V/|∇V|²` towards `L = (1 + γ_b)/2` from the centre,
    /// clamped to `R`, until `V` is well inside the shell; then the rigorous check. The f64
    /// part only proposes the point.
    fn probe(&self, x: &Cell) -> Option<Counterexample> {
        let cand = self.cand;
        let (basis, p, gb) = (cand.basis, &cand.p[..], cand.gamma_b);
        let level = 0.5 * (1.0 + gb);
        let band = (gb - 1.0) / 8.0;
        let mut e = mid3(x);
        let mut inside = false;
        for _ in 0..64 {
            let (v, g) = v_gradient(basis, p, &e);
            if !v.is_finite() {
                return None;
            }
            if v >= 1.0 + band && v <= gb - band {
                inside = true;
                break;
            }
            let gg = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
            if !(gg.is_finite() && gg > 0.0) {
                return None;
            }
            let t = (v - level) / gg;
            for a in 0..3 {
                e[a] = (e[a] - t * g[a]).clamp(-self.scale[a], self.scale[a]);
            }
        }
        if !inside || cand.psi_max_corner(&e).0 <= 0.0 {
            return None;
        }
        self.point_counterexample(&e, &[0, 1, 2].map(|a| Interval::point(e[a])))
    }

    fn step(&self, x: &Cell) -> Step {
        let cand = self.cand;
        // sin, cos of X3 once per cell (basis and dynamics); at the centre likewise.
        let (s3, c3) = x[2].sin_cos();
        let c = mid3(x);
        let (sc, cc) = sin_cos_point(c[2]);
        // V and ∇V first; ∇²V (three more products with P) only for a cell not pruned. For a
        // polynomial basis by the shifted evaluator at X − c' (VEval::shifted: the same
        // quantities, enclosed far more tightly on a small cell).
        let shifted = self.ev.shifted(&c);
        let (vn, grad, partial) = match &shifted {
            Some((cs, evq)) => evq.v_grad_partial(&offsets(x, cs), None),
            None => self.ev.v_grad_partial(x, Some((s3, c3))),
        };
        let dx = offsets(x, &c);
        let cpt = c.map(Interval::point);
        let (vc, gc) = match &shifted {
            // the shift's centre is c itself (no component flushed): V(c), ∇V(c) from Q
            Some((cs, evq)) if *cs == c => evq.centre_values(),
            _ => self.ev.v_grad(&cpt, Some((sc, cc))),
        };
        let vcell = VCell {
            v: vn.meet(&(vc + dot3(&grad, &dx))),
            c,
            vc,
            gc,
        };
        if vcell.v.lo > cand.gamma_b {
            return Step::Outside;
        }
        if vcell.v.hi < 1.0 {
            return Step::Inside;
        }
        let hess = match &shifted {
            Some((_, evq)) => evq.hess(&partial),
            None => self.ev.hess(&partial),
        };
        let alpha = Interval::point(cand.alpha);
        let one = Interval::point(1.0);
        // Only points with 1 ≤ V ≤ γ_b matter: the natural form may use V ∩ [1, γ_b].
        let v_shell = vcell.v.meet(&Interval::new(1.0, cand.gamma_b));
        let vterm = alpha * (v_shell - one);
        let vterm_c = alpha * (vcell.vc - one);
        let mut worst = f64::NEG_INFINITY;
        let mut counter: Option<(Theta, Interval)> = None;
        let mut centre_max = f64::NEG_INFINITY;
        for th in &self.corners {
            let (f, jf) = rhs_jacobian(&cand.gains, th, x, s3, c3);
            // natural enclosure
            let nat = dot3(&grad, &f) + vterm;
            // centred form
            let fc = error_rhs_with_trig(&cand.gains, th, &cpt, sc, cc);
            let psi_c = dot3(&vcell.gc, &fc) + vterm_c;
            let mut mv = psi_c;
            for a in 0..3 {
                // ∂ψ/∂e_a = Σ_b H_ab F_b + Σ_b (∂F_b/∂e_a) ∇V_b + α ∇V_a
                let mut da = alpha * grad[a];
                for b in 0..3 {
                    da = da + hess[a][b] * f[b] + jf[b][a] * grad[b];
                }
                mv = mv + da * dx[a];
            }
            let hi = nat.hi.min(mv.hi);
            centre_max = centre_max.max(psi_c.mid());
            worst = worst.max(hi);
            if psi_c.lo > 0.0 && counter.is_none() {
                counter = Some((*th, psi_c));
            }
        }
        let in_shell = vcell.vc.lo >= 1.0 && vcell.vc.hi <= cand.gamma_b;
        let sampled = if in_shell {
            centre_max
        } else {
            f64::NEG_INFINITY
        };
        if worst <= 0.0 {
            return Step::Proven(worst, sampled);
        }
        if let Some((theta, psi)) = counter {
            if in_shell {
                return Step::Counter(Box::new(Counterexample {
                    e: c,
                    theta,
                    psi,
                    v: vcell.vc,
                    cell: *x,
                }));
            }
        }
        let (a, w) = scaled_widest(x, &self.scale);
        if w < self.min_w {
            return Step::Floor;
        }
        Step::Split(bisect(x, a), sampled, centre_max)
    }
}

fn region_cell(r: &[f64; 3]) -> Cell {
    [0, 1, 2].map(|a| Interval::new(-r[a], r[a]))
}

/// Proves `V > level` on the whole boundary of `R = Π [−r_i, r_i]` by a branch and bound
/// over its six faces. Returns `(Ok(()), cells)` or `(Err(face index a, sign), cells)` when a
/// face holds a point with `V ≤ level` (f64 evaluation at a cell centre) or the budget ends.
fn prove_faces(
    basis: Basis,
    p: &[f64],
    r: &[f64; 3],
    level: f64,
    budget: u64,
) -> (Result<(), (usize, bool)>, u64) {
    let ev = VEval::new(basis, p);
    let mut cells = 0u64;
    for a in 0..3 {
        for sign in [false, true] {
            let mut face = region_cell(r);
            let end = if sign { r[a] } else { -r[a] };
            face[a] = Interval::point(end);
            let mut stack = vec![face];
            while let Some(x) = stack.pop() {
                cells += 1;
                if cells > budget {
                    return (Err((a, sign)), cells);
                }
                let vc = v_cell(&ev, &x);
                if vc.v.lo > level {
                    continue;
                }
                if vc.vc.lo <= level {
                    return (Err((a, sign)), cells);
                }
                let (b, w) = scaled_widest(&x, r);
                if w < 1e-9 {
                    return (Err((a, sign)), cells);
                }
                let [l, rr] = bisect(&x, b);
                stack.push(rr);
                stack.push(l);
            }
        }
    }
    (Ok(()), cells)
}

/// A first guess of the extent of `{V ≤ level}` around 0 by marching along rays (f64, not a
/// proof; [`find_region`] proves what it uses). `None` if some ray does not leave the set
/// within `|e| ≤ 10`.
fn ray_extent(basis: Basis, p: &[f64], level: f64) -> Option<[f64; 3]> {
    let mut dirs: Vec<[f64; 3]> = Vec::new();
    for a in 0..3 {
        for s in [-1.0, 1.0] {
            let mut u = [0.0; 3];
            u[a] = s;
            dirs.push(u);
        }
    }
    let n = 400;
    dirs.extend((0..n).map(|i| fibonacci_direction(i, n)));
    let v = |e: &[f64; 3]| basis_v(basis, p, e);
    let mut ext = [0.0f64; 3];
    for u in dirs {
        let s = RayMarch::REGION.first_crossing(v, &[0.0; 3], &u, level)?;
        for a in 0..3 {
            ext[a] = ext[a].max(s * u[a].abs());
        }
    }
    Some(ext)
}

fn basis_v(basis: Basis, p: &[f64], e: &[f64; 3]) -> f64 {
    super::basis::v_value(basis, p, e)
}

/// Finds and proves a region box `R` with `V > level` on `∂R`: half-widths from marching
/// along 406 rays from 0 (an f64 guess) times 1.15, grown by 1.3 along a face that fails, up to 8 times; if that
/// fails and the basis contains `e` linearly, the cube of [`lin_bound_region`].
/// Returns the half-widths (or `None`) and the number of face cells processed.
pub fn find_region(basis: Basis, p: &[f64], level: f64) -> (Option<[f64; 3]>, u64) {
    let mut total = 0;
    if let Some(ext) = ray_extent(basis, p, level) {
        let mut r = ext.map(|x| (x * 1.15).max(1e-6));
        for _ in 0..8 {
            let (res, cells) = prove_faces(basis, p, &r, level, 2_000_000);
            total += cells;
            match res {
                Ok(()) => return (Some(r), total),
                Err((a, _)) => r[a] *= 1.3,
            }
        }
    }
    (lin_bound_region(basis, p, level), total)
}

/// The region from the linear part of the basis: the largest `t` (bisection, 30 steps) with
/// `P − t E_lin ⪰ 0` **checked exactly** (rational LDLᵀ), where `E_lin` is the identity on the
/// coordinates `z_i = e_i` ([`Basis::linear_indices`]), gives `V(e) = zᵀPz ≥ t ‖e‖²` (as
/// `zᵀ E_lin z = ‖e‖²`). With `r` such that `t r² > level` (checked exactly), every point of
/// the cube's boundary has `‖e‖ ≥ r`, so `V > level` there. `None` for the trig basis (its
/// linear part is `sin e3`) or when no `t > 0` passes.
pub fn lin_bound_region(basis: Basis, p: &[f64], level: f64) -> Option<[f64; 3]> {
    if !basis.contains_e_linearly() {
        return None;
    }
    let n = basis.dim();
    let qp = QMat::from_f64_slice(n, n, p).ok()?;
    let lin = basis.linear_indices();
    let passes = |t: f64| -> bool {
        let Ok(qt) = exact_q(t) else { return false };
        let mut m = qp.clone();
        for &i in &lin {
            let d = m.get(i, i) - &qt;
            m.set(i, i, d);
        }
        matches!(check_positive_semidefinite(&m), Ok(s) if s.holds())
    };
    let mut hi = lin
        .iter()
        .map(|&i| p[i * n + i])
        .fold(f64::INFINITY, f64::min);
    if hi.is_nan() || hi <= 0.0 {
        return None;
    }
    let mut lo = 0.0;
    if passes(hi) {
        lo = hi;
    } else {
        for _ in 0..30 {
            let m = 0.5 * (lo + hi);
            if passes(m) {
                lo = m;
            } else {
                hi = m;
            }
        }
    }
    if lo <= 0.0 {
        return None;
    }
    let mut r = (level / lo).sqrt() * (1.0 + 1e-9);
    let (qt, ql) = (exact_q(lo).ok()?, exact_q(level).ok()?);
    for _ in 0..8 {
        let qr = exact_q(r).ok()?;
        if &qr * &qr * &qt > ql {
            return Some([r; 3]);
        }
        r = r.next_up() * (1.0 + 1e-9);
    }
    None
}

/// Proves (or refutes, or gives up on) `ψ ≤ 0` on the shell of `cand` (module doc): finds
/// the region `R` ([`find_region`] at level `γ_b`), then runs the branch and bound.
pub fn verify_shell(cand: &ShellCandidate, opts: &BnbOptions) -> Result<ShellReport, ShellError> {
    cand.validate()?;
    let t0 = Instant::now();
    let (region, region_cells) = find_region(cand.basis, &cand.p, cand.gamma_b);
    let Some(r) = region else {
        return Ok(ShellReport {
            verdict: Verdict::Inconclusive(Inconclusive::NoRegion {
                gamma_b: cand.gamma_b,
            }),
            region: None,
            region_cells,
            cells: 0,
            proven_cells: 0,
            outside_cells: 0,
            inside_cells: 0,
            margin: f64::NEG_INFINITY,
            sampled_max: f64::NEG_INFINITY,
            counterexamples: Vec::new(),
            time_s: t0.elapsed().as_secs_f64(),
        });
    };
    let mut rep = verify_shell_in_region(cand, &r, opts)?;
    rep.region_cells = region_cells;
    rep.time_s = t0.elapsed().as_secs_f64();
    Ok(rep)
}

/// The shell branch and bound on a given region `R = Π [−r_i, r_i]`. The caller must know
/// that `V > γ_b` on `∂R` (e.g. from [`find_region`]); this function checks it again
/// (a failed face check makes the verdict inconclusive).
pub fn verify_shell_in_region(
    cand: &ShellCandidate,
    r: &[f64; 3],
    opts: &BnbOptions,
) -> Result<ShellReport, ShellError> {
    cand.validate()?;
    let t0 = Instant::now();
    let mut rep = ShellReport {
        verdict: Verdict::Proven,
        region: Some(*r),
        region_cells: 0,
        cells: 0,
        proven_cells: 0,
        outside_cells: 0,
        inside_cells: 0,
        margin: f64::NEG_INFINITY,
        sampled_max: f64::NEG_INFINITY,
        counterexamples: Vec::new(),
        time_s: 0.0,
    };
    // the faces get the same budget as the shell (verify grants a file no more than it states)
    let (faces, fcells) = prove_faces(cand.basis, &cand.p, r, cand.gamma_b, opts.max_cells);
    rep.region_cells = fcells;
    if faces.is_err() {
        rep.verdict = Verdict::Inconclusive(if fcells > opts.max_cells {
            Inconclusive::FacesBudget {
                max_cells: opts.max_cells,
            }
        } else {
            Inconclusive::FacesNotProven
        });
        rep.time_s = t0.elapsed().as_secs_f64();
        return Ok(rep);
    }
    // distinct corners only (a straight box, M_ω = 0 and μ = M_v, has 2 of its 8)
    let corners = cand.pbox.distinct_corners();
    let prob = Problem {
        cand,
        ev: VEval::new(cand.basis, &cand.p),
        corners,
        scale: *r,
        min_w: opts.min_scaled_width,
    };
    let mut gen: Vec<Cell> = vec![region_cell(r)];
    while !gen.is_empty() {
        let left = opts.max_cells.saturating_sub(rep.cells);
        let over = (gen.len() as u64) > left;
        if over {
            gen.truncate(left as usize);
        }
        let steps: Vec<Step> = if gen.len() > 64 {
            gen.par_iter().map(|x| prob.step(x)).collect()
        } else {
            gen.iter().map(|x| prob.step(x)).collect()
        };
        rep.cells += steps.len() as u64;
        let mut next = Vec::with_capacity(2 * steps.len());
        let mut stop: Option<Verdict> = None;
        // (ψ at the centre, cell index) of the split cells: the probes' candidates
        let mut probe_at: Vec<(f64, usize)> = Vec::new();
        for (i, s) in steps.into_iter().enumerate() {
            match s {
                Step::Outside => rep.outside_cells += 1,
                Step::Inside => rep.inside_cells += 1,
                Step::Proven(m, sm) => {
                    rep.proven_cells += 1;
                    rep.margin = rep.margin.max(m);
                    rep.sampled_max = rep.sampled_max.max(sm);
                }
                Step::Split([a, b], sm, score) => {
                    rep.sampled_max = rep.sampled_max.max(sm);
                    if opts.probes_per_generation > 0 {
                        probe_at.push((score, i));
                    }
                    next.push(a);
                    next.push(b);
                }
                Step::Counter(c) => {
                    if rep.counterexamples.len() < opts.max_counterexamples.max(1) {
                        rep.counterexamples.push((*c).clone());
                    }
                    if !matches!(stop, Some(Verdict::Counterexample(_))) {
                        stop = Some(Verdict::Counterexample(*c));
                    }
                }
                Step::Floor => {
                    if stop.is_none() {
                        stop = Some(Verdict::Inconclusive(Inconclusive::WidthFloor));
                    }
                }
            }
        }
        if !matches!(stop, Some(Verdict::Counterexample(_))) && !probe_at.is_empty() {
            // largest centre ψ first, ties in cell order: the same probes at any thread count
            probe_at.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
            probe_at.truncate(opts.probes_per_generation);
            let found: Vec<Option<Counterexample>> = probe_at
                .par_iter()
                .map(|&(_, i)| prob.probe(&gen[i]))
                .collect();
            if let Some(c) = found.into_iter().flatten().next() {
                rep.counterexamples.push(c.clone());
                stop = Some(Verdict::Counterexample(c));
            }
        }
        if let Some(v) = stop {
            rep.verdict = v;
            break;
        }
        if over {
            rep.verdict = Verdict::Inconclusive(Inconclusive::ShellBudget {
                max_cells: opts.max_cells,
            });
            break;
        }
        gen = next;
    }
    rep.time_s = t0.elapsed().as_secs_f64();
    Ok(rep)
}

/// Sound upper bounds of `max ‖e‖` and `max |e_i|` over `{V ≤ level} ∩ R`,
/// `R = Π [−r_i, r_i]`, by best-first branch and bound: a cell with `V > level` throughout
/// (interval enclosure, natural ∩ mean value) is discarded; every point of the set lies in a
/// remaining cell, so the largest supremum of the objective over the remaining cells is an
/// upper bound. The cell with the largest supremum is split until that supremum is within
/// `tol` (relative) of the best value found at a cell centre with `V ≤ level`.
pub fn sublevel_bounds(
    basis: Basis,
    p: &[f64],
    r: &[f64; 3],
    level: f64,
    tol: f64,
    max_cells: u64,
) -> SublevelBounds {
    let mut out = SublevelBounds {
        radius: 0.0,
        component_bounds: [0.0; 3],
        found: [0.0; 4],
        converged: true,
        cells: 0,
    };
    for k in 0..4 {
        let objective = |x: &Cell| -> f64 {
            match k {
                0 => (x[0].sqr() + x[1].sqr() + x[2].sqr()).sqrt().hi,
                a => x[a - 1].mag(),
            }
        };
        let point_obj = |c: &[f64; 3]| -> f64 {
            match k {
                0 => (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt(),
                a => c[a - 1].abs(),
            }
        };
        let (ub, found, conv, cells) =
            best_first(basis, p, r, level, tol, max_cells, &objective, &point_obj);
        out.cells += cells;
        out.converged &= conv;
        out.found[k] = found;
        if k == 0 {
            out.radius = ub;
        } else {
            out.component_bounds[k - 1] = ub;
        }
    }
    out
}

/// Heap entry ordered by the objective's supremum, ties by insertion order (determinism).
struct Entry {
    sup: f64,
    seq: u64,
    cell: Cell,
}
impl PartialEq for Entry {
    fn eq(&self, o: &Self) -> bool {
        self.sup == o.sup && self.seq == o.seq
    }
}
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Entry {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.sup
            .total_cmp(&o.sup)
            .then_with(|| o.seq.cmp(&self.seq))
    }
}

#[allow(clippy::too_many_arguments)]
fn best_first(
    basis: Basis,
    p: &[f64],
    r: &[f64; 3],
    level: f64,
    tol: f64,
    max_cells: u64,
    objective: &dyn Fn(&Cell) -> f64,
    point_obj: &dyn Fn(&[f64; 3]) -> f64,
) -> (f64, f64, bool, u64) {
    let ev = VEval::new(basis, p);
    let mut heap = std::collections::BinaryHeap::new();
    let root = region_cell(r);
    heap.push(Entry {
        sup: objective(&root),
        seq: 0,
        cell: root,
    });
    let mut seq = 1u64;
    let mut found = 0.0f64;
    let mut cells = 0u64;
    while let Some(top) = heap.peek() {
        if top.sup <= found * (1.0 + tol) {
            return (top.sup, found, true, cells);
        }
        if cells >= max_cells {
            return (top.sup, found, false, cells);
        }
        let top = heap.pop().expect("peeked");
        cells += 1;
        let vc = v_cell(&ev, &top.cell);
        if vc.v.lo > level {
            continue;
        }
        if vc.vc.hi <= level {
            found = found.max(point_obj(&vc.c));
        }
        let (a, w) = scaled_widest(&top.cell, r);
        if w < 1e-12 {
            // cannot split further: keep it as a remaining cell (sound), stop here
            return (top.sup, found, false, cells);
        }
        for ch in bisect(&top.cell, a) {
            heap.push(Entry {
                sup: objective(&ch),
                seq,
                cell: ch,
            });
            seq += 1;
        }
    }
    // Empty heap: no point of R has V ≤ level.
    (0.0, found, true, cells)
}

mod eval;

#[cfg(test)]
pub(crate) mod tests;
