//! Admissibility frontiers: the largest value of one box parameter for which a certificate
//! exists, by bisection.
//!
//! Certificate existence is monotone in the box (a certificate for a box is one for every
//! sub-box), so bisection on a parameter that only widens the box brackets the frontier:
//! `certified` is a value with a certificate (exactly verified), `refuted` one without.
//! A solver failure inside the search is reported, never counted as "no certificate".
//!
//! Shell certificates on the true dynamics have their own frontier, walked by continuation
//! instead of bisection (a failed search proves nothing, so bisection would bracket nothing):
//! [`crate::certify_nonlinear`] with [`crate::NonlinearPlan::frontier`].

/// What a single probe of the frontier found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Probe {
    /// A certificate exists (and passed the exact check).
    Certified,
    /// No certificate of this kind exists: proven (Lemma 1: the solver's Farkas ray passed
    /// the exact check). A claim that fails its check is [`Probe::Inconclusive`].
    Refuted,
    /// The search found none, which is not a proof that none exists (ellipsoids: α and the
    /// domain are searched, not optimized globally).
    NotFound,
    /// The solver failed; neither was established.
    Inconclusive,
}

/// The bracket found by [`bisect`].
#[derive(Debug, Clone, PartialEq)]
pub struct Frontier {
    /// Largest value with a certificate (`None`: not even the lower end).
    pub certified: Option<f64>,
    /// Smallest value proven to have none (`None`: not even the upper end).
    pub refuted: Option<f64>,
    /// Smallest value at which the search found none without a proof.
    pub not_found: Option<f64>,
    /// Values at which the solver failed (skipped).
    pub inconclusive: Vec<f64>,
    /// Number of probes made.
    pub probes: usize,
}

