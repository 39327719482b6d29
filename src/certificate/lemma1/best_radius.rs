//! Lemma 1 on E1 without a given domain: the radius maximizing `ρ(d)·d`.

use crate::embedding::Embedding;
use crate::model::{Gains, ParamBox};

use super::export::certify_fixed;
use super::{Lemma1Config, Lemma1Domain, Lemma1Outcome};
use crate::certificate::error::CertificateError;

/// Golden-section steps of [`super::certify`] with [`Lemma1Domain::BestRadius`].
pub const BEST_RADIUS_STEPS: usize = 16;

/// Lemma 1 on E1 without a given domain: the radius `d` maximizing `ρ(d)·d` (the admissible
/// `δ` of the box is `sup_d ρ(d)·d` as β → 1), found by golden section on `log d` over
/// `[10⁻³, 3]`. Returns the certificate at the best radius found (whose `delta_max` is
/// `ρ(d) β d`) and that radius, or the outcome at the last probe when none was certified.
pub fn best_radius(
    gains: &Gains,
    pbox: &ParamBox,
    cfg: &Lemma1Config,
    steps: usize,
) -> Result<(Lemma1Outcome, Option<f64>), CertificateError> {
    let mut best: Option<(f64, f64, Lemma1Outcome)> = None;
    let mut last = None;
    let mut eval = |log_d: f64| -> Result<f64, CertificateError> {
        let d = log_d.exp();
        let c = Lemma1Config {
            embedding: Embedding::E1,
            domain: Lemma1Domain::Ball(d),
            ..*cfg
        };
        let out = certify_fixed(gains, pbox, &c)?;
        let score = match &out {
            Lemma1Outcome::Certified(cert) => cert.lemma1_claims().map_or(0.0, |l| l.rho * d),
            _ => 0.0,
        };
        if score > 0.0 && best.as_ref().is_none_or(|b| score > b.0) {
            best = Some((score, d, out));
        } else {
            last = Some(out);
        }
        Ok(score)
    };
    crate::certificate::golden::maximize((1e-3f64.ln(), 3.0f64.ln()), steps, &mut eval, |_| false)?;
    Ok(match best {
        Some((_, d, out)) => (out, Some(d)),
        None => (
            last.unwrap_or(Lemma1Outcome::Inconclusive {
                reason: "no radius probed".into(),
            }),
            None,
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::certificate::verify::verify_own_export;

    /// Lemma 1 on E1: a verified nonlinear certificate; with the radius maximizing ρ(d)·d it
    /// admits a small slip (δ = 6e-4 < sup ρ(d) d ≈ 2.4e-3) but, as the E0 bound
    /// sup ρ(d)d < π ρ_E0 predicts, not the 0.05 of the ellipsoid example.
    #[test]
    fn lemma1_on_e1_certifies_small_slip_only() {
        let cfg = Lemma1Config {
            record_time: false,
            ..Lemma1Config::default()
        };
        let small = ParamBox::new(0.6, 0.6, 0.0, 0.001).unwrap();
        let (out, d) = best_radius(&Gains::PAPER, &small, &cfg, 14).unwrap();
        let Lemma1Outcome::Certified(c) = out else {
            panic!("{out:?}")
        };
        let d = d.unwrap();
        assert_eq!(c.validity, crate::embedding::Validity::Nonlinear);
        assert!(
            verify_own_export(&c).is_valid(),
            "{:?}",
            verify_own_export(&c).first_failure()
        );
        let l = c.lemma1_claims().unwrap();
        assert!(l.admissible, "rho d = {} vs delta {}", l.rho * d, l.delta);
        assert!(l.rho * d > 1e-3 && l.rho * d < 0.03, "{}", l.rho * d);
        // the ρ(d)·d of the E1 model never reaches δ = M_v·M_σ = 0.03
        let big = ParamBox::new(0.6, 0.6, 0.0, 0.05).unwrap();
        let (out, _) = best_radius(&Gains::PAPER, &big, &cfg, 14).unwrap();
        if let Lemma1Outcome::Certified(c) = out {
            assert!(!c.lemma1_claims().unwrap().admissible);
        }
    }
}
