use nalgebra::{Matrix3, Vector3};

use super::checks::Prepared;
use super::trials::unit;
use super::*;
use crate::analysis::equilibrium::straight_line;
use crate::certificate::format::CertificateFile;
use crate::certificate::{Basin, Lyapunov};
use crate::model::{error_rhs, Theta};
use crate::sim::{posture_error, SlipState};

const STRAIGHT_06: &str =
    include_str!("../../../certificates/e0-both-straight-v0.6-msigma0.1.json");

/// The E0 ellipsoid guarantee of the straight box v_ref = 0.6, M_σ = 0.1.
fn ellipsoid_06() -> Guarantee {
    let f = CertificateFile::from_json(STRAIGHT_06).unwrap();
    f.certificates
        .iter()
        .find(|c| c.method() == "ellipsoid")
        .unwrap()
        .guarantee()
}

fn lemma1_06() -> Guarantee {
    let f = CertificateFile::from_json(STRAIGHT_06).unwrap();
    f.certificates
        .iter()
        .find(|c| c.method() == "lemma1")
        .unwrap()
        .guarantee()
}

fn quick(trials: usize, t_end: f64) -> FalsifyConfig {
    FalsifyConfig {
        trials,
        t_end,
        late_window: 10.0,
        ..FalsifyConfig::default()
    }
}

fn no_progress() {}

#[test]
fn postures_invert_the_error_map() {
    for k in 0..200u64 {
        let e = [
            3.0 * (unit(7, 3 * k) - 0.5),
            3.0 * (unit(7, 3 * k + 1) - 0.5),
            12.0 * (unit(7, 3 * k + 2) - 0.5),
        ];
        let (q_ref, q_pos) = postures_for_error(&e);
        assert_eq!(q_ref, [0.0; 3]);
        let back = posture_error(&q_ref, &q_pos);
        for i in 0..3 {
            assert!(
                (back[i] - e[i]).abs() <= 1e-15 * (1.0 + e[i].abs()),
                "{e:?} -> {back:?}"
            );
        }
    }
}

#[test]
fn worst_sigma_maximizes_the_growth_of_v() {
    let g = ellipsoid_06();
    let q = g.lyapunov.quadratic().unwrap();
    let p = Matrix3::from_fn(|i, j| q[i][j]);
    let gains = Gains::PAPER;
    let m = 0.3;
    let mut decisive = 0;
    for k in 0..500u64 {
        let e = Vector3::new(
            0.4 * (unit(11, 4 * k) - 0.5),
            0.6 * (unit(11, 4 * k + 1) - 0.5),
            2.0 * (unit(11, 4 * k + 2) - 0.5),
        );
        let v_ref = 0.1 + unit(11, 4 * k + 3);
        let vdot = |sigma: f64| {
            let th = Theta {
                v_ref,
                omega_ref: 0.2,
                sigma,
            };
            2.0 * e.dot(&(p * error_rhs(&gains, &th, &e)))
        };
        let qe2 = (p * e)[1];
        let s = worst_sigma(qe2, v_ref + gains.k1() * e[0], m);
        assert!(s == m || s == -m);
        // Brute force over the two bounds (V̇ is affine in σ, so they are the extremes).
        let best = vdot(m).max(vdot(-m));
        assert!(vdot(s) >= best - 1e-9 * best.abs().max(1.0), "e = {e:?}");
        // The slope the rule uses agrees with a finite difference in σ.
        let fd = (vdot(1e-3) - vdot(-1e-3)) / 2e-3;
        let slope = -2.0 * qe2 * (v_ref + gains.k1() * e[0]);
        assert!(
            (fd - slope).abs() <= 1e-7 * slope.abs().max(1.0),
            "{fd} vs {slope}"
        );
        if (vdot(m) - vdot(-m)).abs() > 1e-6 {
            decisive += 1;
        }
    }
    assert!(
        decisive > 400,
        "the sign matters in most samples: {decisive}"
    );
}

