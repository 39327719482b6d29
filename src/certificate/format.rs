//! The certificate file format (JSON, schema `slipcert-certificate/2`; files of
//! `slipcert-certificate/1`, which held only Lemma 1 certificates, are still read).
//!
//! Every number is a plain JSON number written as the shortest decimal that round-trips
//! to the same f64 (`serde_json` with `float_roundtrip`), so a file read back gives
//! bit-identical values, and the exact verifier speaks about exactly those f64 values.
//! The same input gives a byte-identical file, except `solver.solve_time_s`, which is the
//! one measured quantity; it is `null` when the certificate was made with timings off
//! (`--reproducible`).

use serde::{Deserialize, Serialize};
use thiserror::Error;

pub use crate::embedding::e1::E1Model;
use crate::embedding::{Embedding, Validity};
use crate::model::{Gains, ParamBox};

pub use super::basis::Basis;

/// The schema identifier this version writes.
pub const SCHEMA: &str = "slipcert-certificate/2";

/// Older schemas this version still reads (their certificates are a subset of the current
/// format: `slipcert-certificate/1` = Lemma 1 certificates on E0).
pub const READABLE_SCHEMAS: &[&str] = &["slipcert-certificate/1", SCHEMA];

/// The controller a certificate is about (JSON: `"fierro-lewis"`, the law (7)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Controller {
    /// The Fierro–Lewis tracking law `v_x = v_ref + k1 e1`, `ω = ω_ref + k2 v_ref e2 + k3 e3`.
    #[serde(rename = "fierro-lewis")]
    FierroLewis,
}

/// Which kind of certificate (JSON `"method"`: `"lemma1"`, `"ellipsoid"`,
/// `"lemma1-infeasibility"`, `"shell"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Method {
    /// Lemma 1 with a common quadratic Lyapunov function.
    #[serde(rename = "lemma1")]
    Lemma1,
    /// An invariant attracting ellipsoid.
    #[serde(rename = "ellipsoid")]
    Ellipsoid,
    /// A proof that no Lemma 1 certificate exists.
    #[serde(rename = "lemma1-infeasibility")]
    Lemma1Infeasibility,
    /// `V = z(e)ᵀPz(e)` proven on the true dynamics by branch and bound (docs/math.md §9).
    #[serde(rename = "shell")]
    Shell,
}

impl Method {
    /// The JSON name.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Lemma1 => "lemma1",
            Method::Ellipsoid => "ellipsoid",
            Method::Lemma1Infeasibility => "lemma1-infeasibility",
            Method::Shell => "shell",
        }
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl PartialEq<&str> for Method {
    fn eq(&self, other: &&str) -> bool {
        self.name() == *other
    }
}

/// The `"embedding"` of a certificate: the polytopic model its inequalities were proven on
/// (`"e0"`, `"e1"`, as [`Embedding`]), or `"none"` — no polytope at all: the inequality was
/// proven on the true dynamics `f` itself (shell certificates, docs/math.md §9). A separate
/// type from [`Embedding`] so that the searches, which need a polytope, cannot be handed
/// `"none"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CertEmbedding {
    /// [`Embedding::E0`].
    E0,
    /// [`Embedding::E1`].
    E1,
    /// No polytope: proven on the true dynamics (JSON `"none"`).
    #[serde(rename = "none")]
    NoPolytope,
}

impl CertEmbedding {
    /// The polytopic model, `None` for [`CertEmbedding::NoPolytope`].
    pub fn polytope(&self) -> Option<Embedding> {
        match self {
            CertEmbedding::E0 => Some(Embedding::E0),
            CertEmbedding::E1 => Some(Embedding::E1),
            CertEmbedding::NoPolytope => None,
        }
    }

    /// `"e0"`, `"e1"` or `"none"`.
    pub fn name(&self) -> &'static str {
        match self {
            CertEmbedding::E0 => "e0",
            CertEmbedding::E1 => "e1",
            CertEmbedding::NoPolytope => "none",
        }
    }

    /// The validity label results on this model carry (`"nonlinear"` for `"none"`: the true
    /// dynamics).
    pub fn validity(&self) -> Validity {
        match self.polytope() {
            Some(e) => e.validity(),
            None => Validity::Nonlinear,
        }
    }
}

impl From<Embedding> for CertEmbedding {
    fn from(e: Embedding) -> Self {
        match e {
            Embedding::E0 => CertEmbedding::E0,
            Embedding::E1 => CertEmbedding::E1,
        }
    }
}

