//! The checks every method shares — dispatch, the validity label, malformed input, the
//! listed vertices as a set, the eigenvalue bracket of the first failure — and the helpers the
//! methods' tests use.

use super::{verify, VerifyError};
use crate::certificate::format::{Certificate, CertificateFile, Claims, FormatError, Lemma1Claims};
use crate::certificate::lemma1::{certify, Lemma1Config, Lemma1Outcome};
use crate::model::{Gains, InvalidValue, ParamBox};

mod proptests;

pub(super) const E0_BOTH: &str =
    include_str!("../../../certificates/e0-both-straight-v0.6-msigma0.1.json");
pub(super) const E1_BOTH: &str =
    include_str!("../../../certificates/e1-both-straight-v0.6-msigma0.05.json");
const INFEASIBLE: &str =
    include_str!("../../../certificates/e0-lemma1-infeasible-paper-box-msigma1.json");

/// An admissible Lemma 1 certificate (M_v·M_σ = 0.003 < ρβd ≈ 0.0066).
pub(super) fn cert() -> Certificate {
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

pub(super) fn claims(c: &mut Certificate) -> &mut Lemma1Claims {
    match &mut c.claims {
        Claims::Lemma1(l) => l,
        _ => unreachable!("a Lemma 1 certificate"),
    }
}

pub(super) fn failed(c: &Certificate) -> Vec<String> {
    verify(c)
        .unwrap()
        .failures()
        .map(|f| f.claim.clone())
        .collect()
}

pub(super) fn committed(text: &str, method: &str) -> Certificate {
    CertificateFile::from_json(text)
        .unwrap()
        .certificates
        .into_iter()
        .find(|c| c.method() == method)
        .unwrap()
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
        verify(&c),
        Err(VerifyError::Invalid(InvalidValue { name: "k2", .. }))
    ));
    let text = cert().to_json().replace("\"e0\"", "\"e7\"");
    assert!(matches!(
        Certificate::from_json(&text),
        Err(FormatError::Json(m)) if m.contains("e7")
    ));
    assert!(matches!(
        Certificate::from_json("{\"schema\": \"slipcert-certificate/9\"}"),
        Err(FormatError::Schema(_))
    ));
    assert!(Certificate::from_json("not json").is_err());
}

/// The listed vertices are a set of exact matrices: a reordered list or `-0.0` for `0.0`
/// (the same rational) is the same list, and one changed entry is not.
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
        let r = verify(&t).unwrap();
        assert!(r.is_valid(), "{method}: {:?}", r.first_failure());
        // a vertex that is not one of the model's still fails
        let mut bad = t.clone();
        match &mut bad.claims {
            Claims::Lemma1(l) => l.vertices[0][2][2] += 1.0,
            Claims::Ellipsoid(e) => e.vertices[0][2][2] += 1.0,
            Claims::Lemma1Infeasibility(i) => i.vertices[0][2][2] += 1.0,
            Claims::Shell(_) => unreachable!(),
        }
        assert!(failed(&bad)
            .contains(&"listed vertex matrices are those of the stated gains and box".to_string()));
    }
    // the infeasibility proof pairs Z_j with the listed order: reversing the vertices
    // alone must change the proof (it pairs other Z_j with other vertices)
    let mut c = committed(INFEASIBLE, "lemma1-infeasibility");
    if let Claims::Lemma1Infeasibility(i) = &mut c.claims {
        i.vertices.reverse();
    }
    assert!(!verify(&c).unwrap().is_valid());
}

/// Only the first failing inequality gets the costly eigenvalue bracket (a 60-step exact
/// bisection): a file with many failing LMIs must not stall `verify`.
#[test]
fn only_the_first_failing_inequality_gets_an_eigenvalue_bracket() {
    let mut c = cert();
    claims(&mut c).c3 *= 100.0;
    let r = verify(&c).unwrap();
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
