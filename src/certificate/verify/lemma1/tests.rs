//! Lemma 1 certificates: the exported one verifies, and each claim changed past its bound fails.

use crate::certificate::format::{Certificate, Lemma1Claims};
use crate::certificate::lemma1::{certify, Lemma1Config, Lemma1Outcome};
use crate::certificate::verify::tests::{cert, claims, committed, failed, E0_BOTH};
use crate::certificate::verify::verify;
use crate::model::{Gains, ParamBox};

#[test]
fn exported_certificate_verifies_and_survives_json() {
    let c = cert();
    assert!(verify(&c).unwrap().is_valid());
    let back = Certificate::from_json(&c.to_json()).unwrap();
    assert_eq!(back, c);
    assert!(verify(&back).unwrap().is_valid());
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
    let r = verify(&c).unwrap();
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
    assert!(f.contains(&"listed vertex matrices are those of the stated gains and box".to_string()));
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

/// Negative `basin_radius`, `delta_max` and `decay_rate` fail: each has a lower bound (`> 0`)
/// besides its upper one.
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

/// `u_b = 0` is an ultimate bound only as a limit: accepted exactly when `M_v·M_σ = 0`
/// (exponential stability), never otherwise, and a negative one fails.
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
    let r = verify(&c0).unwrap();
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

/// A non-admissible Lemma 1 certificate states no bound: `u_b` and `basin_radius` are null,
/// and a number there (schema /2) is malformed; schema /1 files, which stored them, are
/// still read and labelled as no guarantee.
#[test]
fn a_non_admissible_certificate_states_no_bound() {
    let l1 = committed(E0_BOTH, "lemma1");
    let l = l1.lemma1_claims().unwrap();
    assert!(!l.admissible);
    assert_eq!((l.u_b, l.basin_radius), (None, None));
    assert!(l1.to_json().contains("\"u_b\": null"));
    assert!(verify(&l1).unwrap().is_valid());
    let mut c = l1.clone();
    claims(&mut c).u_b = Some(100.0);
    let e = verify(&c).unwrap_err().to_string();
    assert!(e.contains("null when admissible is false"), "{e}");
    let mut c = cert();
    claims(&mut c).basin_radius = None;
    let e = verify(&c).unwrap_err().to_string();
    assert!(e.contains("states u_b and basin_radius"), "{e}");
    // schema /1 files stored the numbers: still read, checked and labelled
    let old = Certificate::from_json(include_str!(
        "../../../../tests/data/schema1-lemma1-e0.json"
    ))
    .unwrap();
    let r = verify(&old).unwrap();
    assert!(r.is_valid(), "{:?}", r.first_failure());
    assert!(r
        .checks
        .iter()
        .any(|c| c.claim.contains("not admissible: no guarantee")));
}