impl PartialEq<Embedding> for CertEmbedding {
    fn eq(&self, other: &Embedding) -> bool {
        self.polytope() == Some(*other)
    }
}

impl std::fmt::Display for CertEmbedding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Gains as stored in a certificate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainsJson {
    /// `k1`.
    pub k1: f64,
    /// `k2`.
    pub k2: f64,
    /// `k3`.
    pub k3: f64,
}

/// The parameter box as stored in a certificate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxJson {
    /// `μ`, lower bound of `v_ref`.
    pub mu: f64,
    /// `M_v`, upper bound of `v_ref`.
    pub m_v: f64,
    /// `M_ω`, bound of `|ω_ref|`.
    pub m_omega: f64,
    /// `M_σ`, bound of `|σ|`.
    pub m_sigma: f64,
}

/// The domain of the error on which a certificate's inequalities are claimed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Domain {
    /// The ball `‖e‖ < d`, written `{"ball": d}`.
    Ball(f64),
    /// The box `|e_i| ≤ d_i`, written `{"box": [d1, d2, d3]}`.
    Box([f64; 3]),
    /// The whole error space, written `"unbounded"`: used for results on the linearization
    /// E0, whose vertex inequalities do not depend on `e`.
    Unbounded,
}

/// A level `γ` of `V` that is either a number or unbounded (JSON has no infinity).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Level {
    /// A finite level.
    Value(f64),
    /// No bound: written as the string `"unbounded"`.
    Unbounded(UnboundedLabel),
}

/// The string `"unbounded"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum UnboundedLabel {
    /// `"unbounded"`.
    #[serde(rename = "unbounded")]
    Unbounded,
}

/// What the ellipsoid is made small in (JSON: `"norm"`, `"e1"`, `"e2"`, `"e3"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Objective {
    /// The radius of the smallest ball containing `E` (`1/sqrt(λ_min(P))`).
    Norm,
    /// The extent `sqrt((P⁻¹)_11)` of `E` along `e1`.
    E1,
    /// The extent along `e2`.
    E2,
    /// The extent along `e3`.
    E3,
}

impl Objective {
    /// The extent along `e_i` (`i` = 0, 1, 2).
    ///
    /// # Panics
    /// For `i > 2`.
    pub fn component(i: usize) -> Self {
        [Objective::E1, Objective::E2, Objective::E3][i]
    }

    /// The component index of a component objective (`None` for the norm).
    pub fn index(&self) -> Option<usize> {
        match self {
            Objective::Norm => None,
            Objective::E1 => Some(0),
            Objective::E2 => Some(1),
            Objective::E3 => Some(2),
        }
    }

    /// `norm`, `e1`, `e2` or `e3`.
    pub fn name(&self) -> &'static str {
        match self {
            Objective::Norm => "norm",
            Objective::E1 => "e1",
            Objective::E2 => "e2",
            Objective::E3 => "e3",
        }
    }

    /// Parses `norm`, `e1`, `e2`, `e3`.
    pub fn parse(s: &str) -> Option<Self> {
        [Objective::Norm, Objective::E1, Objective::E2, Objective::E3]
            .into_iter()
            .find(|o| o.name() == s)
    }
}