#[test]
fn initial_errors_lie_in_the_basin() {
    let gains = Gains::PAPER;
    let cfg = quick(90, 1.0);
    // Everywhere (E0 ellipsoid): inside {V ≤ scale²}, boundary points on it.
    let g = ellipsoid_06();
    let prep = Prepared::new(&g).unwrap();
    let ts = trials(&gains, &g, &cfg).unwrap();
    let s2 = cfg.everywhere_scale * cfg.everywhere_scale;
    for t in &ts {
        let v = prep.v(&Vector3::from(t.e0));
        assert!(v <= s2, "{t:?}: V = {v}");
        match t.start {
            Start::Zero => assert_eq!(t.e0, [0.0; 3]),
            Start::Boundary => assert!(v > s2 * (1.0 - 1e-8), "V = {v}"),
            Start::Interior => assert!(v > 0.0),
        }
    }
    // Level(γ): inside {V ≤ γ}.
    let mut lv = g.clone();
    lv.basin = Basin::Level(0.7);
    let ts = trials(&gains, &lv, &cfg).unwrap();
    for t in &ts {
        let v = prep.v(&Vector3::from(t.e0));
        assert!(v <= 0.7);
        if t.start == Start::Boundary {
            assert!(v > 0.7 * (1.0 - 1e-8));
        }
    }
    // Ball(r) (Lemma 1): ‖e0‖ < r.
    let l1 = lemma1_06();
    let Basin::Ball(r) = l1.basin else {
        panic!("Lemma 1 has a ball basin")
    };
    let ts = trials(&gains, &l1, &cfg).unwrap();
    let mut interior = 0;
    for t in &ts {
        let n = Vector3::from(t.e0).norm();
        assert!(n < r);
        if t.start == Start::Interior {
            interior += 1;
            assert!(n > 0.0);
        }
    }
    assert_eq!(interior, 30);
}

#[test]
fn adversaries_stay_admissible() {
    let gains = Gains::PAPER;
    let g = ellipsoid_06();
    let prep = Prepared::new(&g).unwrap();
    let cfg = quick(40, 1.0);
    let ts = trials(&gains, &g, &cfg).unwrap();
    for t in &ts {
        let slip = t.adversary.slip(prep.m_sigma, &prep.p, &gains, cfg.dt_hold);
        let mut time = 0.0;
        for k in 0..200u64 {
            let e = [
                0.1 * (unit(3, 3 * k) - 0.5),
                0.3 * (unit(3, 3 * k + 1) - 0.5),
                unit(3, 3 * k + 2) - 0.5,
            ];
            let state = SlipState {
                e,
                v_ref: 0.6,
                v_x: 0.6 + gains.k1() * e[0],
                ..SlipState::default()
            };
            let next = slip.next_breakpoint(time);
            assert!(next > time, "{:?}: next {next} <= t {time}", t.adversary);
            let end = if next.is_finite() { next } else { time + 0.37 };
            let s = slip
                .piece_value(0.5 * (time + end), &state)
                .expect("piecewise constant");
            assert!(s.abs() <= 0.1, "{:?}: sigma = {s}", t.adversary);
            if let Adversary::BangBang { freq, phase } = t.adversary {
                // Constant sign on the piece, equal to the sine's sign inside it.
                for frac in [0.01, 0.5, 0.99] {
                    let x = (freq * (time + frac * (next - time)) + phase).sin();
                    assert!(x * s > 0.0, "bang-bang sign");
                }
            }
            time = end;
        }
    }
    // The kinds are all present among the first ten trials.
    let kinds: Vec<String> = ts[..10].iter().map(|t| t.adversary.kind()).collect();
    for k in [
        "worst-case(cert-V)",
        "worst-case(energy)",
        "bang-bang",
        "constant",
    ] {
        assert!(kinds.iter().any(|x| x == k), "{k} missing from {kinds:?}");
    }
}

