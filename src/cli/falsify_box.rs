//! `slipcert falsify --box`: the strongest adversaries the tool has against the box itself (no
//! certificate): how large the ultimate error gets, and whether the robot loops or spins away
//! ([`slipcert::analysis::falsify::box_attack`]).
//!
//! Exit 0 when it ran (a measurement, not a claim), 2 for bad input.
//!
//! `--json` prints one object: `box` (`mu`, `m_v`, `m_omega`, `m_sigma`), `gains`, `config`
//! (`trials`, `t_end`, `seed`, `initial_error`, `hold`, `sample_step`, `spin_norm`, `rtol`,
//! `atol`, `time_limit`), `corners`, `resonance_rad_s`, `late_window`, `worst` (`norm` and
//! `components`: `value`, `trial`, `adversary`, `reference`), `by_adversary`, `verdict`
//! (`kind`: `bounded`, `loops` or `spins-away`; `t`, `trial`, `adversary`, `reference` when
//! not bounded), `trials_run`, `skipped`, `witness` (the trial whose trajectory `--out` and
//! `--svg` write). `--out FILE.csv` writes that trajectory: `t,e1,e2,e3,sigma,v_ref,omega_ref`.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use serde_json::{json, Value};

use slipcert::analysis::falsify::{
    box_attack, box_trajectory, BoxAttackConfig, BoxAttackReport, BoxTrialResult, BoxVerdict, Found,
};
use slipcert::model::{Gains, ParamBox};

/// The flags of `falsify --box` (each requires `--box`).
#[derive(Debug, Clone, Args)]
pub struct BoxFlags {
    /// Attack the box given by --mu --mv --momega --msigma (or --vref) instead of a certificate.
    #[arg(long = "box", conflicts_with_all = ["cert", "vary_reference"])]
    pub attack: bool,
    /// With --box: controller gain k1 [default: 1].
    #[arg(long, requires = "attack", allow_negative_numbers = true)]
    pub k1: Option<f64>,
    /// With --box: controller gain k2 [default: 22].
    #[arg(long, requires = "attack", allow_negative_numbers = true)]
    pub k2: Option<f64>,
    /// With --box: controller gain k3 [default: 0.8].
    #[arg(long, requires = "attack", allow_negative_numbers = true)]
    pub k3: Option<f64>,
    /// With --box: lower bound μ of v_ref [default: 0.1].
    #[arg(long, requires = "attack", allow_negative_numbers = true)]
    pub mu: Option<f64>,
    /// With --box: upper bound M_v of v_ref [default: 0.1 + 0.3π, the peak of (18)].
    #[arg(long, requires = "attack", allow_negative_numbers = true)]
    pub mv: Option<f64>,
    /// With --box: bound M_ω of |ω_ref| [default: 0.7].
    #[arg(long, requires = "attack", allow_negative_numbers = true)]
    pub momega: Option<f64>,
    /// With --box: bound M_σ of |σ| [default: 1].
    #[arg(long, requires = "attack", allow_negative_numbers = true)]
    pub msigma: Option<f64>,
    /// With --box: a straight line at this speed, v_ref = V, ω_ref = 0 (instead of --mu, --mv,
    /// --momega).
    #[arg(long, value_name = "V", requires = "attack", allow_negative_numbers = true,
          conflicts_with_all = ["mu", "mv", "momega"])]
    pub vref: Option<f64>,
    /// With --box: write the trajectory that did it (the verdict's trial, else the largest late
    /// |e|'s) as CSV t,e1,e2,e3,sigma,v_ref,omega_ref.
    #[arg(long, value_name = "FILE", requires = "attack")]
    pub out: Option<PathBuf>,
    /// With --box: an SVG plot of |e|(t) and |e3|(t) of that trajectory.
    #[arg(long, value_name = "FILE", requires = "attack")]
    pub svg: Option<PathBuf>,
    /// With --box: stop starting trials after this many seconds (the report counts the skipped).
    #[arg(
        long,
        value_name = "SECONDS",
        requires = "attack",
        allow_negative_numbers = true
    )]
    pub time_limit: Option<f64>,
}

/// Sampling step (s) of the written trajectory.
const OUT_STEP: f64 = 0.02;

