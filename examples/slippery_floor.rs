//! Choosing gains for a slippery floor — using only the crate's public re-exports.
//!
//! A robot follows the paper's reference (18) (`0.1 ≤ v_ref ≤ 0.1 + 0.3π` m/s,
//! `|ω_ref| ≤ 0.7` rad/s) on a floor where the wheels slip sideways by up to `|σ| ≤ 0.3`.
//! The user wants gains whose tracking error is certifiably small:
//!
//! 1. check the paper's gains `(1, 22, 0.8)`: Lemma 1 and the invariant ellipsoid on the
//!    linearization E0 (docs/math.md §3, §4);
//! 2. tune `(k1, k2, k3)` for the smallest certified ellipsoid bound on `‖e‖` — on a slippery
//!    floor the slip is the perturbation, and the ellipsoid's bound is what it costs
//!    (`TuneObjective::MinBound`; Lemma 1 cannot make `δ = M_v M_σ ≈ 0.31` admissible);
//! 3. export the best certificate as JSON, read it back and verify it exactly;
//! 4. simulate both gain sets on the reference with constant slip `σ = 0.3`, and attack the
//!    tuned certificate with admissible adversarial slip (the falsifier).
//!
//! E0 bounds are LOCAL: they speak about the linearized error dynamics; the simulation and the
//! falsifier show what the nonlinear robot does.
//! Run: `cargo run --release --example slippery_floor` (6.4 s of CPU; 33 s wall on the shared,
//! loaded 2-core machine).

use slipcert::{
    certify, certify_ellipsoid, falsify, rule17, simulate, tune, verify, Certificate,
    EllipsoidConfig, EllipsoidOutcome, Embedding, FalsifyConfig, GainRange, Gains, Lemma1Config,
    Lemma1Outcome, Objective, ParamBox, Sampling, Scenario, SlipProfile, TuneConfig, TuneObjective,
};

