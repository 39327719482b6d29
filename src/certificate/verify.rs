//! Exact re-check of a certificate (docs/math.md §6).
//!
//! Every claim is re-derived from the certificate's own inputs — gains, box, embedding,
//! domain, `β`, `P` and the constants — in exact rational arithmetic: each f64 in the file is
//! taken as the rational number it denotes. The vertex matrices are recomputed exactly
//! (the listed ones are only compared with their f64 recomputation), each matrix inequality
//! is decided by an exact LDLᵀ factorization, and each scalar claim by an exact comparison.
//! Neither the SDP solver nor any floating-point eigen-solver is used.
//!
//! All matrix inequalities of a certificate are checked *strictly* (positive definiteness),
//! which is stronger than the non-strict statements of Lemma 1.
//!
//! Shell certificates (`"method": "shell"`, docs/math.md §9) are re-proven by the interval
//! branch and bound of [`crate::certificate::bnb`] — outward-rounded, not exact
//! rationals, but every enclosure is rigorous — together with exact checks of `P`, `α`, `γ_b`
//! and `w̄` (module `shell` of this file's folder; [`SHELL_VERIFY`]).
//!
//! # Proofs that no Lemma 1 certificate exists
//!
//! Lemma 1's existence SDP (docs/math.md §3) asks for `P` and `t` with
//!
//! ```text
//! F_0 = P − I ⪰ 0,   F_t = tI − P ⪰ 0,   F_j = −(A_jᵀP + PA_j) − I ⪰ 0   (every vertex j).
//! ```
//!
//! Its Farkas alternative (Clarabel's certificate of primal infeasibility) is a set of
//! multipliers `Z_0, Z_t, Z_j ⪰ 0` with `Σ ⟨F_k(x) − F_k(0), Z_k⟩ = 0` for every `x` and
//! `Σ ⟨F_k(0), Z_k⟩ < 0`. Column by column: the `t` column gives `tr Z_t = 0`, hence
//! `Z_t = 0`; the `P` columns give the stationarity identity `Z_0 − Z_t = Σ_j (A_j Z_j + Z_j A_jᵀ)`;
//! the constant gives `tr Z_0 + Σ_j tr Z_j > 0`. A certificate of method
//! `lemma1-infeasibility` therefore stores only the `Z_j`; `verify` *defines*
//! `Z_0 := Σ_j (A_j Z_j + Z_j A_jᵀ)` exactly (so the identity holds by construction, with
//! `Z_t = 0`) and checks, exactly:
//!
//! 1. every `Z_j` is symmetric and `Z_j ⪰ 0` (pivoted LDLᵀ; a negative principal minor refutes);
//! 2. `Z_0 ⪰ 0`;
//! 3. `tr Z_0 + Σ_j tr Z_j > 0`.
//!
//! Why this proves that no CQLF exists: if `P ≻ 0` had `A_jᵀP + PA_j ≺ 0` at every vertex,
//! then (scaling `P`) `P ⪰ I` and `A_jᵀP + PA_j ⪯ −I`, and
//! `0 ≤ Σ_j ⟨−(A_jᵀP + PA_j) − I, Z_j⟩ = −⟨P, Z_0⟩ − Σ_j tr Z_j ≤ −tr Z_0 − Σ_j tr Z_j < 0`
//! (using `⟨AᵀP + PA, Z⟩ = ⟨P, AZ + ZAᵀ⟩` and `⟨P, Z_0⟩ ≥ ⟨I, Z_0⟩` for `P ⪰ I`, `Z_0 ⪰ 0`),
//! a contradiction. The vertices are re-derived from the certificate's inputs exactly as for
//! Lemma 1 certificates (E0 from the box; E1 from the stated intervals, which are first
//! checked to contain the parameters' ranges, so the proof is about a hull containing the
//! true one: no CQLF for the stated model).

use thiserror::Error;

use super::format::{
    CertEmbedding, Certificate, Claims, Domain, E1Model, EllipsoidClaims, InfeasibilityClaims,
    Lemma1Claims, Level,
};
use crate::embedding::e1::{check_intervals_exact, e1_vertices, e1_vertices_exact, E1Domain};
use crate::embedding::{box_corners, e0_vertex, e0_vertices, Embedding};
use crate::exact::{self, QMat, Q};
use crate::model::{Gains, InvalidValue, ParamBox};

#[cfg(test)]
mod proptests;
mod shell;

/// What `verify` does with a shell certificate, in one sentence (for reports).
pub const SHELL_VERIFY: &str = "P symmetric and P ⪰ 0 exactly, w̄ ≥ M_v·M_σ, α > 0, γ_b > 1 \
exactly; V > γ_b on ∂R and ψ ≤ 0 on the shell re-proven by interval branch and bound within the \
stated cell budget; the stated bounds ≥ the sound bounds of {V ≤ 1} ∩ R recomputed";

/// One checked claim.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// What was checked, e.g. `vertex 3 LMI: A_3ᵀP + PA_3 ⪯ −c3 I`.
    pub claim: String,
    /// Whether it holds exactly.
    pub passed: bool,
    /// The exact margin or, for a failure, by how much it fails.
    pub detail: String,
}

/// The outcome of a verification: every check, in order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VerifyReport {
    /// All checks performed.
    pub checks: Vec<Check>,
    /// Eigenvalue brackets computed so far (at most [`MAX_BRACKETS`] per certificate).
    brackets: u32,
}

/// How many failing matrix inequalities of one certificate get an eigenvalue bracket in their
/// report (the first one). The bracket is a bisection of exact LDLᵀ factorizations (60
/// halvings) and costs far more than the decision itself; a hostile file with many failing
/// LMIs would otherwise stall `verify`. The others report the failing LDLᵀ pivot only.
pub const MAX_BRACKETS: u32 = 1;

/// The largest entry, in bits (numerator plus denominator), of a matrix that gets an
/// eigenvalue bracket; a larger one reports "bracket not computed".
pub const MAX_BRACKET_BITS: u64 = 4096;

