//! A proven candidate made into a certificate (`"method": "shell"`, docs/math.md §9).
//!
//! [`export`] first makes `P` exactly positive semidefinite if it is not ([`exactly_psd`]: an
//! SDP solution is PSD only to the solver's tolerance, and `verify` checks `P ⪰ 0` in exact
//! rationals), then proves **that** candidate ([`verify_shell`]: region `R` and shell), computes the sound
//! bounds of `{V ≤ 1} ∩ R` ([`sublevel_bounds`]), states the numbers rounded in their sound
//! direction (bounds one ulp up; `w̄` = [`crate::exact::w_bar_up`]), and re-checks the written
//! certificate with the full [`verify`]. Only a certificate that passes
//! that re-check is returned as [`ShellExport::Certified`].

use crate::certificate::basis::{ShellCandidate, ShellError};
use crate::certificate::bnb::{
    sublevel_bounds, verify_shell, BnbOptions, Counterexample, Inconclusive, Verdict,
};
use crate::certificate::format::{Certificate, FormatError, ShellClaims, ShellProof, SolverInfo};
use crate::certificate::verify::{verify, VerifyError};

impl ShellCandidate {
    /// The candidate a shell certificate states: its basis, `P` (row-major), α, γ_b, gains and
    /// box, as written (the file's numbers are trusted here: `verify` checks them). `None` for
    /// a certificate of another method, or whose gains or box are not valid.
    pub fn from_certificate(c: &Certificate) -> Option<ShellCandidate> {
        let s = c.shell_claims()?;
        let n = s.basis.dim();
        if s.p.len() != n || s.p.iter().any(|row| row.len() != n) {
            return None;
        }
        let (g, b) = (c.gains, c.param_box);
        Some(ShellCandidate {
            basis: s.basis,
            p: s.p.iter().flatten().copied().collect(),
            alpha: s.alpha,
            gamma_b: s.gamma_b,
            gains: crate::model::Gains::new(g.k1, g.k2, g.k3).ok()?,
            pbox: crate::model::ParamBox::new(b.mu, b.m_v, b.m_omega, b.m_sigma).ok()?,
        })
    }
}

/// The outcome of [`export`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ShellExport {
    /// Proven, written, and re-verified.
    Certified(Box<Certificate>),
    /// The verifier found a point of the shell where `ψ > 0`: the candidate is false.
    Refuted(Box<Counterexample>),
    /// Neither, and why.
    Inconclusive(NotExported),
}

/// Why [`export`] returned no certificate for a candidate it did not refute. Callers decide by
/// the variant; the `Display` text is for people.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum NotExported {
    /// `P` is not positive semidefinite and no small shift of its diagonal makes it so.
    NotPsd,
    /// The branch and bound decided nothing (no region, a spent budget, the width floor).
    Verifier(Inconclusive),
    /// The branch and bound reported a proof without a region (a bug).
    ProvenWithoutRegion,
    /// The written certificate did not read back.
    ReRead(FormatError),
    /// The written certificate failed its re-check; the first failed claim.
    ReCheck(String),
    /// The written certificate is malformed input for `verify`.
    Malformed(VerifyError),
}

impl std::fmt::Display for NotExported {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NotExported::NotPsd => write!(
                f,
                "P is not positive semidefinite and no small shift of its diagonal makes it so"
            ),
            NotExported::Verifier(why) => write!(f, "{why}"),
            NotExported::ProvenWithoutRegion => write!(f, "proven without a region (a bug)"),
            NotExported::ReRead(e) => write!(f, "re-read failed: {e}"),
            NotExported::ReCheck(first) => {
                write!(f, "the written certificate fails its re-check: {first}")
            }
            NotExported::Malformed(e) => write!(f, "the written certificate is malformed: {e}"),
        }
    }
}