impl std::fmt::Display for Objective {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The claims of an invariant-ellipsoid certificate (docs/math.md §4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EllipsoidClaims {
    /// Where the vertex inequalities hold (`"unbounded"` for E0).
    pub domain: Domain,
    /// What was minimized (`norm`, `e1`, `e2`, `e3`); informational.
    pub objective: Objective,
    /// `P` of the ellipsoid `E = {eᵀPe ≤ 1}` (rows), symmetric.
    pub p: [[f64; 3]; 3],
    /// Decay rate: `V − 1 ≤ (V(t0) − 1) e^{−α (t − t0)}`.
    pub alpha: f64,
    /// `w̄ ≥ M_v M_σ`, the bound on the lateral perturbation `|w| = |v_ref σ|`.
    pub w_bar: f64,
    /// Certified ultimate bound on `‖e‖`: `P ⪰ I / radius²`.
    pub radius: f64,
    /// Certified ultimate bounds on `|e_i|`: `component_bounds[i]² ≥ (P⁻¹)_ii`.
    pub component_bounds: [f64; 3],
    /// Certified basin of attraction `{eᵀPe ≤ basin_gamma}` (`"unbounded"` for E0).
    pub basin_gamma: Level,
    /// The vertex matrices (rows), informational: `verify` recomputes them exactly.
    pub vertices: Vec<[[f64; 3]; 3]>,
    /// Relative back-off applied at export (informational).
    pub backoff: f64,
    /// E1 only: the factorization of `f` and the parameter intervals over `domain`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<E1Model>,
}

/// Solver bookkeeping (informational; never used by `verify`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverInfo {
    /// Status of the final solve (`solved`).
    pub status: String,
    /// Interior-point iterations summed over all solves.
    pub iterations: u32,
    /// Number of SDP solves (existence + κ search).
    pub solves: u32,
    /// Total solver time in seconds; `null` when timings were off.
    pub solve_time_s: Option<f64>,
}

/// Informational f64 margins of the exported constants (the exact margins are `verify`'s).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Margins {
    /// Relative back-off applied to c1, c2, c3.
    pub backoff: f64,
    /// `[λ_min(P) − c1, c2 − λ_max(P)]`.
    pub p_eigenvalues: [f64; 2],
    /// Per vertex: `λ_min(−(A_jᵀP + PA_j)) − c3`.
    pub lmi: Vec<f64>,
}

/// The claims of a Lemma 1 certificate (docs/math.md §3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lemma1Claims {
    /// The domain `D` of Lemma 1.
    pub domain: Domain,
    /// Lemma 1's `β ∈ (0, 1)`.
    pub beta: f64,
    /// `P` (rows), symmetric.
    pub p: [[f64; 3]; 3],
    /// `c1 I ⪯ P`.
    pub c1: f64,
    /// `P ⪯ c2 I`.
    pub c2: f64,
    /// `A_jᵀP + PA_j ⪯ −c3 I` at every vertex.
    pub c3: f64,
    /// `‖∂V/∂e‖ ≤ c4 ‖e‖` (`c4 ≥ 2 c2`).
    pub c4: f64,
    /// `ρ ≤ (c3/c4) sqrt(c1/c2)`.
    pub rho: f64,
    /// `δ ≥ M_v M_σ` (the bound on ‖g‖).
    pub delta: f64,
    /// `δ_max ≤ ρ β d`.
    pub delta_max: f64,
    /// Whether `M_v M_σ < ρ β d` (Lemma 1 applies).
    pub admissible: bool,
    /// Ultimate bound `u_b ≥ δ / (ρ β)`; `null` when not `admissible` (Lemma 1 then
    /// promises no bound; schema /1 files stored the number anyway, `verify` checks it as
    /// "the number only").
    pub u_b: Option<f64>,
    /// Certified basin `‖e(t0)‖ < basin_radius ≤ sqrt(c1/c2) d`; `null` when not
    /// `admissible` (as `u_b`).
    pub basin_radius: Option<f64>,
    /// Decay rate `γ ≤ (1 − β) c3 / (2 c2)`.
    pub decay_rate: f64,
    /// The vertex matrices (rows), informational: `verify` recomputes them exactly.
    pub vertices: Vec<[[f64; 3]; 3]>,
    /// Informational margins.
    pub margins: Margins,
    /// E1 only: the factorization of `f` and the parameter intervals over `domain`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<E1Model>,
}

impl Lemma1Claims {
    /// Lemma 1's domain radius `d` (the ball's radius; for a box `min d_i`); `None` for an
    /// unbounded domain (no Lemma 1 certificate has one).
    pub fn radius(&self) -> Option<f64> {
        match self.domain {
            Domain::Ball(d) => Some(d),
            Domain::Box(b) => Some(b[0].min(b[1]).min(b[2])),
            Domain::Unbounded => None,
        }
    }

    /// `sqrt(c1/c2)·d`, rounded down: the ball Lemma 1's basin is when the certificate is
    /// admissible (for a non-admissible one a ball of no promise, e.g. where `falsify`
    /// starts its trials).
    pub fn lyapunov_ball(&self) -> f64 {
        let d = self.radius().unwrap_or(0.0);
        (self.c1 / self.c2).sqrt() * d * (1.0 - 8.0 * f64::EPSILON)
    }
}