/// The slip bound of the floor.
const M_SIGMA: f64 = 0.3;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let t0 = std::time::Instant::now();
    let floor = ParamBox::paper().with_m_sigma(M_SIGMA)?;
    println!(
        "box: v_ref in [{}, {:.4}], |omega_ref| <= {}, |sigma| <= {}  (delta = M_v M_sigma = {:.4})",
        floor.mu(),
        floor.m_v(),
        floor.m_omega(),
        floor.m_sigma(),
        floor.delta()
    );

    // 1. the paper's gains
    let paper = Gains::PAPER;
    let l1 = Lemma1Config {
        record_time: false,
        ..Lemma1Config::default()
    };
    match certify(&paper, &floor, &l1)? {
        Lemma1Outcome::Certified(c) => {
            let l = c.lemma1_claims().expect("a Lemma 1 certificate");
            println!(
                "paper gains (1, 22, 0.8), Lemma 1: a CQLF, rho = {:.3e}; admissible for d = 1: {} (delta_max = {:.3e})",
                l.rho, l.admissible, l.delta_max
            );
        }
        Lemma1Outcome::NoCertificate(_) => println!("paper gains, Lemma 1: no CQLF exists"),
        other => println!("paper gains, Lemma 1: {other:?}"),
    }
    let ell = EllipsoidConfig {
        record_time: false,
        ..EllipsoidConfig::default()
    };
    let paper_bound = match certify_ellipsoid(&paper, &floor, &ell)? {
        EllipsoidOutcome::Certified(c) => {
            let g = c.guarantee();
            let b = g.norm_bound.expect("an ellipsoid bounds the norm");
            println!(
                "paper gains, invariant ellipsoid ({}): ||e|| <= {b:.4}, |e_i| <= {:.3?}",
                g.validity,
                g.component_bounds.expect("component bounds")
            );
            Some(b)
        }
        other => {
            println!("paper gains, ellipsoid: {other:?}");
            None
        }
    };

    // 2. tune for the smallest certified bound on ||e||
    let cfg = TuneConfig {
        pbox: floor,
        ranges: [
            GainRange {
                lo: 0.25,
                hi: 4.0,
                n: 4,
            },
            GainRange {
                lo: 5.5,
                hi: 88.0,
                n: 5,
            },
            GainRange {
                lo: 0.2,
                hi: 3.2,
                n: 5,
            },
        ],
        objective: TuneObjective::MinBound {
            on: Objective::Norm,
        },
        embedding: Embedding::E0,
        lemma1: l1,
        ellipsoid: ell,
        refine_evals: 36,
        min_step: 0.05,
        top: 3,
    };
    let r = tune(&cfg, &|| {})?;
    let best = r
        .best
        .ok_or("no gain point of the grid has a certificate")?;
    let [k1, k2, k3] = best.gains;
    let bound = best.value.expect("a certified point has a value");
    println!(
        "tuned ({} grid points + {} refinement steps): gains ({k1:.3}, {k2:.2}, {k3:.3}) certify ||e|| <= {bound:.4}{}",
        r.grid.len(),
        r.refinement.len(),
        paper_bound.map_or(String::new(), |p| format!(
            " (paper gains: {p:.4}, {:+.0}%)",
            (bound / p - 1.0) * 100.0
        ))
    );
    let rule = rule17(best.gains, &floor);
    println!(
        "  rule (17) of the paper: k2 = {k2:.2} vs k2_min = {:.2}, k3 = {k3:.3} vs k3_min = {:.3}: {}",
        rule.k2_min,
        rule.k3_min,
        if rule.holds { "holds" } else { "violated" }
    );

    // 3. export, read back, verify exactly
    let cert = r.certificate.ok_or("the best point's certificate")?;
    let path = std::env::temp_dir().join("slipcert-slippery-floor.json");
    std::fs::write(&path, cert.to_json())?;
    let back = Certificate::from_json(&std::fs::read_to_string(&path)?)?;
    let report = verify(&back)?;
    println!(
        "  certificate {}: {} ({} claims checked exactly)",
        path.display(),
        if report.is_valid() {
            "valid"
        } else {
            "INVALID"
        },
        report.checks.len()
    );
    if !report.is_valid() {
        return Err("the exported certificate failed its exact check".into());
    }

    // 4. the nonlinear robot: reference (18) with constant slip sigma = 0.3, both gain sets
    let tuned = Gains::new(k1, k2, k3)?;
    for (name, g) in [("paper", paper), ("tuned", tuned)] {
        let mut sim = Scenario::II.config();
        sim.gains = g;
        sim.slip = SlipProfile::Constant(M_SIGMA);
        let res = simulate(&sim, &Sampling::default())?;
        match (&res.diverged, res.window) {
            (Some(d), _) => println!("  simulation ({name} gains, sigma = 0.3): diverged: {d}"),
            (None, Some(w)) => println!(
                "  simulation ({name} gains, sigma = 0.3): late max ||e|| = {:.4} over [{:.0}, {:.0}] s",
                w.max_norm, w.t0, w.t1
            ),
            (None, None) => println!("  simulation ({name} gains): no window"),
        }
    }
    let fcfg = FalsifyConfig {
        trials: 24,
        t_end: 60.0,
        late_window: 20.0,
        ..FalsifyConfig::default()
    };
    let attack = falsify(&tuned, &back.guarantee(), &fcfg, &|| {})?;
    println!(
        "  falsifier ({} trials of {} s, admissible slip |sigma| <= 0.3): {:?}, largest late ||e|| {:.4} (certified {bound:.4}, LOCAL)",
        fcfg.trials,
        fcfg.t_end,
        attack.verdict,
        attack.found_norm.map_or(f64::NAN, |f| f.value)
    );
    println!(
        "  (the bound is LOCAL: it is about the linearization; a smaller E0 bound need not mean a \
         smaller error of the nonlinear robot, which the simulation and the falsifier measure)"
    );
    println!("total {:.1} s", t0.elapsed().as_secs_f64());
    Ok(())
}