#[test]
fn constant_slip_settles_on_the_section_8_equilibrium() {
    // The whole pipeline (re-centring, segments, dense checks) against docs/math.md §8.
    let gains = Gains::PAPER;
    let g = ellipsoid_06();
    let cfg = quick(1, 60.0);
    let trial = Trial {
        index: 0,
        adversary: Adversary::Constant { sigma: 0.1 },
        reference: ReferencePlan::Constant {
            v_ref: 0.6,
            omega_ref: 0.0,
        },
        e0: [0.05, -0.02, 0.3],
        start: Start::Interior,
    };
    let r = run_one(&gains, &g, &cfg, &trial).unwrap();
    let eq = straight_line(&gains, 0.6, 0.1).unwrap();
    assert!(r.stopped.is_none());
    assert_eq!(r.t_reached, 60.0);
    assert!(r.segments >= 12, "segments of at most 5 s: {}", r.segments);
    for i in 0..3 {
        assert!(
            (r.late_max_abs[i] - eq.e[i].abs()).abs() < 1e-6,
            "component {i}: {} vs {}",
            r.late_max_abs[i],
            eq.e[i]
        );
    }
    assert!((r.late_max_norm - eq.e.norm()).abs() < 1e-6);
    // e1 = v (cos e3 − 1) ≈ −3e−3 exceeds the local E0 bound 2.71e−3: a local excursion.
    assert!(r
        .excursions
        .iter()
        .any(|x| x.claim == Claim::ComponentBound(0)));
}

#[test]
fn integration_error_is_within_the_check_tolerance() {
    // rtol = atol = 1e−9 against 1e−12 over the full 200 s (resonant bang-bang, random slip):
    // the states at t_end differ by far less than state_tol, so the checks' slack is honest.
    let gains = Gains::PAPER;
    let g = ellipsoid_06();
    let cfg = quick(10, 200.0);
    let mut fine = cfg;
    fine.options.rtol = 1e-12;
    fine.options.atol = 1e-12;
    let ts = trials(&gains, &g, &cfg).unwrap();
    // Open-loop adversaries only: the state-feedback ones pick σ from the computed state, so
    // two tolerances realize different (equally admissible) σ sequences.
    for t in ts.iter().filter(|t| {
        matches!(
            t.adversary,
            Adversary::BangBang { .. } | Adversary::RandomPiecewise { .. }
        )
    }) {
        let a = run_one(&gains, &g, &cfg, t).unwrap();
        let b = run_one(&gains, &g, &fine, t).unwrap();
        assert_eq!(a.t_reached, cfg.t_end);
        for i in 0..3 {
            let d = (a.final_error[i] - b.final_error[i]).abs();
            assert!(
                d < 0.1 * cfg.state_tol,
                "{}: e{} at t_end differs by {d:e}",
                t.adversary.describe(),
                i + 1
            );
        }
    }
}

#[test]
fn same_seed_same_report_other_seed_other_trials() {
    let gains = Gains::PAPER;
    let g = ellipsoid_06();
    let cfg = quick(12, 20.0);
    let a = falsify(&gains, &g, &cfg, &no_progress).unwrap();
    let b = falsify(&gains, &g, &cfg, &no_progress).unwrap();
    assert_eq!(a, b);
    let mut other = cfg;
    other.seed = 1;
    let c = trials(&gains, &g, &other).unwrap();
    let d = trials(&gains, &g, &cfg).unwrap();
    assert_ne!(c, d);
    assert_eq!(a.trials.len(), 12);
    assert!(a.trials.iter().enumerate().all(|(i, r)| r.trial.index == i));
}

#[test]
fn progress_is_called_once_per_trial() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let count = AtomicUsize::new(0);
    let tick = || {
        count.fetch_add(1, Ordering::Relaxed);
    };
    falsify(&Gains::PAPER, &ellipsoid_06(), &quick(7, 2.0), &tick).unwrap();
    assert_eq!(count.load(Ordering::Relaxed), 7);
}

