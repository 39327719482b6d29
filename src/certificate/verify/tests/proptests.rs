//! Property tests of the gate: every certificate the searches export for random valid boxes
//! and gains passes `verify`, and a single change beyond the back-off margin — `P` scaled, a
//! bound shrunk, a box edge widened, `α` raised — is caught.
//!
//! Cheap by design (E0 only, 16 cases each): the searches and the exact check are what is
//! exercised, not the solver's range.

use proptest::prelude::*;

use crate::certificate::ellipsoid::{certify_ellipsoid, EllipsoidConfig, EllipsoidOutcome};
use crate::certificate::format::{Certificate, Claims};
use crate::certificate::lemma1::{certify, Lemma1Config, Lemma1Outcome};
use crate::certificate::verify::verify;
use crate::model::{Gains, ParamBox};

/// Gains and a box: `k1 ∈ [0.5, 2]`, `k2 ∈ [5, 30]`, `k3 ∈ [0.3, 2]`, `μ ∈ [0.05, 0.6]`,
/// `M_v ∈ [μ, μ + 0.5]`, `M_ω ∈ [0, 1]`, `M_σ ∈ [0.001, 0.3]`.
fn model() -> impl Strategy<Value = (Gains, ParamBox)> {
    (
        0.5..2.0f64,
        5.0..30.0f64,
        0.3..2.0f64,
        0.05..0.6f64,
        0.0..0.5f64,
        0.0..1.0f64,
        0.001..0.3f64,
    )
        .prop_map(|(k1, k2, k3, mu, dv, mw, ms)| {
            (
                Gains::new(k1, k2, k3).unwrap(),
                ParamBox::new(mu, mu + dv, mw, ms).unwrap(),
            )
        })
}

fn valid(c: &Certificate) -> bool {
    verify(c).is_ok_and(|r| r.is_valid())
}

/// The first failing claim, or `"none"` (for messages).
fn why(c: &Certificate) -> String {
    match verify(c) {
        Ok(r) => r.first_failure().unwrap_or_else(|| "none".into()),
        Err(e) => e.to_string(),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]

    #[test]
    fn lemma1_exports_verify_and_perturbations_beyond_the_margin_fail((gains, pbox) in model()) {
        let cfg = Lemma1Config { record_time: false, ..Lemma1Config::default() };
        let Lemma1Outcome::Certified(c) = certify(&gains, &pbox, &cfg).unwrap() else {
            // no CQLF (a checked proof) or inconclusive: nothing exported to test
            return Ok(());
        };
        prop_assert!(valid(&c), "{}", why(&c));
        let l = c.lemma1_claims().unwrap().clone();
        let m = l.margins.backoff;
        let with = |edit: &dyn Fn(&mut crate::certificate::format::Lemma1Claims)| {
            let mut t = (*c).clone();
            if let Claims::Lemma1(x) = &mut t.claims {
                edit(x);
            }
            t
        };
        // P scaled past the back-off: λ_max(P) passes c2, or λ_min(P) falls below c1
        let up = with(&|x| x.p = x.p.map(|r| r.map(|v| v * (1.0 + 4.0 * m))));
        prop_assert!(!valid(&up), "P·(1 + 4m) passed");
        let down = with(&|x| x.p = x.p.map(|r| r.map(|v| v * (1.0 - 4.0 * m))));
        prop_assert!(!valid(&down), "P·(1 − 4m) passed");
        // c3 raised past its back-off: a vertex LMI fails
        let c3 = with(&|x| x.c3 *= 1.0 + 4.0 * m);
        prop_assert!(!valid(&c3), "c3·(1 + 4m) passed");
        // a box edge widened: δ = M_v·M_σ rounded up is tight
        let mut wide = (*c).clone();
        wide.param_box.m_sigma *= 1.0 + 1e-9;
        prop_assert!(!valid(&wide), "M_σ·(1 + 1e-9) passed");
        // the stated u_b (admissible only) is δ/(ρβ) rounded up: tight
        if let Some(u) = l.u_b {
            let t = with(&|x| x.u_b = Some(u * (1.0 - 1e-9)));
            prop_assert!(!valid(&t), "u_b·(1 − 1e-9) passed");
        }
    }

    #[test]
    fn ellipsoid_exports_verify_and_perturbations_beyond_the_margin_fail((gains, pbox) in model()) {
        let cfg = EllipsoidConfig { record_time: false, ..EllipsoidConfig::default() };
        let EllipsoidOutcome::Certified(c) = certify_ellipsoid(&gains, &pbox, &cfg).unwrap() else {
            return Ok(());
        };
        prop_assert!(valid(&c), "{}", why(&c));
        let e = c.ellipsoid_claims().unwrap().clone();
        let with = |edit: &dyn Fn(&mut crate::certificate::format::EllipsoidClaims)| {
            let mut t = (*c).clone();
            if let Claims::Ellipsoid(x) = &mut t.claims {
                edit(x);
            }
            t
        };
        // the bounds are those of the backed-off P rounded up by a relative 1e-9 (the
        // export's margin): 3e-9 below them is beyond it
        let r = with(&|x| x.radius = e.radius * (1.0 - 3e-9));
        prop_assert!(!valid(&r), "radius·(1 − 3e-9) passed");
        for i in 0..3 {
            let b = with(&|x| x.component_bounds[i] = e.component_bounds[i] * (1.0 - 3e-9));
            prop_assert!(!valid(&b), "component_bounds[{i}]·(1 − 3e-9) passed");
        }
        // w̄ below M_v·M_σ, and a box edge past w̄
        let w = with(&|x| x.w_bar = e.w_bar * (1.0 - 1e-9));
        prop_assert!(!valid(&w), "w_bar·(1 − 1e-9) passed");
        let mut wide = (*c).clone();
        wide.param_box.m_v *= 1.0 + 1e-9;
        wide.param_box.mu = wide.param_box.mu.min(wide.param_box.m_v);
        prop_assert!(!valid(&wide), "M_v·(1 + 1e-9) passed");
        // P shrunk past the back-off (a larger ellipsoid): P ≻ I/radius² fails
        let p = with(&|x| x.p = e.p.map(|row| row.map(|v| v * (1.0 - 4.0 * e.backoff))));
        prop_assert!(!valid(&p), "P·(1 − 4m) passed");
    }
}