fn num(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

fn arr(x: &[f64]) -> Value {
    Value::Array(x.iter().map(|&v| num(v)).collect())
}

fn model(f: &BoxFlags) -> anyhow::Result<(Gains, ParamBox)> {
    use super::args::model_value;
    let k = [
        f.k1.unwrap_or(1.0),
        f.k2.unwrap_or(22.0),
        f.k3.unwrap_or(0.8),
    ];
    let gains = Gains::new(k[0], k[1], k[2])?;
    let m_sigma = f.msigma.unwrap_or(1.0);
    let (mu, mv, mw) = match f.vref {
        Some(v) => (v, v, 0.0),
        None => (
            f.mu.unwrap_or(0.1),
            f.mv.unwrap_or(ParamBox::paper().m_v()),
            f.momega.unwrap_or(0.7),
        ),
    };
    let pbox = ParamBox::new(mu, mv, mw, m_sigma).map_err(|e| match f.vref {
        Some(v) => anyhow::anyhow!("--vref {v}: {e}"),
        None => e.into(),
    })?;
    for (name, x) in [
        ("k1", k[0]),
        ("k2", k[1]),
        ("k3", k[2]),
        ("mu", mu),
        ("m_v", mv),
        ("m_omega", mw),
        ("m_sigma", m_sigma),
    ] {
        model_value(name, x)?;
    }
    Ok((gains, pbox))
}

fn trial_of(rep: &BoxAttackReport, i: usize) -> &BoxTrialResult {
    rep.trials
        .iter()
        .find(|r| r.trial.index == i)
        .expect("a reported trial ran")
}

fn found_json(f: &Found, rep: &BoxAttackReport) -> Value {
    let t = &trial_of(rep, f.trial).trial;
    json!({"value": num(f.value), "trial": f.trial, "adversary": t.adversary.describe(),
           "reference": t.reference.describe()})
}

fn verdict_json(rep: &BoxAttackReport) -> Value {
    match rep.verdict {
        BoxVerdict::Loops { t, trial } | BoxVerdict::SpinsAway { t, trial } => {
            let r = &trial_of(rep, trial).trial;
            json!({"kind": rep.verdict.name(), "t": num(t), "trial": trial,
                   "adversary": r.adversary.describe(), "reference": r.reference.describe()})
        }
        _ => json!({"kind": rep.verdict.name()}),
    }
}

/// The JSON object (keys in the module documentation).
pub fn report_json(gains: &Gains, rep: &BoxAttackReport) -> Value {
    let b = &rep.pbox;
    let c = &rep.config;
    let by_kind: Vec<Value> = rep
        .by_kind
        .iter()
        .map(|k| {
            json!({"adversary": k.kind, "trials": k.trials, "late_max_norm": num(k.late_max_norm),
                   "late_max_abs": arr(&k.late_max_abs)})
        })
        .collect();
    json!({
        "box": {"mu": b.mu(), "m_v": b.m_v(), "m_omega": b.m_omega(), "m_sigma": b.m_sigma()},
        "gains": arr(&[gains.k1(), gains.k2(), gains.k3()]),
        "config": {
            "trials": c.trials, "t_end": num(c.t_end), "seed": c.seed,
            "initial_error": num(c.initial_error), "hold": num(c.hold),
            "sample_step": num(c.sample_step), "spin_norm": num(c.spin_norm),
            "rtol": num(c.options.rtol), "atol": num(c.options.atol),
            "time_limit": c.time_limit.map(num),
        },
        "corners": rep.corners.iter().map(|&(v, w)| arr(&[v, w])).collect::<Vec<_>>(),
        "resonance_rad_s": num(rep.resonance),
        "late_window": arr(&[c.late_window().0, c.late_window().1]),
        "worst": {
            "norm": rep.worst_norm.map(|f| found_json(&f, rep)),
            "components": rep.worst_components.map(|cs| cs.iter().map(|f| found_json(f, rep)).collect::<Vec<_>>()),
        },
        "by_adversary": by_kind,
        "verdict": verdict_json(rep),
        "trials_run": rep.trials.len(),
        "skipped": rep.skipped,
        "witness": rep.witness().map(|w| w.trial.index),
    })
}

fn found_text(f: &Option<Found>, rep: &BoxAttackReport) -> String {
    match f {
        Some(f) => {
            let t = &trial_of(rep, f.trial).trial;
            format!(
                "{:.6} (trial {}: {}; {})",
                f.value,
                f.trial,
                t.adversary.describe(),
                t.reference.describe()
            )
        }
        None => "none (no trial reached the late window)".into(),
    }
}

/// The human summary.
pub fn summary(gains: &Gains, rep: &BoxAttackReport) -> String {
    let mut s = String::new();
    let b = &rep.pbox;
    let c = &rep.config;
    let _ = writeln!(
        s,
        "box attack: v_ref in [{}, {}], |omega_ref| <= {}, |sigma| <= {}; gains {}, {}, {}",
        b.mu(),
        b.m_v(),
        b.m_omega(),
        b.m_sigma(),
        gains.k1(),
        gains.k2(),
        gains.k3()
    );
    let _ = writeln!(
        s,
        "  {} trials of {} s (seed {}, |e(0)| <= {}), late window [{}, {}] s; omega_res(M_v) = {:.4} rad/s{}",
        rep.trials.len(),
        c.t_end,
        c.seed,
        c.initial_error,
        c.late_window().0,
        c.late_window().1,
        rep.resonance,
        if rep.skipped > 0 {
            format!("; {} trials skipped by --time-limit", rep.skipped)
        } else {
            String::new()
        }
    );
    let _ = writeln!(
        s,
        "  worst late |e|  = {}",
        found_text(&rep.worst_norm, rep)
    );
    if let Some(cs) = &rep.worst_components {
        for (i, f) in cs.iter().enumerate() {
            let _ = writeln!(
                s,
                "  worst late |e{}| = {}",
                i + 1,
                found_text(&Some(*f), rep)
            );
        }
    }
    let _ = writeln!(s, "  by adversary (late |e|; |e1|, |e2|, |e3|):");
    for k in &rep.by_kind {
        let _ = writeln!(
            s,
            "    {:<20} {:>4} trials  {:.6}; {:.6}, {:.6}, {:.6}",
            k.kind,
            k.trials,
            k.late_max_norm,
            k.late_max_abs[0],
            k.late_max_abs[1],
            k.late_max_abs[2]
        );
    }
    let verdict = match rep.verdict {
        BoxVerdict::Bounded => {
            "BOUNDED: no trial's heading error passed pi and none spun away".to_string()
        }
        BoxVerdict::Loops { t, trial } => format!(
            "LOOPS: |e3| > pi at t = {t:.3} s in trial {trial} ({}; {})",
            trial_of(rep, trial).trial.adversary.describe(),
            trial_of(rep, trial).trial.reference.describe()
        ),
        BoxVerdict::SpinsAway { t, trial } => format!(
            "SPINS AWAY: |e| > {} (or the integration failed) at t = {t:.3} s in trial {trial} ({}; {})",
            c.spin_norm,
            trial_of(rep, trial).trial.adversary.describe(),
            trial_of(rep, trial).trial.reference.describe()
        ),
        other => format!("{other:?}"),
    };
    let _ = writeln!(s, "  {verdict}");
    s
}

fn write_outputs(
    a: &BoxFlags,
    gains: &Gains,
    cfg: &BoxAttackConfig,
    rep: &BoxAttackReport,
) -> anyhow::Result<()> {
    if a.out.is_none() && a.svg.is_none() {
        return Ok(());
    }
    let Some(w) = rep.witness() else {
        return Ok(());
    };
    let traj = box_trajectory(gains, cfg, w, OUT_STEP)?;
    if let Some(path) = &a.out {
        let mut csv = String::from("t,e1,e2,e3,sigma,v_ref,omega_ref\n");
        for p in &traj {
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{},{}",
                p.t, p.e[0], p.e[1], p.e[2], p.sigma, p.v_ref, p.omega_ref
            );
        }
        super::io::write_atomic(path, csv.as_bytes())
            .with_context(|| format!("--out {}", path.display()))?;
    }
    if let Some(path) = &a.svg {
        let norm: Vec<(f64, f64)> = traj
            .iter()
            .map(|p| {
                (
                    p.t,
                    (p.e[0].powi(2) + p.e[1].powi(2) + p.e[2].powi(2)).sqrt(),
                )
            })
            .collect();
        let e3: Vec<(f64, f64)> = traj.iter().map(|p| (p.t, p.e[2].abs())).collect();
        let title = format!("trial {}: {}", w.trial.index, w.trial.adversary.describe());
        let svg = slipcert::plot::time_series(&title, "error", &[("|e|", &norm), ("|e3|", &e3)])?;
        super::io::write_atomic(path, svg.as_bytes())
            .with_context(|| format!("--svg {}", path.display()))?;
    }
    Ok(())
}