impl VerifyReport {
    /// True when every check passed.
    pub fn is_valid(&self) -> bool {
        !self.checks.is_empty() && self.checks.iter().all(|c| c.passed)
    }

    /// The failed checks.
    pub fn failures(&self) -> impl Iterator<Item = &Check> {
        self.checks.iter().filter(|c| !c.passed)
    }

    /// `claim: detail` of the first failed check.
    pub fn first_failure(&self) -> Option<String> {
        self.failures()
            .next()
            .map(|c| format!("{}: {}", c.claim, c.detail))
    }

    fn push(&mut self, claim: impl Into<String>, passed: bool, detail: impl Into<String>) {
        self.checks.push(Check {
            claim: claim.into(),
            passed,
            detail: detail.into(),
        });
    }
}

/// A certificate whose inputs are malformed (not a failed claim: the question cannot be
/// asked). The CLI maps this to exit code 2.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum VerifyError {
    /// An input value breaks its rule (gains, box, a non-finite number).
    #[error("invalid certificate input: {0}")]
    Invalid(#[from] InvalidValue),
    /// The inputs do not fit together (e.g. an E1 certificate without its model).
    #[error("invalid certificate input: {0}")]
    Input(String),
}

fn qf(x: f64, name: &'static str) -> Result<Q, VerifyError> {
    exact::q(x).map_err(|_| InvalidValue::not_finite(name, x).into())
}

fn dy(x: f64, name: &'static str) -> Result<exact::Dyadic, VerifyError> {
    exact::Dyadic::from_f64(x).map_err(|_| InvalidValue::not_finite(name, x).into())
}

/// The exact product of f64 values, as a reduced rational (dyadic arithmetic: no gcd per
/// factor).
fn product(xs: &[&exact::Dyadic]) -> Q {
    xs.iter()
        .fold(exact::Dyadic::from_integer(1), |acc, x| &acc * *x)
        .to_q()
}

/// Checks a certificate. `Err` only for malformed inputs; failed claims are in the report.
pub fn verify_certificate(cert: &Certificate) -> Result<VerifyReport, VerifyError> {
    // the controller and the embedding are enums: an unknown one is a format error
    let embedding = cert.embedding;
    let g = cert.gains;
    let gains = Gains::new(g.k1, g.k2, g.k3)?;
    let b = cert.param_box;
    let pbox = ParamBox::new(b.mu, b.m_v, b.m_omega, b.m_sigma)?;
    let mut report = VerifyReport::default();
    report.push(
        format!("validity label of embedding {}", embedding.name()),
        cert.validity == embedding.validity(),
        format!(
            "certificate says \"{}\", embedding {} supports \"{}\"",
            cert.validity,
            embedding.name(),
            embedding.validity()
        ),
    );
    let polytope = || {
        embedding.polytope().ok_or_else(|| {
            VerifyError::Input(format!(
                "a {} certificate needs a polytopic embedding (e0 or e1), not \"none\"",
                cert.method()
            ))
        })
    };
    match &cert.claims {
        Claims::Lemma1(c) => {
            let legacy = cert.schema == super::format::READABLE_SCHEMAS[0];
            verify_lemma1(&gains, &pbox, polytope()?, c, legacy, &mut report)?
        }
        Claims::Ellipsoid(c) => verify_ellipsoid(&gains, &pbox, polytope()?, c, &mut report)?,
        Claims::Lemma1Infeasibility(c) => {
            verify_infeasibility(&gains, &pbox, polytope()?, c, &mut report)?
        }
        Claims::Shell(c) => {
            report.push(
                "a shell certificate uses no polytope",
                embedding == CertEmbedding::NoPolytope,
                format!("embedding \"{embedding}\" (must be \"none\")"),
            );
            shell::verify_shell_claims(&gains, &pbox, c, &mut report)?
        }
    }
    Ok(report)
}

/// Convenience for the certificate search: verification of a certificate this crate made
/// (inputs are valid by construction; a malformed one yields a failing report).
pub fn verify(cert: &Certificate) -> VerifyReport {
    match verify_certificate(cert) {
        Ok(r) => r,
        Err(e) => {
            let mut r = VerifyReport::default();
            r.push("well-formed inputs", false, e.to_string());
            r
        }
    }
}

/// The vertex sets a certificate's inequalities are checked at: exact (for the LMIs) and
/// f64 (to compare with the listed ones).
struct Vertices {
    exact: Vec<QMat>,
    f64: Vec<nalgebra::Matrix3<f64>>,
}

/// The vertices of the certificate's model. For E1 this first checks, exactly, that the
/// stated parameter intervals contain the parameters' ranges over the stated box domain
/// (pushing one check per interval end); the vertices are then those of the stated intervals.
fn model_vertices(
    embedding: Embedding,
    gains: &Gains,
    pbox: &ParamBox,
    domain: &Domain,
    model: Option<&E1Model>,
    report: &mut VerifyReport,
) -> Result<Vertices, VerifyError> {
    match (embedding, model) {
        (Embedding::E0, None) => {
            // the entries are ring expressions in f64 data: dyadic, computed without a gcd
            // per operation and converted to the same reduced rationals
            let k1 = dy(gains.k1(), "k1")?;
            let k2 = dy(gains.k2(), "k2")?;
            let k3 = dy(gains.k3(), "k3")?;
            let corners = box_corners(
                &dy(pbox.mu(), "mu")?,
                &dy(pbox.m_v(), "m_v")?,
                &dy(pbox.m_omega(), "m_omega")?,
                &dy(pbox.m_sigma(), "m_sigma")?,
            );
            Ok(Vertices {
                exact: crate::embedding::distinct(
                    corners
                        .iter()
                        .map(|[v, w, s]| {
                            let a = e0_vertex(&k1, &k2, &k3, v, w, s);
                            QMat::from_fn(3, 3, |i, j| a[i][j].to_q())
                        })
                        .collect(),
                ),
                f64: e0_vertices(gains, pbox),
            })
        }
        (Embedding::E0, Some(_)) => Err(VerifyError::Input(
            "an E0 certificate has no E1 model".into(),
        )),
        (Embedding::E1, None) => Err(VerifyError::Input(
            "an E1 certificate needs its model (factorization and intervals)".into(),
        )),
        (Embedding::E1, Some(m)) => {
            let (f, iv) = m.parse().map_err(|e| VerifyError::Input(e.to_string()))?;
            let dom = match domain {
                Domain::Box(d) => E1Domain::Box(*d),
                other => {
                    return Err(VerifyError::Input(format!(
                        "an E1 certificate's domain is a box, not {other:?}"
                    )))
                }
            };
            for c in check_intervals_exact(gains, pbox, &dom, &iv, f) {
                report.push(c.claim, c.passed, c.detail);
            }
            let exact =
                e1_vertices_exact(gains, &iv, f).map_err(|e| VerifyError::Input(e.to_string()))?;
            Ok(Vertices {
                exact,
                f64: e1_vertices(gains, &iv, f),
            })
        }
    }
}