#[test]
fn a_wrong_nonlinear_certificate_is_caught() {
    // The ellipsoid shrunk 10× in radius (P × 100, bounds / 10), claimed for the nonlinear
    // robot: the resonant adversaries drive V far above 1.
    let gains = Gains::PAPER;
    let mut g = ellipsoid_06();
    let Lyapunov::Quadratic(q) = &mut g.lyapunov else {
        panic!()
    };
    for row in q.iter_mut() {
        for x in row.iter_mut() {
            *x *= 100.0;
        }
    }
    g.norm_bound = g.norm_bound.map(|r| r / 10.0);
    g.component_bounds = g.component_bounds.map(|c| c.map(|x| x / 10.0));
    g.validity = "nonlinear".into();
    let rep = falsify(&gains, &g, &quick(10, 30.0), &no_progress).unwrap();
    assert_eq!(rep.verdict, Verdict::Broken);
    let att = rep
        .worst_excursions
        .iter()
        .find(|(_, x)| x.claim == Claim::Attraction)
        .expect("attraction broken");
    assert!(att.1.ratio() > 10.0, "V / bound = {}", att.1.ratio());
    let norm = rep
        .worst_excursions
        .iter()
        .find(|(_, x)| x.claim == Claim::NormBound)
        .expect("norm bound broken");
    assert!(norm.1.value > norm.1.bound);
    assert!(rep.norm_ratio.unwrap() < 1.0);
}

#[test]
fn a_wrong_radius_alone_is_caught() {
    // Same P, only the stated radius 10× too small: ‖e‖ ≤ radius·√V fails.
    let mut g = ellipsoid_06();
    g.norm_bound = g.norm_bound.map(|r| r / 10.0);
    g.validity = "nonlinear".into();
    let rep = falsify(&Gains::PAPER, &g, &quick(4, 10.0), &no_progress).unwrap();
    assert_eq!(rep.verdict, Verdict::Broken);
    assert!(rep
        .worst_excursions
        .iter()
        .any(|(_, x)| x.claim == Claim::NormBound));
}

#[test]
fn local_certificate_excursions_are_not_failures() {
    let rep = falsify(
        &Gains::PAPER,
        &ellipsoid_06(),
        &quick(10, 30.0),
        &no_progress,
    )
    .unwrap();
    assert!(!rep.binding);
    // The nonlinear e1 = v (cos e3 − 1) leaves the E0 e1 bound: reported, not broken.
    assert_eq!(rep.verdict, Verdict::LocalExcursions);
    // The found late ‖e‖ stays below the E0 radius on this box.
    let r = rep.norm_ratio.unwrap();
    assert!(r > 1.0, "ratio {r}");
}

#[test]
fn lemma1_without_ultimate_bound_claims_nothing() {
    let g = lemma1_06();
    assert_eq!(g.norm_bound, None);
    let rep = falsify(&Gains::PAPER, &g, &quick(6, 10.0), &no_progress).unwrap();
    assert_eq!(rep.verdict, Verdict::Held);
    assert!(rep.norm_ratio.is_none());
    assert!(rep.found_norm.is_some());
}

#[test]
fn lemma1_bound_violation_is_caught() {
    // A Lemma 1 "nonlinear" claim with an ultimate bound far too small.
    let mut g = lemma1_06();
    g.norm_bound = Some(1e-4);
    g.validity = "nonlinear".into();
    let rep = falsify(&Gains::PAPER, &g, &quick(10, 20.0), &no_progress).unwrap();
    assert_eq!(rep.verdict, Verdict::Broken);
}

