//! Tests of the Lemma 1 search.
use super::export::{infeasibility_outcome, setup};
use super::search::{existence_verdict, Existence};
use super::*;
use crate::certificate::verify::verify_own_export;
use crate::lmi::SdpStatus;
use nalgebra::Matrix3;

fn reproducible() -> Lemma1Config {
    Lemma1Config {
        record_time: false,
        ..Lemma1Config::default()
    }
}

#[test]
fn paper_box_has_no_e0_cqlf() {
    let b = ParamBox::new(0.1, 1.0425, 0.7, 1.0).unwrap();
    match certify(&Gains::PAPER, &b, &reproducible()).unwrap() {
        Lemma1Outcome::NoCertificate(no) => {
            let ev = &no.evidence;
            assert_eq!(ev.status, "primal_infeasible");
            assert!(verify_own_export(&no.certificate).is_valid());
            let back = Certificate::from_json(&no.certificate.to_json()).unwrap();
            assert_eq!(back, no.certificate);
            // the Farkas ray is a real one: positive trace, small residual, PSD blocks
            assert!(ev.trace > 0.0);
            assert!(ev.residual < 1e-6, "{ev:?}");
            assert!(ev.min_eigenvalue > -1e-6, "{ev:?}");
        }
        other => panic!("expected no certificate, got {other:?}"),
    }
}

/// Clarabel's reduced-accuracy infeasibility is never a proof, whatever the ray.
#[test]
fn reduced_accuracy_infeasibility_is_inconclusive() {
    let st = |r| SdpStatus::PrimalInfeasible {
        reduced_accuracy: r,
    };
    assert_eq!(existence_verdict(st(false)), Existence::Infeasible);
    assert!(
        matches!(existence_verdict(st(true)), Existence::Inconclusive(w)
            if w.contains("almost_primal_infeasible"))
    );
    assert!(matches!(
        existence_verdict(SdpStatus::NumericalTrouble {
            reason: "MaxIterations"
        }),
        Existence::Inconclusive(_)
    ));
}

/// The exact check decides: the paper box's ray proves infeasibility; the same ray with
/// one multiplier made indefinite, or all but one dropped, does not, and the outcome is
/// inconclusive (never "no certificate").
#[test]
fn a_ray_that_does_not_prove_infeasibility_is_inconclusive() {
    let b = ParamBox::new(0.1, 1.0425, 0.7, 1.0).unwrap();
    let cfg = reproducible();
    let vm = setup(&Gains::PAPER, &b, &cfg).unwrap();
    let RhoSearch::NoCqlf { evidence, z } = best_rho(&vm.vertices, 4).unwrap() else {
        panic!("the paper box has no CQLF")
    };
    let ok = infeasibility_outcome(&Gains::PAPER, &b, &cfg, &vm, evidence.clone(), &z);
    assert!(matches!(ok, Lemma1Outcome::NoCertificate(_)), "{ok:?}");
    let mut bad = z.clone();
    bad[0][(0, 0)] = -1.0;
    let out = infeasibility_outcome(&Gains::PAPER, &b, &cfg, &vm, evidence.clone(), &bad);
    assert!(
        matches!(&out, Lemma1Outcome::Inconclusive { reason } if reason.contains("Z_1 ⪰ 0")),
        "{out:?}"
    );
    // one vertex alone is stable: its multiplier alone cannot prove anything
    let mut one = vec![Matrix3::zeros(); z.len()];
    one[0] = z[0];
    let out = infeasibility_outcome(&Gains::PAPER, &b, &cfg, &vm, evidence, &one);
    assert!(
        matches!(&out, Lemma1Outcome::Inconclusive { reason } if reason.contains("Z_0")),
        "{out:?}"
    );
}

#[test]
fn straight_slow_box_is_certified_and_verifies() {
    let b = ParamBox::new(0.1, 0.6, 0.7, 0.1).unwrap();
    let cert = match certify(&Gains::PAPER, &b, &reproducible()).unwrap() {
        Lemma1Outcome::Certified(c) => c,
        other => panic!("expected a certificate, got {other:?}"),
    };
    assert_eq!(cert.validity, crate::embedding::Validity::Local);
    assert_eq!(cert.embedding, Embedding::E0);
    let report = verify_own_export(&cert);
    assert!(report.is_valid(), "{:?}", report.first_failure());
    let c = cert.lemma1_claims().unwrap();
    assert!(c.c1 > 0.0 && c.c3 > 0.0 && c.c2 >= c.c1);
    // ρ is the certified quantity: recompute from the constants
    let rho = c.c3 / c.c4 * (c.c1 / c.c2).sqrt();
    assert!(c.rho <= rho && c.rho > 0.999 * rho);
    let u_b = c.delta / (c.rho * c.beta);
    assert_eq!(c.u_b.is_some(), c.admissible);
    assert!(c.u_b.is_none_or(|x| x >= u_b && x <= u_b * (1.0 + 1e-12)));
    assert!((u_b * c.rho * c.beta - b.delta()).abs() < 1e-12 * u_b.max(1.0));
}