/// Bisection on `[lo, hi]` until the bracket is narrower than `rel_tol · hi`.
/// `probe` is called with increasing confidence near the frontier; inconclusive probes are
/// treated as "not certified" for the bracket but listed.
pub fn bisect<E>(
    lo: f64,
    hi: f64,
    rel_tol: f64,
    mut probe: impl FnMut(f64) -> Result<Probe, E>,
) -> Result<Frontier, E> {
    let mut out = Frontier {
        certified: None,
        refuted: None,
        not_found: None,
        inconclusive: Vec::new(),
        probes: 0,
    };
    let mut record = |x: f64, out: &mut Frontier| -> Result<bool, E> {
        out.probes += 1;
        Ok(match probe(x)? {
            Probe::Certified => {
                out.certified = Some(x);
                true
            }
            Probe::Refuted => {
                out.refuted = Some(out.refuted.map_or(x, |r| r.min(x)));
                false
            }
            Probe::NotFound => {
                out.not_found = Some(out.not_found.map_or(x, |r| r.min(x)));
                false
            }
            Probe::Inconclusive => {
                out.inconclusive.push(x);
                false
            }
        })
    };
    if record(hi, &mut out)? {
        return Ok(out);
    }
    if !record(lo, &mut out)? {
        return Ok(out);
    }
    let (mut a, mut b) = (lo, hi);
    while b - a > rel_tol * hi.abs().max(f64::MIN_POSITIVE) {
        let m = 0.5 * (a + b);
        if !(a < m && m < b) {
            break; // a and b are adjacent floats: the bracket cannot shrink further
        }
        if record(m, &mut out)? {
            a = m;
        } else {
            b = m;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tolerance below the float spacing (`frontier --tol 1e-16`) used to loop for ever once
    /// the bracket's ends were adjacent floats.
    #[test]
    fn a_tolerance_finer_than_f64_still_ends() {
        let f = bisect(0.0, 1.0, 1e-300, |x| {
            Ok::<_, ()>(if x <= 0.3 {
                Probe::Certified
            } else {
                Probe::Refuted
            })
        })
        .unwrap();
        let (c, r) = (f.certified.unwrap(), f.refuted.unwrap());
        assert_eq!(c.next_up(), r);
        assert!(f.probes < 1100, "{} probes", f.probes);
    }

    #[test]
    fn brackets_a_threshold() {
        let f = bisect(0.0, 1.0, 1e-6, |x| {
            Ok::<_, ()>(if x <= 0.3 {
                Probe::Certified
            } else {
                Probe::Refuted
            })
        })
        .unwrap();
        let (c, r) = (f.certified.unwrap(), f.refuted.unwrap());
        assert!(c <= 0.3 && r > 0.3 && r - c <= 1e-6);
    }

    #[test]
    fn inconclusive_is_listed_not_refuted() {
        let f = bisect(0.0, 1.0, 1e-3, |x| {
            Ok::<_, ()>(if x <= 0.5 {
                Probe::Certified
            } else {
                Probe::Inconclusive
            })
        })
        .unwrap();
        assert_eq!(f.refuted, None);
        assert!(!f.inconclusive.is_empty());
        assert!(f.certified.unwrap() > 0.49);
    }

    #[test]
    fn whole_interval_certified_or_refuted() {
        let f = bisect(0.0, 1.0, 1e-3, |_| Ok::<_, ()>(Probe::Certified)).unwrap();
        assert_eq!((f.certified, f.refuted, f.probes), (Some(1.0), None, 1));
        let f = bisect(0.1, 1.0, 1e-3, |_| Ok::<_, ()>(Probe::Refuted)).unwrap();
        assert_eq!((f.certified, f.refuted, f.probes), (None, Some(0.1), 2));
    }
}

/// The largest `M_σ` in `[0, hi]` for which a Lemma 1 certificate (exactly verified) exists
/// for the box `pbox` with its `M_σ` replaced, to relative precision `rel_tol`.
pub fn largest_m_sigma(
    gains: &crate::model::Gains,
    pbox: &crate::model::ParamBox,
    cfg: &crate::certificate::Lemma1Config,
    hi: f64,
    rel_tol: f64,
) -> Result<Frontier, crate::certificate::CertificateError> {
    use crate::certificate::Lemma1Outcome;
    bisect(0.0, hi, rel_tol, |ms| {
        let b = pbox.with_m_sigma(ms)?;
        Ok(match crate::certificate::certify(gains, &b, cfg)? {
            Lemma1Outcome::Certified(_) => Probe::Certified,
            Lemma1Outcome::NoCertificate(_) => Probe::Refuted,
            Lemma1Outcome::Inconclusive { .. } => Probe::Inconclusive,
        })
    })
}

/// The largest `M_σ` in `[0, hi]` for which an invariant-ellipsoid certificate (exactly
/// verified) is found for the box with its `M_σ` replaced (E1: nonlinear). Failures of the
/// search are [`Probe::NotFound`], never refutations.
pub fn largest_m_sigma_ellipsoid(
    gains: &crate::model::Gains,
    pbox: &crate::model::ParamBox,
    cfg: &crate::certificate::ellipsoid::EllipsoidConfig,
    hi: f64,
    rel_tol: f64,
) -> Result<Frontier, crate::certificate::CertificateError> {
    use crate::certificate::ellipsoid::{certify_ellipsoid, EllipsoidOutcome};
    bisect(hi * 1e-3, hi, rel_tol, |ms| {
        let b = pbox.with_m_sigma(ms)?;
        Ok(match certify_ellipsoid(gains, &b, cfg)? {
            EllipsoidOutcome::Certified(_) => Probe::Certified,
            EllipsoidOutcome::NotFound { .. } => Probe::NotFound,
            EllipsoidOutcome::Inconclusive { .. } => Probe::Inconclusive,
        })
    })
}

#[cfg(test)]
mod frontier_tests {
    use super::*;
    use crate::certificate::Lemma1Config;
    use crate::model::{Gains, ParamBox};

    /// The paper's full box (μ = 0.1, M_v = 1.0425, M_ω = 0.7) has no E0 CQLF at M_σ = 1;
    /// the largest M_σ that has one is found by bisection (and printed: `--nocapture`).
    #[test]
    fn largest_m_sigma_for_the_paper_box() {
        let b = ParamBox::new(0.1, 1.0425, 0.7, 1.0).unwrap();
        let cfg = Lemma1Config {
            record_time: false,
            kappa_steps: 6,
            ..Lemma1Config::default()
        };
        let f = largest_m_sigma(&Gains::PAPER, &b, &cfg, 1.0, 1e-3).unwrap();
        let (c, r) = (f.certified.unwrap(), f.refuted.unwrap());
        println!(
            "paper box, E0 CQLF: largest M_sigma in [{c:.5}, {r:.5}] ({} probes)",
            f.probes
        );
        assert!(f.inconclusive.is_empty(), "{:?}", f.inconclusive);
        assert!(c < r && r - c <= 1e-3);
        assert!(c > 0.0 && r < 1.0);
    }
}

#[cfg(test)]
mod nonlinear_frontier_tests {
    use super::*;
    use crate::certificate::ellipsoid::EllipsoidConfig;
    use crate::embedding::Embedding;
    use crate::model::{Gains, ParamBox};

    /// The largest M_σ with a nonlinear (E1 ellipsoid) certificate for the straight lines at
    /// 0.6 and 0.3 m/s and for the reference (18) box, by bisection: each bracket is a
    /// certified value below a value where the search failed (the values are in the README).
    #[test]
    fn largest_m_sigma_with_a_nonlinear_certificate() {
        let cfg = EllipsoidConfig {
            embedding: Embedding::E1,
            record_time: false,
            ..EllipsoidConfig::default()
        };
        for (name, b, hi) in [
            (
                "straight v_ref = 0.6",
                ParamBox::new(0.6, 0.6, 0.0, 0.1).unwrap(),
                0.2,
            ),
            (
                "straight v_ref = 0.3",
                ParamBox::new(0.3, 0.3, 0.0, 0.5).unwrap(),
                0.5,
            ),
            ("reference (18) box", ParamBox::paper(), 0.01),
        ] {
            let f = largest_m_sigma_ellipsoid(&Gains::PAPER, &b, &cfg, hi, 0.02).unwrap();
            let c = f.certified.expect("some M_sigma is certified");
            let nf = f.not_found.expect("the search fails somewhere below hi");
            assert!(c < nf && nf - c <= 0.02 * hi + 1e-12, "{name}: {f:?}");
            assert!(f.inconclusive.is_empty(), "{name}: {f:?}");
        }
    }
}