/// Proves `cand` with `opts` and writes the certificate (module docs). `verify_max_cells` of the
/// written proof is twice the most cells any of its three branch and bounds used (shell, faces
/// of R, sublevel bounds), at most the budget the bounds were computed with: enough for `verify`
/// to redo each (they are deterministic), and no more — a tampered copy that needs more is
/// refused once that budget is spent instead of running to [`crate::certificate::format::MAX_VERIFY_CELLS`].
/// `Err` only for a malformed candidate.
pub fn export(cand: &ShellCandidate, opts: &BnbOptions) -> Result<ShellExport, ShellError> {
    cand.validate()?;
    let n = cand.basis.dim();
    let Some(p) = exactly_psd(&cand.p, n) else {
        return Ok(ShellExport::Inconclusive(NotExported::NotPsd));
    };
    // what is proven below, written and re-checked is this candidate, never the one before the shift
    let shifted = ShellCandidate { p, ..cand.clone() };
    let cand = &shifted;
    let rep = verify_shell(cand, opts)?;
    let r = match (&rep.verdict, rep.region) {
        (Verdict::Proven, Some(r)) => r,
        (Verdict::Counterexample(x), _) => return Ok(ShellExport::Refuted(Box::new(x.clone()))),
        (Verdict::Inconclusive(why), _) => {
            return Ok(ShellExport::Inconclusive(NotExported::Verifier(*why)))
        }
        (Verdict::Proven, None) => {
            return Ok(ShellExport::Inconclusive(NotExported::ProvenWithoutRegion))
        }
    };
    let bound_budget = (2 * rep.cells.max(rep.region_cells))
        .max(opts.bound_max_cells)
        .min(opts.max_cells.max(opts.bound_max_cells))
        .min(crate::certificate::format::MAX_VERIFY_CELLS);
    let b = sublevel_bounds(
        cand.basis,
        &cand.p,
        &r,
        1.0,
        opts.bound_tolerance,
        bound_budget,
    );
    let verify_max_cells = (2 * rep.cells.max(rep.region_cells).max(b.cells)).min(bound_budget);
    let claims = ShellClaims {
        basis: cand.basis,
        p: cand.p.chunks(n).map(<[f64]>::to_vec).collect(),
        alpha: cand.alpha,
        w_bar: crate::exact::w_bar_up(cand.pbox.m_v(), cand.pbox.m_sigma()),
        gamma_b: cand.gamma_b,
        region: r,
        radius: b.radius.next_up(),
        component_bounds: b.component_bounds.map(f64::next_up),
        proof: ShellProof {
            cells: rep.cells,
            region_cells: rep.region_cells,
            bound_cells: b.cells,
            margin: rep.margin,
            sampled_max: rep.sampled_max.is_finite().then_some(rep.sampled_max),
            time_s: Some(rep.time_s),
            verify_max_cells,
            bound_tolerance: opts.bound_tolerance,
        },
    };
    let solver = SolverInfo {
        status: "proven".into(),
        iterations: 0,
        solves: 0,
        solve_time_s: None,
    };
    let cert = Certificate::shell_header(&cand.gains, &cand.pbox, claims, solver);
    // what is written is what is checked: through the JSON text
    let back = match Certificate::from_json(&cert.to_json()) {
        Ok(c) => c,
        Err(e) => return Ok(ShellExport::Inconclusive(NotExported::ReRead(e))),
    };
    match verify(&back) {
        Ok(v) if v.is_valid() => Ok(ShellExport::Certified(Box::new(back))),
        Ok(v) => Ok(ShellExport::Inconclusive(NotExported::ReCheck(
            v.first_failure().unwrap_or_default(),
        ))),
        Err(e) => Ok(ShellExport::Inconclusive(NotExported::Malformed(e))),
    }
}

/// Largest relative diagonal shift [`exactly_psd`] tries (of `max |P_ij|`).
const MAX_PSD_SHIFT: f64 = 1e-6;