#[test]
fn bad_configuration_and_guarantee_are_rejected() {
    let gains = Gains::PAPER;
    let g = ellipsoid_06();
    let e = falsify(&gains, &g, &quick(0, 1.0), &no_progress).unwrap_err();
    assert_eq!(
        e.to_string(),
        "trials = 0 violates the rule 1 <= trials <= 1000000"
    );
    let e = falsify(&gains, &g, &quick(1, f64::NAN), &no_progress).unwrap_err();
    assert_eq!(e.to_string(), "t_end = NaN violates the rule t_end > 0");
    let e = falsify(&gains, &g, &quick(1, -1.0), &no_progress).unwrap_err();
    assert_eq!(e.to_string(), "t_end = -1 violates the rule t_end > 0");
    let mut bad = g.clone();
    set_p(&mut bad, 0, 0, -1.0);
    let e = falsify(&gains, &bad, &quick(1, 1.0), &no_progress).unwrap_err();
    assert_eq!(
        e.to_string(),
        "unusable guarantee: P is not positive definite"
    );
    let mut bad = g.clone();
    set_p(&mut bad, 0, 1, 5.0);
    let e = falsify(&gains, &bad, &quick(1, 1.0), &no_progress).unwrap_err();
    assert_eq!(e.to_string(), "unusable guarantee: P is not symmetric");
    let mut bad = g;
    bad.alpha = Some(0.0);
    let e = falsify(&gains, &bad, &quick(1, 1.0), &no_progress).unwrap_err();
    assert_eq!(
        e.to_string(),
        "unusable guarantee: alpha = 0 must be finite and > 0"
    );
}

#[test]
fn resonance_of_the_straight_box_is_the_damped_oscillator_frequency() {
    // Straight line: ë3 + k3 ė3 + k2 v² e3 = …, ω_d = √(k2 v² − k3²/4).
    let w = resonance(&Gains::PAPER, 0.6, 0.0);
    let want = (22.0 * 0.36 - 0.16f64).sqrt();
    assert!((w - want).abs() < 1e-12, "{w} vs {want}");
}

#[test]
fn varying_references_stay_in_the_box_and_every_trial_reaches_t_end() {
    // Regression: a piece boundary recomputed from t as floor(t/dwell) once formed an empty
    // segment and stopped most trials.
    let text = include_str!("../../../certificates/e0-lemma1-sim2-box.json");
    let g = CertificateFile::from_json(text).unwrap().certificates[0].guarantee();
    let prep = Prepared::new(&g).unwrap();
    let mut cfg = quick(20, 200.0);
    cfg.vary_reference = true;
    let ts = trials(&Gains::PAPER, &g, &cfg).unwrap();
    for t in &ts {
        let reference = t.reference.profile(&prep.pbox);
        let mut time = 0.0;
        while time < 200.0 {
            let next = reference.next_breakpoint(time);
            assert!(next > time);
            let (v, w) = reference.piece_value(0.5 * (time + next)).unwrap();
            assert!(prep.pbox.contains(&Theta {
                v_ref: v,
                omega_ref: w,
                sigma: 0.0
            }));
            time = next;
        }
    }
    let rep = falsify(&Gains::PAPER, &g, &cfg, &no_progress).unwrap();
    assert!(rep.stopped.is_empty(), "stopped: {:?}", rep.stopped);
    assert!(rep.trials.iter().all(|r| r.t_reached == 200.0));
}

fn set_p(g: &mut Guarantee, i: usize, j: usize, x: f64) {
    let Lyapunov::Quadratic(q) = &mut g.lyapunov else {
        panic!("a quadratic V")
    };
    q[i][j] = x;
}

const SHELL_08: &str =
    include_str!("../../../certificates/shell-quadratic-straight-v0.6-msigma0.08.json");

fn shell_08() -> Guarantee {
    CertificateFile::from_json(SHELL_08).unwrap().certificates[0].guarantee()
}

#[test]
fn shell_initial_errors_lie_in_the_basin_and_the_certificate_holds() {
    let g = shell_08();
    let Basin::Shell { gamma_b, region } = g.basin else {
        panic!("a shell basin")
    };
    let cfg = FalsifyConfig {
        trials: 30,
        t_end: 40.0,
        late_window: 10.0,
        ..FalsifyConfig::default()
    };
    for t in trials(&Gains::PAPER, &g, &cfg).unwrap() {
        assert!(g.lyapunov.value(&t.e0) <= gamma_b, "{:?}", t.e0);
        assert!((0..3).all(|i| t.e0[i].abs() <= region[i]));
    }
    let rep = falsify(&Gains::PAPER, &g, &cfg, &|| {}).unwrap();
    assert_eq!(rep.verdict, Verdict::Held);
}

