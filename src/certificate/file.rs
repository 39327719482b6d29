//! The certificate file format (JSON, schema `slipcert-certificate/1`).
//!
//! Every number is a plain JSON number written as the shortest decimal that round-trips
//! to the same f64 (`serde_json` with `float_roundtrip`), so a file read back gives
//! bit-identical values, and the exact verifier speaks about exactly those f64 values.
//! The same input gives a byte-identical file, except `solver.solve_time_s`, which is the
//! one measured quantity; it is `null` when the certificate was made with timings off
//! (`--reproducible`).

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::embedding::Embedding;
use crate::model::{Gains, ParamBox};

/// The schema identifier this version writes and reads.
pub const SCHEMA: &str = "slipcert-certificate/1";

/// Controller identifier: the Fierro–Lewis law (7).
pub const CONTROLLER: &str = "fierro-lewis";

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

/// The claims of a Lemma 1 certificate (DESIGN.md §3).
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
    /// Ultimate bound `u_b ≥ δ / (ρ β)`.
    pub u_b: f64,
    /// Certified basin `‖e(t0)‖ < basin_radius ≤ sqrt(c1/c2) d`.
    pub basin_radius: f64,
    /// Decay rate `γ ≤ (1 − β) c3 / (2 c2)`.
    pub decay_rate: f64,
    /// The vertex matrices (rows), informational: `verify` recomputes them exactly.
    pub vertices: Vec<[[f64; 3]; 3]>,
    /// Informational margins.
    pub margins: Margins,
}

/// What was certified, tagged by `"method"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "lowercase")]
pub enum Claims {
    /// A Lemma 1 certificate with a common quadratic Lyapunov function.
    Lemma1(Lemma1Claims),
}

/// A certificate as written to and read from JSON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Certificate {
    /// Always [`SCHEMA`].
    pub schema: String,
    /// The slipcert version that wrote the file.
    pub tool_version: String,
    /// Always [`CONTROLLER`].
    pub controller: String,
    /// Controller gains.
    pub gains: GainsJson,
    /// Parameter box Θ.
    #[serde(rename = "box")]
    pub param_box: BoxJson,
    /// Embedding name (`"e0"`).
    pub embedding: String,
    /// `"local"` for E0 (linearization) results.
    pub validity: String,
    /// The claims.
    #[serde(flatten)]
    pub claims: Claims,
    /// Solver bookkeeping.
    pub solver: SolverInfo,
}

/// Inputs of [`Certificate::lemma1`]: the claims without the informational margin struct.
#[derive(Debug, Clone, PartialEq)]
pub struct Lemma1Data {
    /// See [`Lemma1Claims::domain`].
    pub domain: Domain,
    /// See [`Lemma1Claims::beta`].
    pub beta: f64,
    /// See [`Lemma1Claims::p`].
    pub p: [[f64; 3]; 3],
    /// See [`Lemma1Claims::c1`].
    pub c1: f64,
    /// See [`Lemma1Claims::c2`].
    pub c2: f64,
    /// See [`Lemma1Claims::c3`].
    pub c3: f64,
    /// See [`Lemma1Claims::c4`].
    pub c4: f64,
    /// See [`Lemma1Claims::rho`].
    pub rho: f64,
    /// See [`Lemma1Claims::delta`].
    pub delta: f64,
    /// See [`Lemma1Claims::delta_max`].
    pub delta_max: f64,
    /// See [`Lemma1Claims::admissible`].
    pub admissible: bool,
    /// See [`Lemma1Claims::u_b`].
    pub u_b: f64,
    /// See [`Lemma1Claims::basin_radius`].
    pub basin_radius: f64,
    /// See [`Lemma1Claims::decay_rate`].
    pub decay_rate: f64,
    /// See [`Lemma1Claims::vertices`].
    pub vertices: Vec<[[f64; 3]; 3]>,
    /// See [`Margins::backoff`].
    pub backoff: f64,
    /// See [`Margins::p_eigenvalues`].
    pub p_eigenvalue_margins: [f64; 2],
    /// See [`Margins::lmi`].
    pub lmi_margins: Vec<f64>,
}

impl Certificate {
    /// Assembles a Lemma 1 certificate.
    pub fn lemma1(
        gains: &Gains,
        pbox: &ParamBox,
        embedding: Embedding,
        d: Lemma1Data,
        solver: SolverInfo,
    ) -> Self {
        Certificate {
            schema: SCHEMA.to_string(),
            tool_version: env!("CARGO_PKG_VERSION").to_string(),
            controller: CONTROLLER.to_string(),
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
            embedding: embedding.name().to_string(),
            validity: embedding.validity().to_string(),
            claims: Claims::Lemma1(Lemma1Claims {
                domain: d.domain,
                beta: d.beta,
                p: d.p,
                c1: d.c1,
                c2: d.c2,
                c3: d.c3,
                c4: d.c4,
                rho: d.rho,
                delta: d.delta,
                delta_max: d.delta_max,
                admissible: d.admissible,
                u_b: d.u_b,
                basin_radius: d.basin_radius,
                decay_rate: d.decay_rate,
                vertices: d.vertices,
                margins: Margins {
                    backoff: d.backoff,
                    p_eigenvalues: d.p_eigenvalue_margins,
                    lmi: d.lmi_margins,
                },
            }),
            solver,
        }
    }

    /// The Lemma 1 claims, if this is a Lemma 1 certificate.
    pub fn lemma1_claims(&self) -> Option<&Lemma1Claims> {
        match &self.claims {
            Claims::Lemma1(c) => Some(c),
        }
    }

    /// Pretty JSON with a trailing newline (the file format).
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("certificates serialize");
        s.push('\n');
        s
    }

    /// Parses a certificate file. Errors name what is wrong (unreadable JSON, missing or
    /// mistyped field, unsupported schema).
    pub fn from_json(text: &str) -> Result<Self, FormatError> {
        let v: serde_json::Value =
            serde_json::from_str(text).map_err(|e| FormatError::Json(e.to_string()))?;
        match v.get("schema").and_then(|s| s.as_str()) {
            Some(SCHEMA) => {}
            Some(other) => {
                return Err(FormatError::Schema(other.to_string()));
            }
            None => return Err(FormatError::Json("missing string field `schema`".into())),
        }
        serde_json::from_str(text).map_err(|e| FormatError::Json(e.to_string()))
    }
}

/// Why a certificate file could not be read.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FormatError {
    /// Not JSON, or a field is missing or of the wrong type.
    #[error("malformed certificate: {0}")]
    Json(String),
    /// A schema this version does not read.
    #[error("unsupported schema \"{0}\" (this slipcert reads \"{SCHEMA}\")")]
    Schema(String),
}