/// The claims of a proof that no common quadratic Lyapunov function exists for the vertices
/// of the stated model (`"method": "lemma1-infeasibility"`, docs/math.md §3): Farkas
/// multipliers `Z_j ⪰ 0`, one per vertex, with `Z_0 := Σ_j (A_j Z_j + Z_j A_jᵀ) ⪰ 0` and
/// `Σ_j tr Z_j > 0` (checked exactly by `verify`; see [`crate::certificate::verify`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InfeasibilityClaims {
    /// Where the vertex model holds (`"unbounded"` for E0, the model's box for E1).
    pub domain: Domain,
    /// `Z_j` (rows), one per vertex in the order of `vertices`, symmetric.
    pub z: Vec<[[f64; 3]; 3]>,
    /// The vertex matrices (rows), informational: `verify` recomputes them exactly.
    pub vertices: Vec<[[f64; 3]; 3]>,
    /// How well the solver's own ray met the conditions, in f64 (informational).
    pub ray: RayInfo,
    /// E1 only: the factorization of `f` and the parameter intervals over `domain`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<E1Model>,
}

/// The f64 quality of the solver's infeasibility ray, normalized to `max |Z| = 1`
/// (informational; the exact check is `verify`'s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RayInfo {
    /// `tr Z_0 + Σ_j tr Z_j`.
    pub trace: f64,
    /// `‖Z_0 − Z_t − Σ_j (A_j Z_j + Z_j A_jᵀ)‖_max` of the solver's blocks.
    pub residual: f64,
    /// Smallest eigenvalue over all blocks.
    pub min_eigenvalue: f64,
}

/// The claims of a shell certificate (`"method": "shell"`, docs/math.md §9): `V = z(e)ᵀPz(e)`
/// over the named `basis`, with `ψ = ∇V·(f + Bw) + α (V − 1) ≤ 0` on the shell
/// `{1 ≤ V ≤ γ_b} ∩ R` for every θ in the box (`w = −v_ref σ`), and `V > γ_b` on `∂R`.
/// Hence `{V ≤ γ_b} ∩ R` is invariant, `V(t) − 1 ≤ (V(t0) − 1) e^{−α (t − t0)}` while `V ≥ 1`,
/// and `{V ≤ 1} ∩ R` (inside `‖e‖ ≤ radius`, `|e_i| ≤ component_bounds[i]`) is invariant and
/// attracting. `verify` re-proves all of it from these numbers alone.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShellClaims {
    /// The basis `z(e)` by name (`quadratic`, `lifted`, `trig`, `quartic`).
    pub basis: Basis,
    /// `P` (`dim × dim` rows), symmetric, `P ⪰ 0`.
    pub p: Vec<Vec<f64>>,
    /// Decay rate `α > 0`.
    pub alpha: f64,
    /// `w̄ ≥ M_v M_σ`, the bound on `|w| = |v_ref σ|` (the proof itself uses `w = −v_ref σ`
    /// at the corners of the box, which `|w| ≤ w̄` covers).
    pub w_bar: f64,
    /// Basin level `γ_b > 1`.
    pub gamma_b: f64,
    /// Half-widths `r` of the proven region `R = Π [−r_i, r_i]`.
    pub region: [f64; 3],
    /// Sound upper bound of `‖e‖` over `{V ≤ 1} ∩ R`.
    pub radius: f64,
    /// Sound upper bounds of `|e_i|` over `{V ≤ 1} ∩ R`.
    pub component_bounds: [f64; 3],
    /// The proof's statistics (informational; `verify` re-runs the proof).
    pub proof: ShellProof,
}

/// The largest [`ShellProof::verify_max_cells`] `verify` grants (export writes twice the cells
/// its proofs used, capped here). A larger request is malformed input: the number comes from
/// the file, and the re-proof's time and memory grow with it, so the cap bounds what a
/// tampered file can make `verify` spend.
pub const MAX_VERIFY_CELLS: u64 = 500_000;

/// The smallest [`ShellProof::bound_tolerance`] `verify` accepts (the search writes `1e-3`).
/// The sublevel-set bounds refine until within the tolerance, so a finer one from a file would
/// make them spend the whole budget.
pub const MIN_BOUND_TOLERANCE: f64 = 1e-4;