#[test]
fn a_wrong_shell_certificate_is_caught() {
    let mut g = shell_08();
    g.norm_bound = g.norm_bound.map(|r| r * 0.3);
    let cfg = FalsifyConfig {
        trials: 10,
        t_end: 40.0,
        late_window: 10.0,
        ..FalsifyConfig::default()
    };
    let rep = falsify(&Gains::PAPER, &g, &cfg, &|| {}).unwrap();
    assert_eq!(rep.verdict, Verdict::Broken);
}

/// A shell certificate claims nothing outside its region R: a copy whose R is shrunk to a
/// tenth (0.053 in e3) starts its trajectories inside the small R, and constant slip ±0.08
/// carries e3 towards the equilibrium atan(0.08) ≈ 0.08, out of R. Every other bound is
/// the true certificate's, so only the region check can catch it.
#[test]
fn a_trajectory_leaving_the_proven_region_breaks_a_shell_certificate() {
    let mut g = shell_08();
    let Basin::Shell { region, .. } = &mut g.basin else {
        panic!("a shell basin")
    };
    for r in region.iter_mut() {
        *r *= 0.1;
    }
    let cfg = FalsifyConfig {
        trials: 10,
        t_end: 40.0,
        late_window: 10.0,
        ..FalsifyConfig::default()
    };
    let rep = falsify(&Gains::PAPER, &g, &cfg, &|| {}).unwrap();
    assert_eq!(rep.verdict, Verdict::Broken);
    let claims: Vec<Claim> = rep.worst_excursions.iter().map(|(_, x)| x.claim).collect();
    assert!(claims.contains(&Claim::Region), "{claims:?}");
    assert!(
        !claims
            .iter()
            .any(|c| matches!(c, Claim::NormBound | Claim::ComponentBound(_))),
        "only the region is wrong: {claims:?}"
    );
}

/// `(file, gains, guarantee)` of every certificate under `certificates/` that binds the
/// nonlinear robot (validity not `local`), read at test time so that new files are covered.
fn committed_nonlinear() -> Vec<(String, Gains, Guarantee)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("certificates");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    let mut out = Vec::new();
    for p in files {
        let f = CertificateFile::from_json(&std::fs::read_to_string(&p).unwrap()).unwrap();
        for c in &f.certificates {
            let Some(g) = c.try_guarantee() else { continue };
            // local: claims nothing about the robot; Lemma 1 without an admissible bound:
            // claims nothing to check
            if g.validity == "local" || (g.method == "lemma1" && g.norm_bound.is_none()) {
                continue;
            }
            let gains = Gains::new(c.gains.k1, c.gains.k2, c.gains.k3).unwrap();
            let name = format!(
                "{} ({})",
                p.file_name().unwrap().to_string_lossy(),
                g.method
            );
            out.push((name, gains, g));
        }
    }
    out
}

/// The same `V` as a quadratic shell guarantee, written in a richer basis that contains `e`
/// (the quadratic's matrix in the `e`-block): the same function, so the same claims hold.
fn in_basis(g: &Guarantee, to: crate::certificate::basis::Basis) -> Guarantee {
    let Lyapunov::Basis { basis, p } = &g.lyapunov else {
        panic!("a shell guarantee")
    };
    assert_eq!(*basis, crate::certificate::basis::Basis::Quadratic);
    let (n, l) = (to.dim(), to.linear_indices());
    let mut q = vec![0.0; n * n];
    for a in 0..3 {
        for b in 0..3 {
            q[l[a] * n + l[b]] = p[a * 3 + b];
        }
    }
    Guarantee {
        lyapunov: Lyapunov::Basis { basis: to, p: q },
        ..g.clone()
    }
}