/// The flags `falsify --box` shares with `falsify --cert` (parsed there, handed in here, so
/// that this file does not import the command it serves).
pub struct Shared {
    /// `--trials` (`None`: the box attack's default).
    pub trials: Option<usize>,
    /// `--t-end`.
    pub t_end: f64,
    /// `--seed`.
    pub seed: u64,
    /// `--json`.
    pub json: bool,
    /// `--quiet`.
    pub quiet: bool,
}

/// Runs `slipcert falsify --box`.
pub fn run(f: &BoxFlags, a: &Shared) -> anyhow::Result<ExitCode> {
    let (gains, pbox) = model(f)?;
    let cfg = BoxAttackConfig {
        trials: a.trials.unwrap_or(BoxAttackConfig::default().trials),
        t_end: a.t_end,
        seed: a.seed,
        time_limit: f.time_limit,
        ..BoxAttackConfig::default()
    };
    cfg.validate()?;
    super::args::within("--t-end", a.t_end, super::args::MAX_T_END, "t_end (s)")?;
    let bar = super::progress::bar(a.quiet, cfg.trials, "box attack", "trials");
    let tick = |_: &BoxTrialResult| bar.inc(1);
    let rep = box_attack(&gains, &pbox, &cfg, &tick)?;
    bar.finish_and_clear();
    write_outputs(f, &gains, &cfg, &rep)?;
    if a.json {
        println!("{}", report_json(&gains, &rep));
    } else {
        print!("{}", summary(&gains, &rep));
    }
    Ok(ExitCode::SUCCESS)
}