/// Statistics of the branch-and-bound proof behind a shell certificate (informational,
/// except `verify_max_cells`, the cell budget `verify` grants the re-proof).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShellProof {
    /// Cells of the shell branch and bound.
    pub cells: u64,
    /// Cells of the proof of `V > γ_b` on the faces of `R`.
    pub region_cells: u64,
    /// Cells of the four sublevel-set bounds.
    pub bound_cells: u64,
    /// The worst certified upper bound of ψ over the proven cells (`≤ 0`).
    pub margin: f64,
    /// The largest sampled `ψ` at shell cell centres (a lower estimate of `max ψ`; `null` if
    /// none was sampled).
    pub sampled_max: Option<f64>,
    /// Wall-clock seconds of the proof; `null` when timings were off (`--reproducible`).
    pub time_s: Option<f64>,
    /// The cell budget of `verify`'s re-proof (shell and each sublevel bound).
    pub verify_max_cells: u64,
    /// The relative tolerance of the sublevel-set bounds.
    pub bound_tolerance: f64,
}

/// What was certified, tagged by `"method"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "lowercase")]
pub enum Claims {
    /// A Lemma 1 certificate with a common quadratic Lyapunov function.
    Lemma1(Lemma1Claims),
    /// An invariant attracting ellipsoid.
    Ellipsoid(EllipsoidClaims),
    /// A proof that no Lemma 1 certificate (no CQLF) exists for the model's vertices.
    #[serde(rename = "lemma1-infeasibility")]
    Lemma1Infeasibility(InfeasibilityClaims),
    /// `V = z(e)ᵀPz(e)` proven on the true dynamics (docs/math.md §9).
    Shell(ShellClaims),
}

/// A certificate as written to and read from JSON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Certificate {
    /// [`SCHEMA`] (or an older readable schema).
    pub schema: String,
    /// The slipcert version that wrote the file.
    pub tool_version: String,
    /// The controller.
    pub controller: Controller,
    /// Controller gains.
    pub gains: GainsJson,
    /// Parameter box Θ.
    #[serde(rename = "box")]
    pub param_box: BoxJson,
    /// The embedding (`"e0"`, `"e1"`; `"none"` for shell certificates).
    pub embedding: CertEmbedding,
    /// `"local"` for E0 (linearization) results, `"nonlinear"` for E1 and shell certificates.
    pub validity: crate::embedding::Validity,
    /// The claims.
    #[serde(flatten)]
    pub claims: Claims,
    /// Solver bookkeeping.
    pub solver: SolverInfo,
}