/// `P` itself when it is exactly positive semidefinite (rational LDLᵀ, as `verify` checks it),
/// else `P + δ I` for the smallest `δ` of the sequence `δ_0 = 2·max(−λ_min, 0) + 10⁻¹⁴·max|P_ij|`
/// (f64 eigenvalues), doubled, that passes the exact check; `None` if `δ` would exceed
/// `10⁻⁶·max|P_ij|` (then `P` is not a rounding away from PSD). `p` is row-major,
/// exactly symmetric, `n × n`. Adding `δ ‖z‖²` changes `V`: the caller must prove the returned
/// matrix, not `p`.
pub fn exactly_psd(p: &[f64], n: usize) -> Option<Vec<f64>> {
    let is_psd = |m: &[f64]| -> bool {
        crate::exact::QMat::from_f64_slice(n, n, m)
            .ok()
            .and_then(|q| crate::exact::check_positive_semidefinite(&q).ok())
            .is_some_and(|s| s.holds())
    };
    if is_psd(p) {
        return Some(p.to_vec());
    }
    let scale = p.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    if !(scale.is_finite() && scale > 0.0) {
        return None;
    }
    let lmin = nalgebra::DMatrix::from_row_slice(n, n, p)
        .symmetric_eigenvalues()
        .min();
    let mut delta = 2.0 * (-lmin).max(0.0) + 1e-14 * scale;
    while delta <= MAX_PSD_SHIFT * scale {
        let mut q = p.to_vec();
        for i in 0..n {
            q[i * n + i] += delta;
        }
        if is_psd(&q) {
            return Some(q);
        }
        delta *= 2.0;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::certificate::basis::Basis;
    use crate::certificate::ellipsoid::{search, EllipsoidSearch, Objective};
    use crate::certificate::format::Claims;
    use crate::embedding::e0_vertices;
    use crate::model::{Gains, ParamBox};

    /// The E0 ellipsoid of least `|e2|` extent on the straight box `0.6`, `M_σ`, scaled by
    /// `1/1.1`, α halved, `γ_b = 1.2` (the verifier's benchmark candidate).
    pub(crate) fn e0_candidate(m_sigma: f64) -> ShellCandidate {
        let gains = Gains::PAPER;
        let pbox = ParamBox::new(0.6, 0.6, 0.0, m_sigma).unwrap();
        let verts = e0_vertices(&gains, &pbox);
        let EllipsoidSearch::Found(sol) =
            search(&verts, pbox.delta(), Objective::component(1), 24).unwrap()
        else {
            panic!("no E0 ellipsoid")
        };
        let mut p = vec![0.0; 9];
        for i in 0..3 {
            for j in 0..3 {
                p[i * 3 + j] = 0.5 * (sol.p[(i, j)] + sol.p[(j, i)]) / 1.1;
            }
        }
        ShellCandidate {
            basis: Basis::Quadratic,
            p,
            alpha: 0.5 * sol.alpha,
            gamma_b: 1.2,
            gains,
            pbox,
        }
    }

    fn quick() -> BnbOptions {
        BnbOptions {
            max_cells: 2_000_000,
            bound_max_cells: 200_000,
            bound_tolerance: 1e-2,
            ..BnbOptions::default()
        }
    }

    #[test]
    fn a_proven_candidate_exports_and_verifies_and_a_false_one_is_refuted() {
        let c = e0_candidate(0.02);
        let t = std::time::Instant::now();
        let ShellExport::Certified(cert) = export(&c, &quick()).unwrap() else {
            panic!("not certified")
        };
        eprintln!("export {:.2} s", t.elapsed().as_secs_f64());
        let Claims::Shell(s) = &cert.claims else {
            panic!()
        };
        assert!(s.radius > 0.0 && s.w_bar >= 0.6 * 0.02);
        assert_eq!(cert.embedding.name(), "none");
        assert_eq!(cert.validity.name(), "nonlinear");
        let text = cert.to_json();
        assert_eq!(Certificate::from_json(&text).unwrap(), *cert);
        let t = std::time::Instant::now();
        assert!(verify(&cert).unwrap().is_valid());
        eprintln!("verify {:.2} s", t.elapsed().as_secs_f64());
        // the E0 ellipsoid of M_σ = 0.05 breaks on the true dynamics
        assert!(matches!(
            export(&e0_candidate(0.05), &quick()).unwrap(),
            ShellExport::Refuted(_)
        ));
    }

    #[test]
    fn exactly_psd_keeps_a_psd_p_repairs_rounding_and_rejects_an_indefinite_one() {
        let n = 3;
        let p = vec![2.0, 1.0, 0.0, 1.0, 2.0, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(exactly_psd(&p, n), Some(p.clone()));
        let mut q = p.clone();
        q[8] = -1e-13;
        let r = exactly_psd(&q, n).expect("a rounding away from PSD");
        assert_ne!(r, q);
        let qm = crate::exact::QMat::from_f64_slice(n, n, &r).unwrap();
        assert!(crate::exact::check_positive_semidefinite(&qm)
            .unwrap()
            .holds());
        // only the diagonal moves, by a rounding-sized amount
        for k in 0..9 {
            if k % 4 != 0 {
                assert_eq!(r[k], q[k]);
            } else {
                assert!(r[k] >= q[k] && r[k] - q[k] <= 1e-6 * 2.0);
            }
        }
        q[8] = -1e-3;
        assert_eq!(exactly_psd(&q, n), None);
    }

    #[test]
    fn export_proves_and_writes_the_repaired_p_not_the_rounded_one() {
        // the quadratic written in the quartic basis with one monomial's diagonal slightly
        // negative: P is not PSD (verify would refuse it), export shifts and re-proves
        let q = e0_candidate(0.02);
        let n = 10;
        let mut p = crate::certificate::bnb::tests::quartic_from_quadratic(&q.p, 1e-3);
        p[5 * n + 5] = -1e-12;
        let cand = ShellCandidate {
            basis: Basis::Quartic,
            p: p.clone(),
            ..q
        };
        let pq = crate::exact::QMat::from_f64_slice(n, n, &p).unwrap();
        assert!(!crate::exact::check_positive_semidefinite(&pq)
            .unwrap()
            .holds());
        let ShellExport::Certified(cert) = export(&cand, &quick()).unwrap() else {
            panic!("not certified")
        };
        let Claims::Shell(s) = &cert.claims else {
            panic!()
        };
        let written: Vec<f64> = s.p.iter().flatten().copied().collect();
        assert_ne!(written, p);
        assert!(written[5 * n + 5] > 0.0);
        // what is written is what verify proves
        assert!(verify(&cert).unwrap().is_valid());
        // and what from_certificate reads back: the written P, the candidate's α, γ_b, box
        let back = ShellCandidate::from_certificate(&cert).unwrap();
        assert_eq!(back.p, written);
        assert_eq!(
            (back.basis, back.alpha, back.gamma_b, back.pbox, back.gains),
            (cand.basis, cand.alpha, cand.gamma_b, cand.pbox, cand.gains)
        );
    }

    /// Issue 8's bound targets, on the committed files (their proofs are re-run by
    /// `tests/cli/certify.rs::committed_certificates_verify`): simulation II's box
    /// `‖e‖ ≤ 0.54` (1.5× the falsifier's ≈ 0.36), V's box `‖e‖ ≤ 2.08` (2× its ≈ 1.04), every
    /// component bound containing the steady state of the box (both signs of σ).
    #[test]
    fn committed_shell_certificates_meet_the_issue_8_bounds() {
        use crate::certificate::format::CertificateFile;
        for (file, v, sigma, max_radius) in [
            ("shell-quartic-straight-v0.6-msigma0.1.json", 0.6, 0.1, 0.54),
            ("shell-quartic-straight-v0.3-msigma0.5.json", 0.3, 0.5, 2.08),
        ] {
            let path = format!("{}/certificates/{file}", env!("CARGO_MANIFEST_DIR"));
            let text = std::fs::read_to_string(&path).unwrap();
            let f = CertificateFile::from_json(&text).unwrap();
            let c = &f.certificates[0];
            assert_eq!(
                (
                    c.param_box.mu,
                    c.param_box.m_v,
                    c.param_box.m_omega,
                    c.param_box.m_sigma
                ),
                (v, v, 0.0, sigma)
            );
            let s = c.shell_claims().unwrap();
            assert!(s.radius <= max_radius, "{file}: {}", s.radius);
            for sg in [sigma, -sigma] {
                let eq = crate::analysis::equilibrium::straight_line(&Gains::PAPER, v, sg).unwrap();
                for i in 0..3 {
                    assert!(
                        eq.e[i].abs() <= s.component_bounds[i],
                        "{file}: |e*_{i}| = {} > {}",
                        eq.e[i].abs(),
                        s.component_bounds[i]
                    );
                }
            }
        }
    }
}