/// Issue 8's soundness bar: no bound of any committed nonlinear certificate (E1 ellipsoid,
/// every shell file) is broken by 1,000 adversarial trials of 40 s each (all adversary kinds,
/// initial errors at 0, on the basin's boundary and inside it; the late window is the last
/// 15 s, where the found bounds of 200 s runs are already reached), and the committed
/// quadratic shell written in the lifted, quartic and sextic bases (the basis code path of every
/// check) holds over 200 trials. About 2 s of CPU per certificate: worth it, it is the bar
/// itself (`examples/bench_falsify` runs 1,000 trials of 200 s on one file).
#[test]
fn every_committed_nonlinear_certificate_survives_1000_adversarial_trials() {
    use crate::certificate::basis::Basis;
    let mut list = committed_nonlinear();
    assert!(
        list.iter().any(|(_, _, g)| g.method == "shell"),
        "no shell file"
    );
    assert!(
        list.iter().any(|(_, _, g)| g.method == "ellipsoid"),
        "no E1 file"
    );
    let committed = list.len();
    let quadratic: Vec<_> = list
        .iter()
        .filter(|(_, _, g)| {
            matches!(&g.lyapunov, Lyapunov::Basis { basis, .. } if *basis == Basis::Quadratic)
        })
        .cloned()
        .collect();
    for (name, gains, g) in quadratic {
        for to in [Basis::Lifted, Basis::Quartic, Basis::Sextic] {
            list.push((
                format!("{name} in the {} basis", to.name()),
                gains,
                in_basis(&g, to),
            ));
        }
    }
    for (k, (name, gains, g)) in list.iter().enumerate() {
        let cfg = FalsifyConfig {
            trials: if k < committed { 1000 } else { 200 },
            t_end: 40.0,
            late_window: 15.0,
            ..FalsifyConfig::default()
        };
        let t = std::time::Instant::now();
        let rep = falsify(gains, g, &cfg, &no_progress).unwrap();
        eprintln!(
            "{name}: {} trials in {:.2} s, late |e| found {:.4} (certified {:?})",
            rep.trials.len(),
            t.elapsed().as_secs_f64(),
            rep.found_norm.map_or(f64::NAN, |f| f.value),
            g.norm_bound
        );
        assert_eq!(rep.trials.len(), cfg.trials);
        assert!(rep.stopped.is_empty(), "{name}: stopped {:?}", rep.stopped);
        assert_eq!(
            rep.verdict,
            Verdict::Held,
            "{name}: {:?}",
            rep.worst_excursions
        );
        if let Basin::Shell { gamma_b, region } = g.basin {
            for r in &rep.trials {
                let e0 = r.trial.e0;
                assert!(g.lyapunov.value(&e0) <= gamma_b, "{name}: {e0:?}");
                assert!((0..3).all(|i| e0[i].abs() <= region[i]), "{name}: {e0:?}");
            }
        }
    }
}