/// The rows of a 3×3 matrix, as stored in certificates.
pub fn rows(m: &nalgebra::Matrix3<f64>) -> [[f64; 3]; 3] {
    [
        [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
        [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
        [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
    ]
}

impl Certificate {
    /// Common header of a certificate made by this version, around its claims.
    pub fn header(
        gains: &Gains,
        pbox: &ParamBox,
        embedding: Embedding,
        claims: Claims,
        solver: SolverInfo,
    ) -> Self {
        Certificate {
            schema: SCHEMA.to_string(),
            tool_version: env!("CARGO_PKG_VERSION").to_string(),
            controller: Controller::FierroLewis,
            gains: GainsJson {
                k1: gains.k1(),
                k2: gains.k2(),
                k3: gains.k3(),
            },
            param_box: BoxJson {
                mu: pbox.mu(),
                m_v: pbox.m_v(),
                m_omega: pbox.m_omega(),
                m_sigma: pbox.m_sigma(),
            },
            embedding: embedding.into(),
            validity: embedding.validity(),
            claims,
            solver,
        }
    }

    /// Header of a shell certificate (embedding `"none"`, validity `"nonlinear"`).
    pub fn shell_header(
        gains: &Gains,
        pbox: &ParamBox,
        claims: ShellClaims,
        solver: SolverInfo,
    ) -> Self {
        let mut c = Self::header(gains, pbox, Embedding::E0, Claims::Shell(claims), solver);
        c.embedding = CertEmbedding::NoPolytope;
        c.validity = Validity::Nonlinear;
        c
    }

    /// The shell claims, if this is a shell certificate.
    pub fn shell_claims(&self) -> Option<&ShellClaims> {
        match &self.claims {
            Claims::Shell(c) => Some(c),
            _ => None,
        }
    }

    /// The Lemma 1 claims, if this is a Lemma 1 certificate.
    pub fn lemma1_claims(&self) -> Option<&Lemma1Claims> {
        match &self.claims {
            Claims::Lemma1(c) => Some(c),
            _ => None,
        }
    }

    /// The ellipsoid claims, if this is an ellipsoid certificate.
    pub fn ellipsoid_claims(&self) -> Option<&EllipsoidClaims> {
        match &self.claims {
            Claims::Ellipsoid(c) => Some(c),
            _ => None,
        }
    }

    /// The infeasibility claims, if this is a proof that no Lemma 1 certificate exists.
    pub fn infeasibility_claims(&self) -> Option<&InfeasibilityClaims> {
        match &self.claims {
            Claims::Lemma1Infeasibility(c) => Some(c),
            _ => None,
        }
    }

    /// Which kind of certificate this is.
    pub fn method(&self) -> Method {
        match &self.claims {
            Claims::Lemma1(_) => Method::Lemma1,
            Claims::Ellipsoid(_) => Method::Ellipsoid,
            Claims::Lemma1Infeasibility(_) => Method::Lemma1Infeasibility,
            Claims::Shell(_) => Method::Shell,
        }
    }

    /// The keys of this certificate that are informational, not claims: `verify` reads them
    /// (every key must be known) but checks nothing about them (issue 10: no claim key may
    /// pass silently, so these are named in its output).
    pub fn informational_keys(&self) -> &'static [&'static str] {
        match &self.claims {
            Claims::Lemma1(_) => &["tool_version", "solver", "margins"],
            Claims::Ellipsoid(_) => &["tool_version", "solver", "objective", "backoff"],
            Claims::Lemma1Infeasibility(_) => &["tool_version", "solver", "ray"],
            Claims::Shell(_) => &[
                "tool_version",
                "solver",
                "proof.cells",
                "proof.region_cells",
                "proof.bound_cells",
                "proof.margin",
                "proof.sampled_max",
                "proof.time_s",
            ],
        }
    }

    /// Pretty JSON with a trailing newline (the file format).
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("certificates serialize");
        s.push('\n');
        s
    }

    /// Parses one certificate. Errors name what is wrong (unreadable JSON, missing or
    /// mistyped field, unsupported schema).
    pub fn from_json(text: &str) -> Result<Self, FormatError> {
        Self::from_value(parse_strict(text)?)
    }

    fn from_value(v: serde_json::Value) -> Result<Self, FormatError> {
        check_schema(&v)?;
        serde_json::from_value(v).map_err(|e| FormatError::Json(e.to_string()))
    }
}

fn check_schema(v: &serde_json::Value) -> Result<(), FormatError> {
    match v.get("schema").and_then(|s| s.as_str()) {
        Some(s) if READABLE_SCHEMAS.contains(&s) => Ok(()),
        Some(other) => Err(FormatError::Schema(other.to_string())),
        None => Err(FormatError::Json("missing string field `schema`".into())),
    }
}

/// The keys of a certificate set file (`{"schema": …, "certificates": [ … ]}`); any other key
/// is refused: a claim next to the list would otherwise pass unchecked.
pub const SET_KEYS: &[&str] = &["schema", "certificates"];

/// The largest magnitude of a number in a certificate file (`1e100`).
///
/// Rule: every number in a certificate is `0` or has magnitude in
/// [`MIN_MAGNITUDE`]`..=`[`MAX_MAGNITUDE`]. No certificate slipcert writes comes near these
/// limits (its numbers describe a robot: gains, speeds, slip, Lyapunov matrices), while numbers
/// far outside them only serve to make the exact rationals of `verify` thousands of bits long
/// (a denormal `5e-324` is a 1074-bit fraction): refused up front, before any arithmetic.
pub const MAX_MAGNITUDE: f64 = 1e100;

/// The smallest magnitude of a nonzero number in a certificate file (`1e-100`; see
/// [`MAX_MAGNITUDE`]).
pub const MIN_MAGNITUDE: f64 = 1e-100;

/// The largest certificate file `verify` reads (4 MiB; the largest slipcert writes is a few
/// tens of kB).
pub const MAX_FILE_BYTES: u64 = 4 << 20;

/// Parses JSON text into a value, refusing what `serde_json` alone would accept silently: a
/// key that occurs twice in one object (`serde_json` keeps the last, a reader keeping the
/// first would see another claim) and numbers outside the magnitude rule of
/// [`MAX_MAGNITUDE`]. Nesting depth is bounded by `serde_json`'s recursion limit (128).
pub fn parse_strict(text: &str) -> Result<serde_json::Value, FormatError> {
    serde_json::from_str::<StrictValue>(text)
        .map(|v| v.0)
        .map_err(|e| FormatError::Json(e.to_string()))
}

/// A JSON value read by [`parse_strict`]'s rules.
struct StrictValue(serde_json::Value);

impl<'de> Deserialize<'de> for StrictValue {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(StrictVisitor)
    }
}

