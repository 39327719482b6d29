//! The shell re-proof's checks: the committed certificate, tampered copies, malformed input.

use crate::certificate::format::{CertEmbedding, Certificate, Claims};
use crate::certificate::verify::verify;

const SHELL: &str =
    include_str!("../../../../certificates/shell-quadratic-straight-v0.6-msigma0.08.json");

fn cert() -> Certificate {
    Certificate::from_json(SHELL).unwrap()
}

fn claims(c: &mut Certificate) -> &mut crate::certificate::format::ShellClaims {
    match &mut c.claims {
        Claims::Shell(s) => s,
        _ => panic!("a shell certificate"),
    }
}

fn first_failure(c: &Certificate) -> String {
    let r = verify(c).unwrap();
    assert!(!r.is_valid());
    r.first_failure().unwrap()
}

#[test]
fn the_committed_certificate_is_valid_and_round_trips() {
    let c = cert();
    assert_eq!(c.embedding, CertEmbedding::NoPolytope);
    assert_eq!(c.to_json(), SHELL);
    assert!(verify(&c).unwrap().is_valid());
}

#[test]
fn tampering_fails_and_an_exhausted_budget_is_not_verified() {
    let mut c = cert();
    claims(&mut c).alpha *= 3.0;
    assert!(first_failure(&c).starts_with("psi"));
    let mut c = cert();
    claims(&mut c).gamma_b *= 1.5;
    assert!(first_failure(&c).contains("boundary of R"));
    let mut c = cert();
    claims(&mut c).radius *= 0.9;
    assert!(first_failure(&c).starts_with("radius"));
    let mut c = cert();
    c.param_box.m_sigma *= 1.5;
    assert!(first_failure(&c).starts_with("w_bar"));
    let mut c = cert();
    claims(&mut c).proof.verify_max_cells = 10;
    assert!(first_failure(&c).contains("not verified (budget)"));
}

/// Each way the branch and bound ends without a verdict fails its own check, decided by the
/// verdict's variant (not its text): the faces' budget and a face proof that fails fail the
/// boundary check and skip ψ; the shell's budget fails ψ after the faces are proven. The
/// texts are pinned: they are what `slipcert verify` prints.
#[test]
fn each_inconclusive_verdict_fails_its_own_check() {
    let check = |c: &Certificate, claim: &str| {
        verify(c)
            .unwrap()
            .checks
            .into_iter()
            .find(|k| k.claim.starts_with(claim))
    };
    let (faces, psi) = ("V > gamma_b on the boundary of R", "psi = grad V");
    // the faces' budget (the committed proof needs 82 face cells)
    let mut c = cert();
    claims(&mut c).proof.verify_max_cells = 10;
    let f = check(&c, faces).expect("the faces are checked");
    assert!(!f.passed);
    assert_eq!(
        f.detail,
        "not verified (budget): V > γ_b on ∂R not proven: cell budget of 10 exhausted after 11 face cells"
    );
    assert!(check(&c, psi).is_none());
    // a face proof that fails within its budget: γ_b raised above V somewhere on ∂R
    let mut c = cert();
    claims(&mut c).gamma_b *= 1.5;
    let f = check(&c, faces).expect("the faces are checked");
    assert!(!f.passed);
    assert!(
        f.detail.ends_with(" face cells") && !f.detail.contains("budget"),
        "{}",
        f.detail
    );
    assert!(check(&c, psi).is_none());
    // the shell's budget (the committed proof needs 22,253 shell cells), the faces proven
    let mut c = cert();
    claims(&mut c).proof.verify_max_cells = 1000;
    assert!(check(&c, faces).expect("the faces are checked").passed);
    let p = check(&c, psi).expect("psi is checked");
    assert!(!p.passed);
    assert!(
        p.detail
            .starts_with("not verified (budget): cell budget of 1000 exhausted after "),
        "{}",
        p.detail
    );
}

#[test]
fn a_p_whose_unit_set_misses_the_origin_fails_before_any_branch_and_bound() {
    let c = cert();
    let r = verify(&c).expect("well-formed");
    let check = r
        .checks
        .iter()
        .find(|k| k.claim.starts_with("V(0) < 1"))
        .expect("the origin check is reported");
    assert!(check.passed, "{}", check.detail);
    // adding 1 to P's constant entry keeps P ⪰ 0 but lifts V(0) above 1: {V ≤ 1} no
    // longer holds e = 0 (and for a large shift is empty, its shell vacuously "proven")
    let mut c = Certificate::from_json(include_str!(
        "../../../../certificates/shell-quartic-straight-v0.3-msigma0.5.json"
    ))
    .unwrap();
    let s = claims(&mut c);
    assert!(
        s.basis.eval(&[0.0f64; 3])[0] == 1.0,
        "a basis with a constant term"
    );
    s.p[0][0] += 1.0;
    assert!(
        first_failure(&c).starts_with("V(0) < 1"),
        "{}",
        first_failure(&c)
    );
    let r = verify(&c).expect("well-formed");
    assert!(r.checks.iter().any(|k| k.detail.contains("not attempted")));
}

#[test]
fn malformed_shell_input_is_an_error_and_a_polytope_method_needs_a_polytope() {
    let mut c = cert();
    claims(&mut c).p.pop();
    assert!(verify(&c).is_err());
    let mut c = cert();
    claims(&mut c).proof.bound_tolerance = 0.0;
    assert!(verify(&c).is_err());
    // the budget comes from the file: above the stated limit it is refused before any work
    // (the re-proof's time and memory grow with it)
    let mut c = cert();
    claims(&mut c).proof.verify_max_cells = crate::certificate::format::MAX_VERIFY_CELLS + 1;
    let e = verify(&c).unwrap_err().to_string();
    assert!(e.contains("exceeds the limit 500000"), "{e}");
    // and so is a tolerance so fine that the four sublevel bounds would spend the whole budget
    let mut c = cert();
    claims(&mut c).proof.bound_tolerance = 1e-9;
    let e = verify(&c).unwrap_err().to_string();
    assert!(
        e.contains("violates the rule 1e-4 <= bound_tolerance < 1"),
        "{e}"
    );
    let mut e1 = crate::certificate::format::CertificateFile::from_json(include_str!(
        "../../../../certificates/e1-both-straight-v0.6-msigma0.05.json"
    ))
    .unwrap()
    .certificates[0]
        .clone();
    e1.embedding = CertEmbedding::NoPolytope;
    assert!(verify(&e1).is_err());
    let mut c = cert();
    c.embedding = CertEmbedding::E0;
    assert!(!verify(&c).unwrap().is_valid());
}
