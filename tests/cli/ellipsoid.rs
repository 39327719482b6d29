//! Invariant-ellipsoid certificates across layers: the E1 search reproduces the committed
//! certificate, the committed certificates bound the straight-line equilibria (analysis) and
//! simulated trajectories of the real robot (sim), and tampering is caught by `verify`.
//! The committed files in `certificates/` are loaded instead of searching them again.

use nalgebra::{Matrix3, Vector3};
use slipcert::certificate::format::{Claims, Level};
use slipcert::embedding::Validity;
use slipcert::{
    certify_ellipsoid, simulate, verify, Certificate, CertificateFile, EllipsoidConfig,
    EllipsoidOutcome, Embedding, Gains, ParamBox, Sampling, SimConfig,
};

fn committed(name: &str) -> Vec<Certificate> {
    let path = format!("{}/certificates/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    CertificateFile::from_json(&text).unwrap().certificates
}

/// The committed certificate of `method` in the file `name`.
fn committed_one(name: &str, method: &str) -> Certificate {
    committed(name)
        .into_iter()
        .find(|c| c.method().name() == method)
        .unwrap_or_else(|| panic!("{name} holds no {method} certificate"))
}

const E1_STRAIGHT: &str = "e1-both-straight-v0.6-msigma0.05.json";

fn straight(v: f64, ms: f64) -> ParamBox {
    ParamBox::new(v, v, 0.0, ms).unwrap()
}

fn e1_search(b: &ParamBox) -> EllipsoidOutcome {
    let cfg = EllipsoidConfig {
        embedding: Embedding::E1,
        record_time: false,
        ..EllipsoidConfig::default()
    };
    certify_ellipsoid(&Gains::PAPER, b, &cfg).unwrap()
}

/// The one E1 search of this file: it finds exactly the committed certificate, which is
/// nonlinear, verifies, and round-trips through JSON.
#[test]
fn e1_search_on_the_straight_box_reproduces_the_committed_certificate() {
    let EllipsoidOutcome::Certified(c) = e1_search(&straight(0.6, 0.05)) else {
        panic!("expected a certificate")
    };
    assert_eq!(c.validity, Validity::Nonlinear);
    assert_eq!(c.embedding, Embedding::E1);
    assert_eq!(*c, committed_one(E1_STRAIGHT, "ellipsoid"));
    assert!(verify(&c).unwrap().is_valid());
    let back = Certificate::from_json(&c.to_json()).unwrap();
    assert!(verify(&back).unwrap().is_valid());
}

#[test]
fn committed_e1_certificate_has_a_basin_and_a_tampered_interval_fails() {
    let c = committed_one(E1_STRAIGHT, "ellipsoid");
    let e = c.ellipsoid_claims().unwrap();
    assert!(matches!(e.basin_gamma, Level::Value(g) if g > 1.0));
    // a tampered interval end is caught by the exact re-derivation
    let mut bad = c.clone();
    if let Claims::Ellipsoid(x) = &mut bad.claims {
        let m = x.model.as_mut().unwrap();
        m.intervals.get_mut("omega").unwrap()[1] *= 0.9;
    }
    let r = verify(&bad).unwrap();
    assert!(
        r.failures().any(|f| f.claim.contains("omega")),
        "{:?}",
        r.first_failure()
    );
}

#[test]
fn e1_search_on_the_boxes_of_simulations_2_and_5_says_where_it_failed() {
    for b in [straight(0.6, 0.1), straight(0.3, 0.5)] {
        match e1_search(&b) {
            EllipsoidOutcome::NotFound { reason } => {
                assert!(reason.heading_extent_exceeded(), "{reason}");
                let reason = reason.to_string();
                assert!(reason.contains("step 1: box"), "{reason}");
                assert!(reason.contains("FAILED: the heading extent"), "{reason}");
            }
            other => panic!("{b:?}: {other:?}"),
        }
    }
}

/// The worked example of why E0 results are local: the Table 2 steady states of II and V
/// (the straight-line equilibria, docs/math.md §8) have e2 and e3 inside the E0
/// componentwise bounds of their straight boxes, but e1 outside — the linearization never
/// drives e1 on a straight line, the nonlinear v_ref (cos e3 − 1) term does.
#[test]
fn straight_line_equilibria_leave_e0_bounds_in_e1_only_and_stay_inside_e1_bounds() {
    use slipcert::analysis::equilibrium::straight_line;
    for (v, s, file) in [
        (0.6, 0.1, "e0-both-straight-v0.6-msigma0.1.json"),
        (0.3, 0.5, "e0-both-straight-v0.3-msigma0.5.json"),
    ] {
        let eq = straight_line(&Gains::PAPER, v, s).unwrap().e;
        let c = committed_one(file, "ellipsoid");
        let cb = c.ellipsoid_claims().unwrap().component_bounds;
        assert!(
            eq[1].abs() < cb[1] && eq[2].abs() < cb[2],
            "v={v}: {eq:?} vs {cb:?}"
        );
        assert!(
            eq[0].abs() > cb[0],
            "v={v}: e1 = {} inside {}",
            eq[0],
            cb[0]
        );
    }
    // where an E1 certificate exists, its bounds contain all three components
    let eq = straight_line(&Gains::PAPER, 0.6, 0.05).unwrap().e;
    let c = committed_one(E1_STRAIGHT, "ellipsoid");
    let cb = c.ellipsoid_claims().unwrap().component_bounds;
    assert!((0..3).all(|i| eq[i].abs() < cb[i]), "{eq:?} vs {cb:?}");
}

/// On the straight boxes of II and V the E0 ellipsoid bound on ‖e‖ is at least 10× tighter
/// than Lemma 1's u_b (the committed `--method both` certificates).
#[test]
fn e0_ellipsoid_is_ten_times_tighter_than_lemma1_on_straight_boxes() {
    for file in [
        "e0-both-straight-v0.6-msigma0.1.json",
        "e0-both-straight-v0.3-msigma0.5.json",
    ] {
        // not admissible (u_b null): δ/(ρβ), the bound Lemma 1 gives on a domain d > δ/(ρβ)
        let l = committed_one(file, "lemma1");
        let l = l.lemma1_claims().unwrap();
        let u_b = l.u_b.unwrap_or(l.delta / (l.rho * l.beta));
        let r = committed_one(file, "ellipsoid")
            .ellipsoid_claims()
            .unwrap()
            .radius;
        assert!(u_b / r >= 10.0, "{file}: {}", u_b / r);
    }
}

/// A nonlinear certificate is a claim about the real robot: simulate it from the basin
/// boundary under admissible slip (constant at the bound, and a resonant sinusoid) and check
/// V(t) ≤ 1 + (V(0) − 1)e^{−αt} at every sample.
#[test]
fn simulated_trajectories_from_the_e1_basin_respect_the_certificate() {
    use slipcert::sim::{ReferenceProfile, SlipProfile};
    let c = committed_one(E1_STRAIGHT, "ellipsoid");
    let e = c.ellipsoid_claims().unwrap();
    let Level::Value(gb) = e.basin_gamma else {
        panic!()
    };
    let p = Matrix3::from_fn(|i, j| e.p[i][j]);
    let v = |x: &Vector3<f64>| (x.transpose() * p * x)[0];
    // initial errors on the basin boundary along the three axes and a diagonal
    let dirs = [
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(0.0, 1.0, 0.0),
        Vector3::new(0.0, 0.0, -1.0),
        Vector3::new(0.3, -0.5, 1.0),
    ];
    for (k, dir) in dirs.iter().enumerate() {
        let e0 = dir * ((gb * 0.999) / v(dir)).sqrt();
        // reference at the origin heading 0: e = R(θ)(q_ref − q) with θ = −e3
        let th = -e0[2];
        let (c, s) = (th.cos(), th.sin());
        let q0 = [-(c * e0[0] - s * e0[1]), -(s * e0[0] + c * e0[1]), th];
        for slip in [
            SlipProfile::Constant(0.05),
            SlipProfile::Constant(-0.05),
            SlipProfile::Sinusoid {
                amplitude: 0.05,
                frequency: 2.6 / (2.0 * std::f64::consts::PI),
                phase: 0.0,
            },
        ] {
            let cfgs = SimConfig {
                gains: Gains::PAPER,
                reference: ReferenceProfile::Constant { v: 0.6, omega: 0.0 },
                slip,
                q0_pos: q0,
                q0_ref: [0.0; 3],
                t_end: 60.0,
                options: slipcert::ode::Options::default(),
                window: Some((0.0, 60.0)),
            };
            let r = simulate(
                &cfgs,
                &Sampling {
                    output_step: Some(0.01),
                    ..Sampling::default()
                },
            )
            .unwrap();
            let v0 = v(&Vector3::from(r.samples[0].signals.e));
            assert!((v0 - gb * 0.999).abs() < 1e-9 * gb, "start {v0} vs {gb}");
            for smp in &r.samples {
                let vt = v(&Vector3::from(smp.signals.e));
                let allowed = 1.0 + (v0 - 1.0).max(0.0) * (-e.alpha * smp.t).exp();
                assert!(
                    vt <= allowed + 1e-9,
                    "dir {k}: V({}) = {vt} > {allowed}",
                    smp.t
                );
            }
        }
    }
}