/// Describes a positive-definiteness test of `m` (claim text given); pushes the check.
fn check_pd(report: &mut VerifyReport, claim: String, m: &QMat) {
    match exact::check_positive_definite(m) {
        Ok(exact::Definiteness::PositiveDefinite { min_pivot }) => {
            report.push(
                claim,
                true,
                format!("smallest LDLᵀ pivot {}", exact::fmt_q(&min_pivot)),
            );
        }
        Ok(exact::Definiteness::NotPositiveDefinite { index, pivot }) => {
            let bits = m
                .as_slice()
                .iter()
                .map(|x| x.numer().bits() + x.denom().bits())
                .max()
                .unwrap_or(0);
            let how = if report.brackets >= MAX_BRACKETS || bits > MAX_BRACKET_BITS {
                "; eigenvalue bracket not computed (only for the first failing inequality)"
                    .to_string()
            } else {
                report.brackets += 1;
                match exact::min_eigenvalue_bracket(m, 60) {
                    Ok(br) => format!(
                        "; smallest eigenvalue in [{}, {}]",
                        exact::fmt_q(&br.lo),
                        exact::fmt_q(&br.hi)
                    ),
                    Err(_) => String::new(),
                }
            };
            report.push(
                claim,
                false,
                format!(
                    "not positive definite: LDLᵀ pivot {} is {}{how}",
                    index + 1,
                    exact::fmt_q(&pivot)
                ),
            );
        }
        Err(e) => report.push(claim, false, e.to_string()),
    }
}

/// `lhs ≤ rhs` exactly, reported with the relative gap.
fn check_le(report: &mut VerifyReport, claim: &str, lhs: &Q, rhs: &Q, strict: bool) {
    let ok = if strict { lhs < rhs } else { lhs <= rhs };
    let (l, r) = (exact::to_f64(lhs), exact::to_f64(rhs));
    let detail = if ok {
        format!(
            "{} {} {}",
            exact::fmt_q(lhs),
            if strict { "<" } else { "≤" },
            exact::fmt_q(rhs)
        )
    } else {
        let rel = if r != 0.0 {
            (l - r) / r.abs()
        } else {
            f64::INFINITY
        };
        format!(
            "fails: {} > {} (by {:.3e}, relative {:.3e})",
            exact::fmt_q(lhs),
            exact::fmt_q(rhs),
            l - r,
            rel
        )
    };
    report.push(claim, ok, detail);
}

/// Compares the listed (informational) vertices with their f64 recomputation, as sets of
/// exact matrices: the order of the list does not matter, nor `-0.0` against `0.0` (the same
/// rational). Returns, when they match, the index of each listed vertex among the recomputed.
fn check_listed_vertices(
    report: &mut VerifyReport,
    f: &[nalgebra::Matrix3<f64>],
    listed: &[[[f64; 3]; 3]],
) -> Option<Vec<usize>> {
    // `x + 0.0` maps -0.0 to 0.0 and leaves every other f64 alone: equal bits ⇔ equal rationals
    let key = |m: [[f64; 3]; 3]| m.map(|r| r.map(|x| (x + 0.0).to_bits()));
    let mut recomputed: Vec<_> = f
        .iter()
        .map(|a| key(crate::certificate::format::rows(a)))
        .collect();
    let listed_keys: Vec<_> = listed.iter().map(|m| key(*m)).collect();
    let perm: Option<Vec<usize>> = listed_keys
        .iter()
        .map(|l| recomputed.iter().position(|r| r == l))
        .collect();
    recomputed.sort_unstable();
    recomputed.dedup();
    let mut l_sorted = listed_keys.clone();
    l_sorted.sort_unstable();
    l_sorted.dedup();
    let ok = listed.len() == f.len() && l_sorted == recomputed && perm.is_some();
    report.push(
        "listed vertex matrices are those of the stated gains and box",
        ok,
        if ok {
            format!("{} vertices match", f.len())
        } else {
            "the listed vertices differ from the ones recomputed from gains and box".to_string()
        },
    );
    if ok {
        perm
    } else {
        None
    }
}

/// `P` as an exact matrix; pushes the symmetry check and returns `None` if it fails.
fn exact_p(report: &mut VerifyReport, p: &[[f64; 3]; 3]) -> Result<Option<QMat>, VerifyError> {
    let mut pq = QMat::zeros(3, 3);
    for (i, row) in p.iter().enumerate() {
        for (j, x) in row.iter().enumerate() {
            pq.set(i, j, qf(*x, "p")?);
        }
    }
    let sym = pq.is_symmetric();
    report.push(
        "P is symmetric",
        sym,
        match pq.first_asymmetry() {
            None => "exactly".to_string(),
            Some((i, j)) => format!("P[{i}][{j}] = {} but P[{j}][{i}] = {}", p[i][j], p[j][i]),
        },
    );
    Ok(sym.then_some(pq))
}