/// The trig basis (`sin e3`, `1 − cos e3`: no quadratic lifts into it, and no trig
/// certificate is committed yet) through the basis code path: the initial errors lie in the
/// trig `V`'s own basin `{V ≤ γ_b} ∩ R` (on its boundary and inside, found along rays), and a
/// norm bound far below what trajectories reach is broken.
#[test]
fn falsify_samples_a_trig_basin_and_catches_a_false_trig_bound() {
    use crate::certificate::basis::Basis;
    let g = shell_08();
    let Lyapunov::Basis { p, .. } = &g.lyapunov else {
        panic!()
    };
    // z = (1, e1, e2, sin e3, 1 − cos e3, e2 sin e3, e1 sin e3): the quadratic's P on
    // (e1, e2, sin e3), zero elsewhere
    let (n, l) = (Basis::Trig.dim(), Basis::Trig.linear_indices());
    let mut q = vec![0.0; n * n];
    for a in 0..3 {
        for b in 0..3 {
            q[l[a] * n + l[b]] = p[a * 3 + b];
        }
    }
    let trig = Guarantee {
        lyapunov: Lyapunov::Basis {
            basis: Basis::Trig,
            p: q,
        },
        norm_bound: Some(0.01),
        ..g.clone()
    };
    let Basin::Shell { gamma_b, region } = trig.basin else {
        panic!()
    };
    let cfg = quick(30, 40.0);
    let ts = trials(&Gains::PAPER, &trig, &cfg).unwrap();
    let mut on_boundary = 0;
    for t in &ts {
        let v = trig.lyapunov.value(&t.e0);
        assert!(v <= gamma_b, "{:?}: V = {v}", t.e0);
        assert!((0..3).all(|i| t.e0[i].abs() <= region[i]), "{:?}", t.e0);
        // a boundary start is on the level set or on ∂R
        if t.start == Start::Boundary {
            let on_r = (0..3).any(|i| t.e0[i].abs() >= region[i] * (1.0 - 1e-9));
            assert!(on_r || v >= gamma_b * (1.0 - 1e-6), "{:?}: V = {v}", t.e0);
            on_boundary += 1;
        }
    }
    assert_eq!(on_boundary, 10);
    let rep = falsify(&Gains::PAPER, &trig, &cfg, &no_progress).unwrap();
    assert_eq!(rep.verdict, Verdict::Broken);
    assert!(rep
        .worst_excursions
        .iter()
        .any(|(_, x)| x.claim == Claim::NormBound && x.value > 0.01));
}

/// A shell basin that does not contain 0 (a `V` centred at c = (0, 0, 0.5), written in the
/// quartic basis, V(0) ≈ 1.2 > γ_b): every initial error, the "zero" starts included, lies in
/// `{V ≤ γ_b} ∩ R` (they used to fall back to 0, outside it); a basin with no point at all is
/// an error, not a run from outside it.
#[test]
fn shell_initial_errors_stay_in_a_basin_without_the_origin() {
    use crate::certificate::basis::Basis;
    let g = shell_08();
    let Lyapunov::Basis { p, .. } = &g.lyapunov else {
        panic!()
    };
    let c = [0.0, 0.0, 0.5];
    // V = (e − c)ᵀP(e − c) = [1, e]ᵀ M [1, e] on z = (1, e1, e2, e3, …)
    let n = Basis::Quartic.dim();
    let mut q = vec![0.0; n * n];
    let pc: Vec<f64> = (0..3)
        .map(|a| (0..3).map(|b| p[a * 3 + b] * c[b]).sum())
        .collect();
    q[0] = (0..3).map(|a| c[a] * pc[a]).sum();
    for a in 0..3 {
        q[a + 1] = -pc[a];
        q[(a + 1) * n] = -pc[a];
        for b in 0..3 {
            q[(a + 1) * n + b + 1] = p[a * 3 + b];
        }
    }
    let shifted = Guarantee {
        lyapunov: Lyapunov::Basis {
            basis: Basis::Quartic,
            p: q,
        },
        ..g.clone()
    };
    let Basin::Shell { gamma_b, region } = shifted.basin else {
        panic!()
    };
    assert!(shifted.lyapunov.value(&[0.0; 3]) > gamma_b);
    let ts = trials(&Gains::PAPER, &shifted, &quick(30, 40.0)).unwrap();
    for t in &ts {
        assert!(shifted.lyapunov.value(&t.e0) <= gamma_b, "{:?}", t);
        assert!((0..3).all(|i| t.e0[i].abs() <= region[i]), "{:?}", t.e0);
    }
    assert!(ts.iter().any(|t| t.start == Start::Boundary));
    let empty = Guarantee {
        basin: Basin::Shell {
            gamma_b: 1e-6,
            region,
        },
        ..shifted
    };
    let e = trials(&Gains::PAPER, &empty, &quick(3, 40.0)).unwrap_err();
    assert!(e.to_string().contains("no point of the shell basin"), "{e}");
}