struct StrictVisitor;

fn check_magnitude<E: serde::de::Error>(x: f64) -> Result<f64, E> {
    let a = x.abs();
    if x == 0.0 || (MIN_MAGNITUDE..=MAX_MAGNITUDE).contains(&a) {
        Ok(x)
    } else {
        Err(E::custom(format!(
            "number {x:e} violates the rule: every number is 0 or has magnitude in [{MIN_MAGNITUDE:e}, {MAX_MAGNITUDE:e}]"
        )))
    }
}

impl<'de> serde::de::Visitor<'de> for StrictVisitor {
    type Value = StrictValue;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }

    fn visit_bool<E>(self, b: bool) -> Result<StrictValue, E> {
        Ok(StrictValue(b.into()))
    }

    fn visit_i64<E: serde::de::Error>(self, x: i64) -> Result<StrictValue, E> {
        check_magnitude::<E>(x as f64)?;
        Ok(StrictValue(x.into()))
    }

    fn visit_u64<E: serde::de::Error>(self, x: u64) -> Result<StrictValue, E> {
        check_magnitude::<E>(x as f64)?;
        Ok(StrictValue(x.into()))
    }

    fn visit_f64<E: serde::de::Error>(self, x: f64) -> Result<StrictValue, E> {
        let x = check_magnitude::<E>(x)?;
        serde_json::Number::from_f64(x)
            .map(|n| StrictValue(serde_json::Value::Number(n)))
            .ok_or_else(|| E::custom(format!("number {x} is not finite")))
    }

    fn visit_str<E>(self, s: &str) -> Result<StrictValue, E> {
        Ok(StrictValue(s.into()))
    }

    fn visit_string<E>(self, s: String) -> Result<StrictValue, E> {
        Ok(StrictValue(s.into()))
    }

    fn visit_unit<E>(self) -> Result<StrictValue, E> {
        Ok(StrictValue(serde_json::Value::Null))
    }

    fn visit_none<E>(self) -> Result<StrictValue, E> {
        Ok(StrictValue(serde_json::Value::Null))
    }

    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<StrictValue, A::Error> {
        let mut v = Vec::new();
        while let Some(StrictValue(x)) = seq.next_element()? {
            v.push(x);
        }
        Ok(StrictValue(serde_json::Value::Array(v)))
    }

    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<StrictValue, A::Error> {
        let mut m = serde_json::Map::new();
        while let Some(k) = map.next_key::<String>()? {
            if m.contains_key(&k) {
                return Err(serde::de::Error::custom(format!(
                    "duplicate key `{k}` (each key may occur once per object)"
                )));
            }
            let StrictValue(x) = map.next_value()?;
            m.insert(k, x);
        }
        Ok(StrictValue(serde_json::Value::Object(m)))
    }
}

/// A certificate file: one certificate, or several (`--method both`) written as
/// `{"schema": …, "certificates": [ … ]}`.
#[derive(Debug, Clone, PartialEq)]
pub struct CertificateFile {
    /// The certificates, in file order.
    pub certificates: Vec<Certificate>,
}

impl CertificateFile {
    /// Parses a file holding one certificate or a set.
    pub fn from_json(text: &str) -> Result<Self, FormatError> {
        let v = parse_strict(text)?;
        check_schema(&v)?;
        match v.get("certificates") {
            Some(serde_json::Value::Array(list)) => {
                if let Some(k) = v
                    .as_object()
                    .and_then(|m| m.keys().find(|k| !SET_KEYS.contains(&k.as_str())))
                {
                    return Err(FormatError::Json(format!(
                        "unknown key `{k}` in a certificate set (a set holds only `schema` and `certificates`)"
                    )));
                }
                if list.is_empty() {
                    return Err(FormatError::Json("empty `certificates` list".into()));
                }
                let certificates = list
                    .iter()
                    .enumerate()
                    .map(|(i, c)| {
                        Certificate::from_value(c.clone()).map_err(|e| match e {
                            FormatError::Json(m) => {
                                FormatError::Json(format!("certificates[{i}]: {m}"))
                            }
                            other => other,
                        })
                    })
                    .collect::<Result<_, _>>()?;
                Ok(CertificateFile { certificates })
            }
            Some(_) => Err(FormatError::Json("`certificates` must be a list".into())),
            None => Ok(CertificateFile {
                certificates: vec![Certificate::from_value(v)?],
            }),
        }
    }