/// Describes a positive-semidefiniteness test of `m`; pushes the check.
fn check_psd(report: &mut VerifyReport, claim: String, m: &QMat) {
    match exact::check_positive_semidefinite(m) {
        Ok(exact::Semidefiniteness::PositiveSemidefinite { rank }) => {
            report.push(claim, true, format!("positive semidefinite, rank {rank}"))
        }
        Ok(exact::Semidefiniteness::NotPositiveSemidefinite { minor, determinant }) => report.push(
            claim,
            false,
            format!(
                "not positive semidefinite: the principal minor on {minor:?} is {}",
                exact::fmt_q(&determinant)
            ),
        ),
        Err(e) => report.push(claim, false, e.to_string()),
    }
}

/// The exact check of a proof that no CQLF exists (module docs).
fn verify_infeasibility(
    gains: &Gains,
    pbox: &ParamBox,
    embedding: Embedding,
    c: &InfeasibilityClaims,
    report: &mut VerifyReport,
) -> Result<(), VerifyError> {
    match (embedding, &c.domain) {
        (Embedding::E0, Domain::Unbounded) | (Embedding::E1, Domain::Box(_)) => {}
        (e, d) => {
            return Err(VerifyError::Input(format!(
                "a Lemma 1 infeasibility proof on {} needs a{} domain, not {d:?}",
                e.name(),
                if e == Embedding::E0 {
                    "n \"unbounded\""
                } else {
                    " box"
                }
            )))
        }
    }
    let verts = model_vertices(embedding, gains, pbox, &c.domain, c.model.as_ref(), report)?;
    // Z_j pairs with the j-th *listed* vertex (whatever order the list has)
    let exact: Vec<QMat> = match check_listed_vertices(report, &verts.f64, &c.vertices) {
        Some(perm) if verts.f64.len() == verts.exact.len() => {
            perm.iter().map(|&i| verts.exact[i].clone()).collect()
        }
        _ => verts.exact.clone(),
    };
    if c.z.len() != exact.len() {
        report.push(
            "one multiplier Z_j per vertex",
            false,
            format!("{} multipliers for {} vertices", c.z.len(), exact.len()),
        );
        return Ok(());
    }
    let mut z0 = QMat::zeros(3, 3);
    let mut trace = Q::from_integer(0.into());
    for (k, (a, zr)) in exact.iter().zip(&c.z).enumerate() {
        let mut z = QMat::zeros(3, 3);
        for (i, row) in zr.iter().enumerate() {
            for (j, x) in row.iter().enumerate() {
                z.set(i, j, qf(*x, "z")?);
            }
        }
        if let Some((i, j)) = z.first_asymmetry() {
            report.push(
                format!("Z_{} is symmetric", k + 1),
                false,
                format!("Z[{i}][{j}] = {} but Z[{j}][{i}] = {}", zr[i][j], zr[j][i]),
            );
            return Ok(());
        }
        check_psd(report, format!("vertex {}: Z_{} ⪰ 0", k + 1, k + 1), &z);
        for i in 0..3 {
            trace += z.get(i, i);
        }
        let az = a.mul(&z).expect("3×3");
        z0 = z0
            .add(&az)
            .and_then(|m| m.add(&az.transpose()))
            .expect("3×3");
    }
    check_psd(
        report,
        "stationarity: Z_0 := Σ_j (A_j Z_j + Z_j A_jᵀ) ⪰ 0".into(),
        &z0,
    );
    for i in 0..3 {
        trace += z0.get(i, i);
    }
    let zero = Q::from_integer(0.into());
    report.push(
        "tr Z_0 + Σ_j tr Z_j > 0",
        trace > zero,
        format!("= {}", exact::fmt_q(&trace)),
    );
    Ok(())
}

fn verify_ellipsoid(
    gains: &Gains,
    pbox: &ParamBox,
    embedding: Embedding,
    c: &EllipsoidClaims,
    report: &mut VerifyReport,
) -> Result<(), VerifyError> {
    let zero = Q::from_integer(0.into());
    let one = Q::from_integer(1.into());
    let basin = match (embedding, &c.domain, &c.basin_gamma) {
        (Embedding::E0, Domain::Unbounded, Level::Unbounded(_)) => None,
        (Embedding::E0, d, g) => {
            return Err(VerifyError::Input(format!(
                "an E0 ellipsoid certificate has domain \"unbounded\" and basin_gamma \"unbounded\", not {d:?} and {g:?}"
            )))
        }
        (Embedding::E1, Domain::Box(d), Level::Value(g)) => Some((*d, *g)),
        (Embedding::E1, d, g) => {
            return Err(VerifyError::Input(format!(
                "an E1 ellipsoid certificate has a box domain and a numeric basin_gamma, not {d:?} and {g:?}"
            )))
        }
    };
    let verts = model_vertices(embedding, gains, pbox, &c.domain, c.model.as_ref(), report)?;
    check_listed_vertices(report, &verts.f64, &c.vertices);
    let Some(pq) = exact_p(report, &c.p)? else {
        return Ok(());
    };
    let alpha = qf(c.alpha, "alpha")?;
    let w_bar = qf(c.w_bar, "w_bar")?;
    report.push("alpha > 0", alpha > zero, format!("alpha = {}", c.alpha));
    report.push("w_bar > 0", w_bar > zero, format!("w_bar = {}", c.w_bar));
    if !(alpha > zero && w_bar > zero) {
        return Ok(());
    }
    let w_exact = &qf(pbox.m_v(), "m_v")? * &qf(pbox.m_sigma(), "m_sigma")?;
    check_le(report, "w_bar ≥ M_v·M_σ", &w_exact, &w_bar, false);
    // −M_j = −[[AᵀP + PA + αP, PB], [BᵀP, −α/w̄²]] ≻ 0 at every vertex
    let corner = -(&alpha / (&w_bar * &w_bar));
    let pb = QMat::from_fn(3, 1, |i, _| pq.get(i, 1).clone());
    for (k, a) in verts.exact.iter().enumerate() {
        let x = a
            .transpose()
            .mul(&pq)
            .and_then(|m| m.add(&pq.mul(a)?))
            .and_then(|m| m.add(&pq.scale(&alpha)))
            .expect("3×3");
        let m = QMat::bordered(&x, &pb, &corner).expect("4×4");
        check_pd(
            report,
            format!(
                "vertex {} LMI: [[A_{}ᵀP + PA_{} + αP, PB], [BᵀP, −α/w̄²]] ≺ 0",
                k + 1,
                k + 1,
                k + 1
            ),
            &m.neg(),
        );
    }
    // ‖e‖ ≤ radius on E:  P − I/radius² ≻ 0
    let r = qf(c.radius, "radius")?;
    report.push("radius > 0", r > zero, format!("radius = {}", c.radius));
    if r > zero {
        let inv_r2 = &one / (&r * &r);
        check_pd(
            report,
            "P ≻ I/radius²".into(),
            &pq.sub(&QMat::identity(3).scale(&inv_r2)).expect("3×3"),
        );
    }
    // |e_i| ≤ b_i on E:  b_i² ≥ (P⁻¹)_ii
    match pq.inverse() {
        Ok(pinv) => {
            if let Some((d, g)) = basin {
                // the basin {V ≤ γ_b} (which contains E: γ_b ≥ 1) lies in the box domain:
                // γ_b (P⁻¹)_ii ≤ d_i², so trajectories from it never leave the model's domain
                let qg = qf(g, "basin_gamma")?;
                check_le(
                    report,
                    "basin_gamma ≥ 1 (E inside the basin)",
                    &one,
                    &qg,
                    false,
                );
                for (i, di) in d.iter().enumerate() {
                    let di = qf(*di, "domain")?;
                    check_le(
                        report,
                        &format!("basin inside the domain: basin_gamma·(P⁻¹)_{i}{i} ≤ d_{i}²"),
                        &(&qg * pinv.get(i, i)),
                        &(&di * &di),
                        false,
                    );
                }
            }
            for i in 0..3 {
                let b = qf(c.component_bounds[i], "component_bounds")?;
                // b_i² ≥ (P⁻¹)_ii alone would certify |e_i| ≤ −b_i
                report.push(
                    format!("component_bounds[{i}] > 0"),
                    b > zero,
                    format!("component_bounds[{i}] = {}", c.component_bounds[i]),
                );
                check_le(
                    report,
                    &format!("component_bounds[{i}]² ≥ (P⁻¹)_{i}{i}"),
                    pinv.get(i, i),
                    &(&b * &b),
                    false,
                );
            }
        }
        Err(e) => report.push("P is invertible", false, e.to_string()),
    }
    Ok(())
}

