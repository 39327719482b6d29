//! A proven candidate made into a certificate (`"method": "shell"`, docs/math.md §9).
//!
//! [`export`] proves the candidate ([`verify_shell`]: region `R` and shell), computes the sound
//! bounds of `{V ≤ 1} ∩ R` ([`sublevel_bounds`]), states the numbers rounded in their sound
//! direction (bounds one ulp up; `w̄` = [`crate::exact::w_bar_up`]), and re-checks the written
//! certificate with the full `verify` ([`verify_certificate`]). Only a certificate that passes
//! that re-check is returned as [`ShellExport::Certified`].

use super::basis::{ShellCandidate, ShellError};
use super::bnb::{sublevel_bounds, verify_shell, BnbOptions, Counterexample, Verdict};
use crate::certificate::format::{Certificate, ShellClaims, ShellProof, SolverInfo};
use crate::certificate::verify::verify_certificate;

/// The outcome of [`export`].
#[derive(Debug, Clone, PartialEq)]
pub enum ShellExport {
    /// Proven, written, and re-verified.
    Certified(Box<Certificate>),
    /// The verifier found a point of the shell where `ψ > 0`: the candidate is false.
    Refuted(Box<Counterexample>),
    /// Neither (budget, no region, or the written certificate failed its re-check).
    Inconclusive(String),
}

/// Proves `cand` with `opts` and writes the certificate (module docs). `verify_max_cells` of the
/// written proof is `max(2 × the cells used, opts.bound_max_cells)`, capped by `opts.max_cells`
/// and by [`crate::certificate::format::MAX_VERIFY_CELLS`] (what `verify` grants at most).
/// `Err` only for a malformed candidate.
pub fn export(cand: &ShellCandidate, opts: &BnbOptions) -> Result<ShellExport, ShellError> {
    let rep = verify_shell(cand, opts)?;
    let r = match (&rep.verdict, rep.region) {
        (Verdict::Proven, Some(r)) => r,
        (Verdict::Counterexample(x), _) => return Ok(ShellExport::Refuted(Box::new(x.clone()))),
        (Verdict::Inconclusive(why), _) => return Ok(ShellExport::Inconclusive(why.clone())),
        (Verdict::Proven, None) => {
            return Ok(ShellExport::Inconclusive(
                "proven without a region (a bug)".into(),
            ))
        }
    };
    let verify_max_cells = (2 * rep.cells.max(rep.region_cells))
        .max(opts.bound_max_cells)
        .min(opts.max_cells.max(opts.bound_max_cells))
        .min(crate::certificate::format::MAX_VERIFY_CELLS);
    let b = sublevel_bounds(
        cand.basis,
        &cand.p,
        &r,
        1.0,
        opts.bound_tolerance,
        verify_max_cells,
    );
    let n = cand.basis.dim();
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
        Err(e) => return Ok(ShellExport::Inconclusive(format!("re-read failed: {e}"))),
    };
    match verify_certificate(&back) {
        Ok(v) if v.is_valid() => Ok(ShellExport::Certified(Box::new(back))),
        Ok(v) => Ok(ShellExport::Inconclusive(format!(
            "the written certificate fails its re-check: {}",
            v.first_failure().unwrap_or_default()
        ))),
        Err(e) => Ok(ShellExport::Inconclusive(format!(
            "the written certificate is malformed: {e}"
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::certificate::ellipsoid::{search, EllipsoidSearch, Objective};
    use crate::certificate::format::Claims;
    use crate::certificate::shell::Basis;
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
        assert!(verify_certificate(&cert).unwrap().is_valid());
        eprintln!("verify {:.2} s", t.elapsed().as_secs_f64());
        // the E0 ellipsoid of M_σ = 0.05 breaks on the true dynamics
        assert!(matches!(
            export(&e0_candidate(0.05), &quick()).unwrap(),
            ShellExport::Refuted(_)
        ));
    }
}