/// The one-shot SDP attains the largest ρ: no fixed-κ SDP on a fine grid of κ (200 values,
/// ratio 1.035, over [1, 1e3]) finds a better `P`, the grid comes within 0.1 % of it, and the
/// golden-section search of the fallback finds no more (it stops on a flat stretch of ρ(κ),
/// here 0.47 % below). With the wrong exponent in the power cone (1/3: c3·m² instead of
/// c3²·m) the optimum would be another, worse `P`.
#[test]
fn one_shot_sdp_attains_the_largest_rho() {
    let b = ParamBox::new(0.1, 0.6, 0.7, 0.1).unwrap();
    let vm = setup(&Gains::PAPER, &b, &reproducible()).unwrap();
    let opt = optimal_rho(&vm.vertices).unwrap();
    assert_eq!(
        opt.status,
        SdpStatus::Solved {
            reduced_accuracy: false
        }
    );
    let dverts: Vec<_> = vm
        .vertices
        .iter()
        .map(|a| nalgebra::DMatrix::from_fn(3, 3, |i, j| a[(i, j)]))
        .collect();
    let mut ks = super::search::KappaSdp::new(dverts, 1.0).unwrap();
    let grid = (0..200)
        .map(|i| {
            let (out, p, _) = ks.solve(1e3f64.powf(i as f64 / 199.0)).unwrap();
            assert!(out.status.is_solved());
            let p = Matrix3::from_fn(|i, j| 0.5 * (p[(i, j)] + p[(j, i)]));
            super::search::rho_of(&p, &vm.vertices).0
        })
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(opt.rho >= grid * (1.0 - 1e-7), "{} vs grid {grid}", opt.rho);
    assert!(opt.rho <= grid * (1.0 + 1e-3), "{} vs grid {grid}", opt.rho);
    let RhoSearch::Found { rho: golden, .. } = best_rho(&vm.vertices, 40).unwrap() else {
        panic!("a CQLF exists")
    };
    assert!(opt.rho >= golden * (1.0 - 1e-7), "{} vs {golden}", opt.rho);
    // and certify states it, in one solve
    let Lemma1Outcome::Certified(c) = certify(&Gains::PAPER, &b, &reproducible()).unwrap() else {
        panic!()
    };
    assert_eq!(c.solver.solves, 1);
    let rho = c.lemma1_claims().unwrap().rho;
    assert!(
        rho <= opt.rho && rho >= opt.rho * (1.0 - 1e-8),
        "{rho} vs {}",
        opt.rho
    );
}

/// When the one-shot SDP gives no answer, certify falls back on the existence SDP and the κ
/// search instead of reporting the failure as "no certificate". On this box (the first
/// problem of examples/bench_lemma1_throughput.rs) Clarabel ends the one-shot SDP with
/// InsufficientProgress; whatever it does, the certificate verifies and its solve count says
/// which path it took.
#[test]
fn a_failed_one_shot_sdp_falls_back_on_the_kappa_search() {
    let g = Gains::new(1.1173885302230824, 19.930018567808556, 0.8863007149289964).unwrap();
    let b = ParamBox::new(
        0.09764050716424429,
        0.40155493953709964,
        0.05170023125497947,
        0.028787152139321086,
    )
    .unwrap();
    let vm = setup(&g, &b, &reproducible()).unwrap();
    let opt = optimal_rho(&vm.vertices).unwrap();
    let Lemma1Outcome::Certified(c) = certify(&g, &b, &reproducible()).unwrap() else {
        panic!()
    };
    assert!(verify_own_export(&c).is_valid());
    assert_eq!(
        c.solver.solves == 1,
        opt.status.is_solved(),
        "{:?}",
        opt.status
    );
}

#[test]
fn same_input_gives_identical_certificates() {
    let b = ParamBox::new(0.1, 0.6, 0.7, 0.1).unwrap();
    let a = certify(&Gains::PAPER, &b, &reproducible()).unwrap();
    let c = certify(&Gains::PAPER, &b, &reproducible()).unwrap();
    match (a, c) {
        (Lemma1Outcome::Certified(a), Lemma1Outcome::Certified(c)) => {
            assert_eq!(a.to_json(), c.to_json())
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn bad_settings_are_errors_naming_the_rule() {
    let b = ParamBox::new(0.1, 0.6, 0.7, 0.1).unwrap();
    let e = certify(
        &Gains::PAPER,
        &b,
        &Lemma1Config {
            beta: 1.0,
            ..reproducible()
        },
    )
    .unwrap_err();
    assert_eq!(e.to_string(), "beta = 1 violates the rule 0 < beta < 1");
    let e = certify(
        &Gains::PAPER,
        &b,
        &Lemma1Config {
            domain: Lemma1Domain::Ball(-1.0),
            ..reproducible()
        },
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "domain = -1 violates the rule domain > 0 and finite"
    );
}