fn verify_lemma1(
    gains: &Gains,
    pbox: &ParamBox,
    embedding: Embedding,
    c: &Lemma1Claims,
    legacy: bool,
    report: &mut VerifyReport,
) -> Result<(), VerifyError> {
    let d = match (embedding, c.domain) {
        (Embedding::E0, Domain::Ball(d)) => d,
        (Embedding::E1, Domain::Box(b)) => b[0].min(b[1]).min(b[2]),
        (e, other) => {
            return Err(VerifyError::Input(format!(
                "a Lemma 1 certificate on {} needs a {} domain, not {other:?}",
                e.name(),
                if e == Embedding::E0 { "ball" } else { "box" }
            )))
        }
    };
    if !(d.is_finite() && d > 0.0) {
        return Err(VerifyError::Input(format!(
            "domain radius {d} violates the rule d > 0"
        )));
    }
    if !(c.beta > 0.0 && c.beta < 1.0) {
        return Err(VerifyError::Input(format!(
            "beta = {} violates the rule 0 < beta < 1",
            c.beta
        )));
    }
    match (c.admissible, c.u_b.is_some() && c.basin_radius.is_some()) {
        (true, false) => {
            return Err(VerifyError::Input(
                "an admissible Lemma 1 certificate states u_b and basin_radius (numbers, not null)"
                    .into(),
            ))
        }
        (false, _) if !legacy && (c.u_b.is_some() || c.basin_radius.is_some()) => {
            return Err(VerifyError::Input(
                "u_b and basin_radius are null when admissible is false (Lemma 1 then promises no bound)"
                    .into(),
            ))
        }
        _ => {}
    }
    let c1 = qf(c.c1, "c1")?;
    let c2 = qf(c.c2, "c2")?;
    let c3 = qf(c.c3, "c3")?;
    let c4 = qf(c.c4, "c4")?;
    let rho = qf(c.rho, "rho")?;
    let zero = Q::from_integer(0.into());
    // the derived numbers are products of f64 data: dyadic arithmetic (module `exact`)
    let (dd, dbeta) = (dy(d, "domain")?, dy(c.beta, "beta")?);
    let (dc1, dc2, dc3, dc4) = (
        dy(c.c1, "c1")?,
        dy(c.c2, "c2")?,
        dy(c.c3, "c3")?,
        dy(c.c4, "c4")?,
    );
    let drho = dy(c.rho, "rho")?;
    let (one, two) = (
        exact::Dyadic::from_integer(1),
        exact::Dyadic::from_integer(2),
    );

    let verts = model_vertices(embedding, gains, pbox, &c.domain, c.model.as_ref(), report)?;
    check_listed_vertices(report, &verts.f64, &c.vertices);
    let Some(pq) = exact_p(report, &c.p)? else {
        return Ok(());
    };
    report.push("c1 > 0", c1 > zero, format!("c1 = {}", c.c1));
    report.push("c3 > 0", c3 > zero, format!("c3 = {}", c.c3));
    let i3 = QMat::identity(3);
    check_pd(
        report,
        "c1 I ≺ P".into(),
        &pq.sub(&i3.scale(&c1)).expect("3×3"),
    );
    check_pd(
        report,
        "P ≺ c2 I".into(),
        &i3.scale(&c2).sub(&pq).expect("3×3"),
    );
    for (k, a) in verts.exact.iter().enumerate() {
        let lyap = a
            .transpose()
            .mul(&pq)
            .expect("3×3")
            .add(&pq.mul(a).expect("3×3"))
            .expect("3×3");
        // −(AᵀP + PA) − c3 I ≻ 0
        let m = lyap.neg().sub(&i3.scale(&c3)).expect("3×3");
        check_pd(
            report,
            format!("vertex {} LMI: A_{}ᵀP + PA_{} ≺ −c3 I", k + 1, k + 1, k + 1),
            &m,
        );
    }

    // Derived numbers.
    check_le(report, "c4 ≥ 2 c2", &product(&[&two, &dc2]), &c4, false);
    report.push("rho > 0", rho > zero, format!("rho = {}", c.rho));
    // rho ≤ (c3/c4) sqrt(c1/c2)  ⇔  rho² c4² c2 ≤ c3² c1  (all positive)
    check_le(
        report,
        "rho ≤ (c3/c4)·sqrt(c1/c2)",
        &product(&[&drho, &drho, &dc4, &dc4, &dc2]),
        &product(&[&dc3, &dc3, &dc1]),
        false,
    );
    let delta_exact = product(&[&dy(pbox.m_v(), "m_v")?, &dy(pbox.m_sigma(), "m_sigma")?]);
    let rho_beta_d = product(&[&drho, &dbeta, &dd]);
    check_le(
        report,
        "delta ≥ M_v·M_σ",
        &delta_exact,
        &qf(c.delta, "delta")?,
        false,
    );
    let positive = |report: &mut VerifyReport, name: &str, x: f64| {
        report.push(format!("{name} > 0"), x > 0.0, format!("{name} = {x}"));
    };
    positive(report, "delta_max", c.delta_max);
    check_le(
        report,
        "delta_max ≤ rho·beta·d",
        &qf(c.delta_max, "delta_max")?,
        &rho_beta_d,
        false,
    );
    if c.admissible {
        check_le(
            report,
            "admissible: M_v·M_σ < rho·beta·d",
            &delta_exact,
            &rho_beta_d,
            true,
        );
    }
    // Not admissible: Lemma 1 promises nothing for this slip. Schema /2 files then state
    // u_b and basin_radius as null; schema /1 files stored the numbers, which are still
    // checked, labelled as no guarantee.
    let unheld = if c.admissible {
        ""
    } else {
        " (not admissible: no guarantee, the number only)"
    };
    if let Some(u_b) = c.u_b {
        // An ultimate bound is reached in finite time. u_b = 0 only as a limit: accepted
        // exactly when M_v·M_σ = 0, and then read as exponential stability (docs/math.md §3).
        report.push(
            "u_b > 0, or u_b = 0 with M_v·M_σ = 0 (exponential stability: e(t) → 0 at decay_rate, 0 only as a limit)",
            u_b > 0.0 || (u_b == 0.0 && delta_exact == zero),
            format!("u_b = {u_b}, M_v·M_σ = {}", exact::fmt_q(&delta_exact)),
        );
        // u_b ≥ δ/(ρβ)  ⇔  δ ≤ u_b ρ β
        check_le(
            report,
            &format!("u_b ≥ M_v·M_σ/(rho·beta){unheld}"),
            &delta_exact,
            &product(&[&dy(u_b, "u_b")?, &drho, &dbeta]),
            false,
        );
    }
    if let Some(basin_radius) = c.basin_radius {
        // basin ≤ sqrt(c1/c2) d  ⇔  basin² c2 ≤ c1 d²
        let basin = dy(basin_radius, "basin_radius")?;
        positive(report, "basin_radius", basin_radius);
        check_le(
            report,
            &format!("basin_radius ≤ sqrt(c1/c2)·d{unheld}"),
            &product(&[&basin, &basin, &dc2]),
            &product(&[&dc1, &dd, &dd]),
            false,
        );
    }
    // γ ≤ (1 − β) c3 / (2 c2)  ⇔  2 c2 γ ≤ (1 − β) c3
    positive(report, "decay_rate", c.decay_rate);
    check_le(
        report,
        &format!("decay_rate ≤ (1 − beta)·c3/(2 c2){unheld}"),
        &product(&[&two, &dc2, &dy(c.decay_rate, "decay_rate")?]),
        &product(&[&(one - dbeta), &dc3]),
        false,
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::certificate::lemma1::{certify, Lemma1Config, Lemma1Outcome};

    /// An admissible Lemma 1 certificate (M_v·M_σ = 0.003 < ρβd ≈ 0.0066).
    fn cert() -> Certificate {
        let b = ParamBox::new(0.1, 0.6, 0.7, 0.005).unwrap();
        match certify(
            &Gains::PAPER,
            &b,
            &Lemma1Config {
                record_time: false,
                ..Lemma1Config::default()
            },
        )
        .unwrap()
        {
            Lemma1Outcome::Certified(c) => *c,
            other => panic!("{other:?}"),
        }
    }

    fn claims(c: &mut Certificate) -> &mut Lemma1Claims {
        match &mut c.claims {
            Claims::Lemma1(l) => l,
            _ => unreachable!("a Lemma 1 certificate"),
        }
    }

    fn failed(c: &Certificate) -> Vec<String> {
        verify_certificate(c)
            .unwrap()
            .failures()
            .map(|f| f.claim.clone())
            .collect()
    }

    #[test]
    fn exported_certificate_verifies_and_survives_json() {
        let c = cert();
        assert!(verify_certificate(&c).unwrap().is_valid());
        let back = Certificate::from_json(&c.to_json()).unwrap();
        assert_eq!(back, c);
        assert!(verify_certificate(&back).unwrap().is_valid());
    }

    #[test]
    fn one_changed_entry_of_p_is_rejected() {
        let mut c = cert();
        claims(&mut c).p[0][1] *= 1.0 + 1e-12;
        assert_eq!(failed(&c), vec!["P is symmetric".to_string()]);
        // growing the largest diagonal entry by 1% pushes λ_max(P) past c2; shrinking the
        // smallest by 1% pushes λ_min(P) below c1
        let c = cert();
        let diag = |c: &Certificate| {
            let p = c.lemma1_claims().unwrap().p;
            [p[0][0], p[1][1], p[2][2]]
        };
        let d = diag(&c);
        let imax = (0..3).max_by(|&a, &b| d[a].total_cmp(&d[b])).unwrap();
        let imin = (0..3).min_by(|&a, &b| d[a].total_cmp(&d[b])).unwrap();
        let mut up = c.clone();
        claims(&mut up).p[imax][imax] *= 1.01;
        assert!(
            failed(&up).contains(&"P ≺ c2 I".to_string()),
            "{:?}",
            failed(&up)
        );
        let mut down = c;
        claims(&mut down).p[imin][imin] *= 0.99;
        assert!(
            failed(&down).contains(&"c1 I ≺ P".to_string()),
            "{:?}",
            failed(&down)
        );
    }

    #[test]
    fn inflated_c3_fails_a_vertex_lmi() {
        let mut c = cert();
        claims(&mut c).c3 *= 1.01;
        let f = failed(&c);
        assert!(!f.is_empty());
        assert!(f.iter().all(|s| s.starts_with("vertex ")), "{f:?}");
        let r = verify_certificate(&c).unwrap();
        let first = r.failures().next().unwrap();
        assert!(
            first.detail.contains("smallest eigenvalue in ["),
            "{}",
            first.detail
        );
    }

    #[test]
    fn widened_box_is_rejected() {
        let mut c = cert();
        c.param_box.m_sigma = 0.2;
        let f = failed(&c);
        assert!(
            f.contains(&"listed vertex matrices are those of the stated gains and box".to_string())
        );
        assert!(f.contains(&"delta ≥ M_v·M_σ".to_string()), "{f:?}");
    }

    #[test]
    fn inflated_derived_numbers_are_rejected() {
        for (name, edit) in [
            (
                "rho ≤ (c3/c4)·sqrt(c1/c2)",
                (|l: &mut Lemma1Claims| l.rho *= 1.001) as fn(&mut Lemma1Claims),
            ),
            ("u_b ≥ M_v·M_σ/(rho·beta)", |l| {
                l.u_b = l.u_b.map(|x| x * 0.999)
            }),
            ("basin_radius ≤ sqrt(c1/c2)·d", |l| {
                l.basin_radius = l.basin_radius.map(|x| x * 1.001)
            }),
            ("decay_rate ≤ (1 − beta)·c3/(2 c2)", |l| {
                l.decay_rate *= 1.001
            }),
            ("c4 ≥ 2 c2", |l| l.c4 *= 0.999),
        ] {
            let mut c = cert();
            edit(claims(&mut c));
            assert!(
                failed(&c).iter().any(|f| f.starts_with(name)),
                "{name}: {:?}",
                failed(&c)
            );
        }
    }

    #[test]
    fn false_validity_label_is_rejected() {
        let mut c = cert();
        c.validity = crate::embedding::Validity::Nonlinear;
        assert_eq!(
            failed(&c),
            vec!["validity label of embedding e0".to_string()]
        );
    }

    #[test]
    fn malformed_inputs_are_errors_not_failures() {
        let mut c = cert();
        c.gains.k2 = -1.0;
        assert!(matches!(
            verify_certificate(&c),
            Err(VerifyError::Invalid(InvalidValue { name: "k2", .. }))
        ));
        let text = cert().to_json().replace("\"e0\"", "\"e7\"");
        assert!(matches!(
            Certificate::from_json(&text),
            Err(super::super::format::FormatError::Json(m)) if m.contains("e7")
        ));
        assert!(matches!(
            Certificate::from_json("{\"schema\": \"slipcert-certificate/9\"}"),
            Err(super::super::format::FormatError::Schema(_))
        ));
        assert!(Certificate::from_json("not json").is_err());
    }

    const E0_BOTH: &str = include_str!("../../certificates/e0-both-straight-v0.6-msigma0.1.json");
    const E1_BOTH: &str = include_str!("../../certificates/e1-both-straight-v0.6-msigma0.05.json");
    const INFEASIBLE: &str =
        include_str!("../../certificates/e0-lemma1-infeasible-paper-box-msigma1.json");

    fn committed(text: &str, method: &str) -> Certificate {
        super::super::format::CertificateFile::from_json(text)
            .unwrap()
            .certificates
            .into_iter()
            .find(|c| c.method() == method)
            .unwrap()
    }

    fn ellipsoid(c: &mut Certificate) -> &mut EllipsoidClaims {
        match &mut c.claims {
            Claims::Ellipsoid(e) => e,
            _ => unreachable!("an ellipsoid certificate"),
        }
    }

    /// Issue 10: `b_i² ≥ (P⁻¹)_ii` alone certified `|e1| ≤ −0.07`.
    #[test]
    fn negated_component_bounds_fail_e0_and_e1() {
        for text in [E0_BOTH, E1_BOTH] {
            let mut c = committed(text, "ellipsoid");
            assert!(verify_certificate(&c).unwrap().is_valid());
            let e = ellipsoid(&mut c);
            e.component_bounds = e.component_bounds.map(|b| -b);
            let f = failed(&c);
            assert_eq!(
                f,
                (0..3)
                    .map(|i| format!("component_bounds[{i}] > 0"))
                    .collect::<Vec<_>>()
            );
            let mut c = committed(text, "ellipsoid");
            ellipsoid(&mut c).radius *= -1.0;
            assert_eq!(failed(&c), vec!["radius > 0".to_string()]);
        }
    }

    /// Issue 10: negative `basin_radius`, `delta_max`, `decay_rate` were "valid" (each only
    /// had an upper bound).
    #[test]
    fn negative_basin_radius_delta_max_and_decay_rate_fail() {
        for (name, edit) in [
            (
                "basin_radius > 0",
                (|l: &mut Lemma1Claims| l.basin_radius = l.basin_radius.map(|x| -x))
                    as fn(&mut Lemma1Claims),
            ),
            ("delta_max > 0", |l| l.delta_max *= -1.0),
            ("decay_rate > 0", |l| l.decay_rate *= -1.0),
        ] {
            let mut c = cert();
            edit(claims(&mut c));
            assert_eq!(failed(&c), vec![name.to_string()]);
        }
    }

    /// Issue 10: `u_b = 0` is an ultimate bound only as a limit; accepted exactly when
    /// `M_v·M_σ = 0` (exponential stability), never otherwise, and a negative one fails.
    #[test]
    fn zero_ultimate_bound_only_for_zero_slip() {
        let b = ParamBox::new(0.1, 0.6, 0.7, 0.0).unwrap();
        let cfg = Lemma1Config {
            record_time: false,
            ..Lemma1Config::default()
        };
        let Lemma1Outcome::Certified(c0) = certify(&Gains::PAPER, &b, &cfg).unwrap() else {
            panic!("M_σ = 0 is certified")
        };
        let l = c0.lemma1_claims().unwrap();
        assert_eq!(l.u_b, Some(0.0));
        assert!(l.admissible);
        let r = verify_certificate(&c0).unwrap();
        assert!(r.is_valid(), "{:?}", r.first_failure());
        assert!(r
            .checks
            .iter()
            .any(|c| c.claim.contains("exponential stability")));
        let mut c = cert();
        claims(&mut c).u_b = Some(0.0);
        assert!(failed(&c)[0].starts_with("u_b > 0, or u_b = 0 with M_v·M_σ = 0"));
        let mut c = *c0;
        claims(&mut c).u_b = Some(-1.0);
        assert!(failed(&c)[0].starts_with("u_b > 0"));
    }

    /// Issue 10: vertices were compared bit for bit, so a reordered list or `-0.0` for `0.0`
    /// failed a true certificate; they are sets of exact matrices.
    #[test]
    fn vertices_are_a_set_of_exact_matrices() {
        for (text, method) in [
            (E0_BOTH, "lemma1"),
            (E0_BOTH, "ellipsoid"),
            (E1_BOTH, "lemma1"),
            (E1_BOTH, "ellipsoid"),
            (INFEASIBLE, "lemma1-infeasibility"),
        ] {
            let c = committed(text, method);
            let mut v = match &c.claims {
                Claims::Lemma1(l) => l.vertices.clone(),
                Claims::Ellipsoid(e) => e.vertices.clone(),
                Claims::Lemma1Infeasibility(i) => i.vertices.clone(),
                Claims::Shell(_) => unreachable!(),
            };
            v.reverse();
            for m in v.iter_mut() {
                for x in m.iter_mut().flatten() {
                    if *x == 0.0 {
                        *x = -*x;
                    }
                }
            }
            let mut t = c.clone();
            match &mut t.claims {
                Claims::Lemma1(l) => l.vertices = v.clone(),
                Claims::Ellipsoid(e) => e.vertices = v.clone(),
                Claims::Lemma1Infeasibility(i) => {
                    // Z_j pairs with the j-th listed vertex: reverse them together
                    i.vertices = v.clone();
                    i.z.reverse();
                }
                Claims::Shell(_) => unreachable!(),
            }
            let r = verify_certificate(&t).unwrap();
            assert!(r.is_valid(), "{method}: {:?}", r.first_failure());
            // a vertex that is not one of the model's still fails
            let mut bad = t.clone();
            match &mut bad.claims {
                Claims::Lemma1(l) => l.vertices[0][2][2] += 1.0,
                Claims::Ellipsoid(e) => e.vertices[0][2][2] += 1.0,
                Claims::Lemma1Infeasibility(i) => i.vertices[0][2][2] += 1.0,
                Claims::Shell(_) => unreachable!(),
            }
            assert!(failed(&bad).contains(
                &"listed vertex matrices are those of the stated gains and box".to_string()
            ));
        }
        // the infeasibility proof pairs Z_j with the listed order: reversing the vertices
        // alone must change the proof (it pairs other Z_j with other vertices)
        let mut c = committed(INFEASIBLE, "lemma1-infeasibility");
        if let Claims::Lemma1Infeasibility(i) = &mut c.claims {
            i.vertices.reverse();
        }
        assert!(!verify_certificate(&c).unwrap().is_valid());
    }

    /// Issue 10: every failing LMI got a 60-step exact bisection; only the first one does.
    #[test]
    fn only_the_first_failing_inequality_gets_an_eigenvalue_bracket() {
        let mut c = cert();
        claims(&mut c).c3 *= 100.0;
        let r = verify_certificate(&c).unwrap();
        let lmis: Vec<_> = r
            .failures()
            .filter(|f| f.claim.starts_with("vertex "))
            .collect();
        assert!(lmis.len() > 1);
        assert!(lmis[0].detail.contains("smallest eigenvalue in ["));
        assert!(lmis[1..]
            .iter()
            .all(|f| f.detail.contains("bracket not computed")));
    }

    /// Issue 10: a non-admissible Lemma 1 certificate stored u_b and basin_radius as if they
    /// held; now they are null, and a number there (schema /2) is malformed.
    #[test]
    fn a_non_admissible_certificate_states_no_bound() {
        let l1 = committed(E0_BOTH, "lemma1");
        let l = l1.lemma1_claims().unwrap();
        assert!(!l.admissible);
        assert_eq!((l.u_b, l.basin_radius), (None, None));
        assert!(l1.to_json().contains("\"u_b\": null"));
        assert!(verify_certificate(&l1).unwrap().is_valid());
        let mut c = l1.clone();
        claims(&mut c).u_b = Some(100.0);
        let e = verify_certificate(&c).unwrap_err().to_string();
        assert!(e.contains("null when admissible is false"), "{e}");
        let mut c = cert();
        claims(&mut c).basin_radius = None;
        let e = verify_certificate(&c).unwrap_err().to_string();
        assert!(e.contains("states u_b and basin_radius"), "{e}");
        // schema /1 files stored the numbers: still read, checked and labelled
        let old = Certificate::from_json(include_str!("../../tests/data/schema1-lemma1-e0.json"))
            .unwrap();
        let r = verify_certificate(&old).unwrap();
        assert!(r.is_valid(), "{:?}", r.first_failure());
        assert!(r
            .checks
            .iter()
            .any(|c| c.claim.contains("not admissible: no guarantee")));
    }
}
