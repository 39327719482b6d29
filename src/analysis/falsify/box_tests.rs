//! Tests of the box attack ([`super::box_attack`]) on short runs.

use super::box_attack::*;
use super::FalsifyError;
use crate::analysis::equilibrium::straight_line;
use crate::model::{Gains, ParamBox};

fn straight(v: f64, m_sigma: f64) -> ParamBox {
    ParamBox::new(v, v, 0.0, m_sigma).unwrap()
}

fn short(t_end: f64, trials: usize) -> BoxAttackConfig {
    BoxAttackConfig {
        t_end,
        trials,
        ..BoxAttackConfig::default()
    }
}

fn trial(adversary: BoxAdversary, v: f64) -> BoxTrial {
    BoxTrial {
        index: 0,
        adversary,
        reference: BoxReference::Fixed {
            v_ref: v,
            omega_ref: 0.0,
        },
        e0: [0.0; 3],
    }
}

#[test]
fn constant_slip_reaches_the_straight_line_equilibrium() {
    let (v, m) = (0.6, 0.1);
    let eq = straight_line(&Gains::PAPER, v, m).unwrap();
    let cfg = short(40.0, 1);
    let r = run_box_trial(
        &Gains::PAPER,
        &straight(v, m),
        &cfg,
        &trial(BoxAdversary::Constant { sigma: m }, v),
    )
    .unwrap();
    let want = eq.e.norm();
    // the equilibrium is a stable focus: the late error spirals into it (a lower bound of the
    // late maximum, reached to within the decay left at t = 20 s)
    assert!(
        r.late_max_norm >= want * (1.0 - 1e-9) && r.late_max_norm <= want * 1.001,
        "{} vs {want}",
        r.late_max_norm
    );
    assert!(r.escape.is_none() && r.loop_t.is_none());
}

#[test]
fn the_receding_search_finds_at_least_what_constant_slip_finds() {
    let (v, m) = (0.6, 0.1);
    let (gains, pbox, cfg) = (Gains::PAPER, straight(v, m), short(40.0, 1));
    let constant = run_box_trial(
        &gains,
        &pbox,
        &cfg,
        &trial(BoxAdversary::Constant { sigma: m }, v),
    )
    .unwrap();
    let receding = run_box_trial(
        &gains,
        &pbox,
        &cfg,
        &trial(
            BoxAdversary::Receding {
                energy: Energy::Oscillator { v },
                step: 0.19,
                pieces: 3,
            },
            v,
        ),
    )
    .unwrap();
    // resonance pumping: more than three times the equilibrium's error
    assert!(
        receding.late_max_norm > 3.0 * constant.late_max_norm,
        "{} vs {}",
        receding.late_max_norm,
        constant.late_max_norm
    );
    // every piece is ±M_σ
    assert!(receding.pieces.iter().all(|p| p.sigma.abs() == m));
}

#[test]
fn a_run_is_deterministic_for_a_seed_and_its_witness_replays() {
    let (gains, pbox) = (Gains::PAPER, ParamBox::new(0.1, 1.0, 0.7, 0.1).unwrap());
    let cfg = short(12.0, 12);
    let a = box_attack(&gains, &pbox, &cfg, &|_| {}).unwrap();
    let b = box_attack(&gains, &pbox, &cfg, &|_| {}).unwrap();
    assert_eq!(a, b);
    let other = box_attack(&gains, &pbox, &BoxAttackConfig { seed: 1, ..cfg }, &|_| {}).unwrap();
    assert_ne!(a.trials[1].trial.e0, other.trials[1].trial.e0);
    assert_eq!(a.trials.len(), 12);
    assert_eq!(a.corners.len(), 4);
    assert!(a
        .trials
        .iter()
        .any(|r| r.trial.reference == BoxReference::Adversarial));
    // the replayed trajectory of the witness has the trial's late maximum (same samples)
    let w = a.witness().unwrap();
    let traj = box_trajectory(&gains, &cfg, w, cfg.sample_step).unwrap();
    let late = traj
        .iter()
        .filter(|s| s.t >= cfg.late_window().0)
        .map(|s| s.e.iter().map(|x| x * x).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    assert_eq!(late, w.late_max_norm);
    assert_eq!(a.worst_norm.unwrap().value, w.late_max_norm);
    assert_eq!(traj.last().unwrap().t, cfg.t_end);
}

#[test]
fn a_large_slip_breaks_the_straight_line() {
    let rep = box_attack(
        &Gains::PAPER,
        &straight(0.6, 1.0),
        &short(60.0, 10),
        &|_| {},
    )
    .unwrap();
    assert_ne!(rep.verdict, BoxVerdict::Bounded, "{:?}", rep.by_kind);
    let t = rep.verdict.trial().unwrap();
    let r = rep.trials.iter().find(|r| r.trial.index == t).unwrap();
    assert!(r.loop_t.is_some() || r.escape.is_some());
}

#[test]
fn bad_settings_name_the_rule() {
    let bad = |cfg: BoxAttackConfig, name: &str| match cfg.validate() {
        Err(FalsifyError::Config { name: n, .. }) => assert_eq!(n, name),
        other => panic!("{name}: {other:?}"),
    };
    let d = BoxAttackConfig::default();
    bad(BoxAttackConfig { trials: 0, ..d }, "trials");
    bad(BoxAttackConfig { t_end: -1.0, ..d }, "t_end");
    bad(
        BoxAttackConfig {
            spin_norm: 3.0,
            ..d
        },
        "spin_norm",
    );
    bad(
        BoxAttackConfig {
            hold: f64::NAN,
            ..d
        },
        "hold",
    );
    bad(
        BoxAttackConfig {
            time_limit: Some(0.0),
            ..d
        },
        "time_limit",
    );
    assert!(d.validate().is_ok());
}
