//! Ellipsoid certificates: the stated bounds must be positive, not only large enough.

use crate::certificate::format::{Certificate, Claims, EllipsoidClaims};
use crate::certificate::verify::tests::{committed, failed, E0_BOTH, E1_BOTH};
use crate::certificate::verify::verify;

fn ellipsoid(c: &mut Certificate) -> &mut EllipsoidClaims {
    match &mut c.claims {
        Claims::Ellipsoid(e) => e,
        _ => unreachable!("an ellipsoid certificate"),
    }
}

/// Negated component bounds and a negated radius fail on E0 and E1: `b_i² ≥ (P⁻¹)_ii` alone
/// would certify `|e_i| ≤ −b_i`.
#[test]
fn negated_component_bounds_fail_e0_and_e1() {
    for text in [E0_BOTH, E1_BOTH] {
        let mut c = committed(text, "ellipsoid");
        assert!(verify(&c).unwrap().is_valid());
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