    /// Pretty JSON: the certificate itself when there is one, a set otherwise.
    pub fn to_json(&self) -> String {
        if let [one] = self.certificates.as_slice() {
            return one.to_json();
        }
        let v = serde_json::json!({"schema": SCHEMA, "certificates": self.certificates});
        let mut s = serde_json::to_string_pretty(&v).expect("certificates serialize");
        s.push('\n');
        s
    }
}

/// Why a certificate file could not be read.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum FormatError {
    /// Not JSON, or a field is missing or of the wrong type.
    #[error("malformed certificate: {0}")]
    Json(String),
    /// A schema this version does not read.
    #[error("unsupported schema \"{0}\" (this slipcert reads slipcert-certificate/1 and /2)")]
    Schema(String),
}

#[cfg(test)]
mod tests {
    use super::*;

    const E0_BOTH: &str = include_str!("../../certificates/e0-both-straight-v0.6-msigma0.1.json");
    const SINGLE: &str = include_str!("../../certificates/e0-lemma1-sim2-box.json");

    fn json_err(r: Result<CertificateFile, FormatError>) -> String {
        match r {
            Err(FormatError::Json(m)) => m,
            other => panic!("expected a malformed-JSON error, got {other:?}"),
        }
    }

    /// Issue 10: `serde_json` keeps the last of two equal keys (`"admissible": true, …,
    /// "admissible": false` read as false); a reader keeping the first saw another claim.
    #[test]
    fn duplicate_keys_are_refused_at_any_depth() {
        let top = SINGLE.replacen(
            "\"admissible\": false,",
            "\"admissible\": true,\n  \"admissible\": false,",
            1,
        );
        assert_ne!(top, SINGLE);
        let m = json_err(CertificateFile::from_json(&top));
        assert!(m.contains("duplicate key `admissible`"), "{m}");
        let nested = SINGLE.replacen(
            "\"m_sigma\": 0.1",
            "\"m_sigma\": 0.2,\n    \"m_sigma\": 0.1",
            1,
        );
        assert_ne!(nested, SINGLE);
        let m = json_err(CertificateFile::from_json(&nested));
        assert!(
            m.contains("duplicate key `m_sigma`") && m.contains("line"),
            "{m}"
        );
        assert!(CertificateFile::from_json(SINGLE).is_ok());
    }

    /// Issue 10: a set file with a claim next to its list verified, the claim unread.
    #[test]
    fn a_set_file_holds_only_schema_and_certificates() {
        let extra = E0_BOTH.replacen("{\n", "{\n  \"admissible\": true,\n", 1);
        let m = json_err(CertificateFile::from_json(&extra));
        assert!(
            m.contains("unknown key `admissible` in a certificate set"),
            "{m}"
        );
        // and an unknown key inside one certificate names it
        let inner = SINGLE.replacen("{\n", "{\n  \"u_b_2\": 1.0,\n", 1);
        let m = json_err(CertificateFile::from_json(&inner));
        assert!(m.contains("unknown field `u_b_2`"), "{m}");
        assert_eq!(
            CertificateFile::from_json(E0_BOTH)
                .unwrap()
                .certificates
                .len(),
            2
        );
    }

    /// Issue 10: a 2.7 KB certificate with entries from 5e-324 to 1e308 stalled `verify` for
    /// 15 s in exact arithmetic on 2000-bit rationals; such magnitudes are refused up front.
    #[test]
    fn absurd_magnitudes_are_refused_by_a_stated_rule() {
        for bad in ["5e-324", "1e308", "-1e101", "1e-101"] {
            let t = SINGLE.replacen("\"beta\": 0.9", &format!("\"beta\": {bad}"), 1);
            let m = json_err(CertificateFile::from_json(&t));
            assert!(m.contains("magnitude in [1e-100, 1e100]"), "{bad}: {m}");
        }
        for ok in ["1e-100", "1e100", "0", "-0.0"] {
            let t = SINGLE.replacen("\"beta\": 0.9", &format!("\"beta\": {ok}"), 1);
            assert!(CertificateFile::from_json(&t).is_ok(), "{ok}");
        }
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_stack_overflow() {
        let deep = format!("{}{}", "[".repeat(100_000), "]".repeat(100_000));
        let m = json_err(CertificateFile::from_json(&deep));
        assert!(m.contains("recursion limit"), "{m}");
    }
}
