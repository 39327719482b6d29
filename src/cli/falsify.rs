//! `slipcert falsify --cert FILE`: adversarial simulations that try to break a certificate
//! (`--box`, the attack on a box without a certificate, is [`super::falsify_box`]).
//!
//! Exit 0 when no trajectory left a binding certified bound (excursions from the bounds of a
//! `local` certificate are reported but allowed), 1 when a trajectory left a bound of a
//! `nonlinear` certificate (which trial, when, by how much), 2 for bad input.
//!
//! `--json` prints one object: `file`, `note`, `config` (trials, t_end, late_window, seed,
//! vary_reference, dt_hold, check_step, rtol, atol, rel_tol, state_tol, everywhere_scale),
//! `pass`, and `certificates`, one per certificate in file order, each with `method`,
//! `validity`, `embedding`, `binding`, `box`, `certified` (`norm_bound`, `component_bounds`,
//! `alpha`, `basin`), `resonance_rad_s`, `late_window`, `found` (`norm` and `components`:
//! `value`, `trial`, `adversary`), `ratios` (`norm`, `components`: certified / found),
//! `by_adversary`, `excursions` (worst per claim: `claim`, `trial`, `adversary`, `reference`,
//! `e0`, `t`, `value`, `bound`, `excess`, `ratio`, `e`, `allowed`), `stopped`, `verdict`
//! (`held`, `local-excursions`, `broken`) and `pass`. Numbers that are not finite are `null`.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::{json, Value};

use slipcert::analysis::falsify::{
    falsify, Claim, Excursion, FalsifyConfig, FalsifyReport, Found, ReferencePlan, Verdict,
};
use slipcert::certificate::{Basin, Certificate, Guarantee};
use slipcert::model::Gains;

/// Arguments of `slipcert falsify`.
#[derive(Debug, Clone, Args)]
pub struct FalsifyArgs {
    /// The certificate file (one certificate or a set; every certificate is falsified). Its
    /// numbers are trusted: run `slipcert verify` for the exact check.
    #[arg(long, value_name = "FILE", required_unless_present = "attack")]
    pub cert: Option<PathBuf>,
    /// Number of trajectories (per certificate) [default: 200 with --cert, 60 with --box].
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = super::args::parse_trials)]
    pub trials: Option<usize>,
    /// Length of each simulation (s).
    #[arg(
        long,
        default_value_t = 200.0,
        value_name = "T",
        allow_hyphen_values = true
    )]
    pub t_end: f64,
    /// Seed of the random choices (initial errors, random slip and references).
    #[arg(long, default_value_t = 0, value_name = "S", allow_negative_numbers = true, value_parser = super::args::parse_seed)]
    pub seed: u64,
    /// Piecewise-constant random references (v_ref, omega_ref) in the box instead of constant ones.
    #[arg(long)]
    pub vary_reference: bool,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// `--box` and its flags.
    #[command(flatten)]
    pub box_flags: super::falsify_box::BoxFlags,
}

fn num(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

fn arr(x: &[f64]) -> Value {
    Value::Array(x.iter().map(|&v| num(v)).collect())
}

fn claim_name(c: &Claim) -> String {
    match c {
        Claim::Attraction => "attraction".into(),
        Claim::NormBound => "norm".into(),
        Claim::ComponentBound(i) => format!("e{}", i + 1),
        Claim::Region => "region".into(),
    }
}

fn verdict_name(v: Verdict) -> &'static str {
    match v {
        Verdict::Held => "held",
        Verdict::LocalExcursions => "local-excursions",
        Verdict::Broken => "broken",
        _ => "unknown",
    }
}

fn basin_json(b: &Basin) -> Value {
    match b {
        Basin::Everywhere => json!({"kind": "everywhere"}),
        Basin::Ball(r) => json!({"kind": "ball", "radius": num(*r)}),
        Basin::Level(g) => json!({"kind": "level", "gamma": num(*g)}),
        Basin::Shell { gamma_b, region } => {
            json!({"kind": "shell", "gamma": num(*gamma_b), "region": arr(region)})
        }
    }
}

fn basin_text(b: &Basin, cfg: &FalsifyConfig) -> String {
    match b {
        Basin::Everywhere => format!(
            "every e(0) (linearization); sampled in {{V <= {}}}",
            cfg.everywhere_scale * cfg.everywhere_scale
        ),
        Basin::Ball(r) => format!("|e(0)| < {r}"),
        Basin::Level(g) => format!("e(0)'P e(0) <= {g}"),
        Basin::Shell { gamma_b, region } => format!(
            "V(e(0)) <= {gamma_b} and |e_i(0)| <= [{}, {}, {}]",
            region[0], region[1], region[2]
        ),
    }
}

/// Gains and guarantee of one certificate (bad gains are bad input).
fn prepare(cert: &Certificate) -> anyhow::Result<(Gains, Guarantee)> {
    let g = &cert.gains;
    let guarantee = cert.try_guarantee().ok_or_else(|| {
        anyhow::anyhow!("a proof that no certificate exists guarantees nothing to falsify")
    })?;
    Ok((Gains::new(g.k1, g.k2, g.k3)?, guarantee))
}

fn found_json(f: &Found, rep: &FalsifyReport) -> Value {
    let t = &rep.trials[f.trial].trial;
    json!({"value": num(f.value), "trial": f.trial, "adversary": t.adversary.describe()})
}

fn excursion_json(trial: usize, x: &Excursion, rep: &FalsifyReport) -> Value {
    let t = &rep.trials[trial].trial;
    json!({
        "claim": claim_name(&x.claim),
        "description": x.claim.describe(),
        "trial": trial,
        "adversary": t.adversary.describe(),
        "reference": t.reference.describe(),
        "e0": arr(&t.e0),
        "t": num(x.t),
        "value": num(x.value),
        "bound": num(x.bound),
        "excess": num(x.value - x.bound),
        "ratio": num(x.ratio()),
        "e": arr(&x.e),
        "allowed": !rep.binding,
    })
}

/// The JSON object of one certificate's falsification (keys in the module documentation).
pub fn report_json(cert: &Certificate, g: &Guarantee, rep: &FalsifyReport) -> Value {
    let by_kind: Vec<Value> = rep
        .by_kind
        .iter()
        .map(|k| {
            json!({"adversary": k.kind, "trials": k.trials, "late_max_norm": num(k.late_max_norm),
                   "late_max_abs": arr(&k.late_max_abs)})
        })
        .collect();
    let excursions: Vec<Value> = rep
        .worst_excursions
        .iter()
        .map(|(i, x)| excursion_json(*i, x, rep))
        .collect();
    let stopped: Vec<Value> = rep
        .stopped
        .iter()
        .map(|&i| {
            let r = &rep.trials[i];
            json!({"trial": i, "adversary": r.trial.adversary.describe(),
                   "t": num(r.t_reached), "reason": r.stopped})
        })
        .collect();
    let b = &g.param_box;
    json!({
        "method": g.method,
        "validity": g.validity,
        "embedding": cert.embedding,
        "binding": rep.binding,
        "box": {"mu": b.mu, "m_v": b.m_v, "m_omega": b.m_omega, "m_sigma": b.m_sigma},
        "certified": {
            "norm_bound": g.norm_bound.map(num),
            "component_bounds": g.component_bounds.map(|c| arr(&c)),
            "alpha": g.alpha.map(num),
            "basin": basin_json(&g.basin),
        },
        "resonance_rad_s": num(rep.resonance),
        "late_window": arr(&[rep.late_window.0, rep.late_window.1]),
        "found": {
            "norm": rep.found_norm.map(|f| found_json(&f, rep)),
            "components": rep.found_components.map(|c| c.iter().map(|f| found_json(f, rep)).collect::<Vec<_>>()),
        },
        "ratios": {
            "norm": rep.norm_ratio.map(num),
            "components": rep.component_ratios.map(|c| arr(&c)),
        },
        "by_adversary": by_kind,
        "excursions": excursions,
        "stopped": stopped,
        "verdict": verdict_name(rep.verdict),
        "pass": rep.verdict != Verdict::Broken,
    })
}

fn config_json(cfg: &FalsifyConfig) -> Value {
    json!({
        "trials": cfg.trials,
        "t_end": num(cfg.t_end),
        "late_window": num(cfg.late_window),
        "seed": cfg.seed,
        "vary_reference": cfg.vary_reference,
        "dt_hold": num(cfg.dt_hold),
        "check_step": num(cfg.check_step),
        "rtol": num(cfg.options.rtol),
        "atol": num(cfg.options.atol),
        "rel_tol": num(cfg.rel_tol),
        "state_tol": num(cfg.state_tol),
        "everywhere_scale": num(cfg.everywhere_scale),
    })
}

fn fmt_found(f: &Option<Found>, rep: &FalsifyReport) -> String {
    match f {
        Some(f) => format!(
            "{:.6} (trial {}: {})",
            f.value,
            f.trial,
            rep.trials[f.trial].trial.adversary.describe()
        ),
        None => "none (no trial reached the late window)".into(),
    }
}

/// The human summary of one certificate's falsification.
pub fn summary(
    index: usize,
    count: usize,
    cert: &Certificate,
    g: &Guarantee,
    rep: &FalsifyReport,
) -> String {
    let mut s = String::new();
    let cfg = &rep.config;
    let b = &g.param_box;
    let _ = writeln!(
        s,
        "certificate {}/{count}: {} (validity {}, embedding {}), box v_ref in [{}, {}], |omega_ref| <= {}, |sigma| <= {}",
        index + 1,
        g.method,
        g.validity,
        cert.embedding,
        b.mu,
        b.m_v,
        b.m_omega,
        b.m_sigma
    );
    let mut certified = Vec::new();
    if let Some(r) = g.norm_bound {
        certified.push(format!("|e| <= {r:.6}"));
    }
    if let Some(c) = g.component_bounds {
        certified.push(format!("|e_i| <= [{:.6}, {:.6}, {:.6}]", c[0], c[1], c[2]));
    }
    if let Some(a) = g.alpha {
        certified.push(format!("alpha = {a:.6}"));
    }
    if certified.is_empty() {
        certified.push("no ultimate bound (not admissible)".into());
    }
    let _ = writeln!(
        s,
        "  certified: {}; basin: {}",
        certified.join(", "),
        basin_text(&g.basin, cfg)
    );
    let reference = if cfg.vary_reference {
        "random piecewise-constant references in the box"
    } else {
        "constant references at box points"
    };
    let _ = writeln!(
        s,
        "  {} trials of {} s, seed {}, {reference}; late window [{}, {}] s; omega_res = {:.4} rad/s",
        cfg.trials, cfg.t_end, cfg.seed, rep.late_window.0, rep.late_window.1, rep.resonance
    );
    let _ = writeln!(
        s,
        "  integration rtol = atol = {:e} (checks every <= {} s, tolerance {:e} relative + {:e} on e)",
        cfg.options.rtol, cfg.check_step, cfg.rel_tol, cfg.state_tol
    );
    let _ = writeln!(
        s,
        "  largest late |e|  = {}",
        fmt_found(&rep.found_norm, rep)
    );
    if let Some(c) = &rep.found_components {
        for (i, f) in c.iter().enumerate() {
            let _ = writeln!(
                s,
                "  largest late |e{}| = {}",
                i + 1,
                fmt_found(&Some(*f), rep)
            );
        }
    }
    let mut ratios = Vec::new();
    if let Some(r) = rep.norm_ratio {
        ratios.push(format!("|e| {r:.4}"));
    }
    if let Some(c) = rep.component_ratios {
        for (i, r) in c.iter().enumerate() {
            ratios.push(format!("e{} {r:.4}", i + 1));
        }
    }
    if !ratios.is_empty() {
        let _ = writeln!(s, "  tightness certified/found: {}", ratios.join(", "));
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
    for (i, x) in &rep.worst_excursions {
        let t = &rep.trials[*i].trial;
        let tag = if rep.binding {
            "BROKEN"
        } else {
            "outside the LOCAL bound (allowed: validity local)"
        };
        let _ = writeln!(
            s,
            "  {tag}: {}: trial {i} ({}, {}, e0 = [{:.4}, {:.4}, {:.4}]) at t = {:.3} s: {:.6e} > {:.6e} by {:.3e} (ratio {:.4})",
            x.claim.describe(),
            t.adversary.describe(),
            reference_short(&t.reference),
            t.e0[0],
            t.e0[1],
            t.e0[2],
            x.t,
            x.value,
            x.bound,
            x.value - x.bound,
            x.ratio()
        );
    }
    for &i in &rep.stopped {
        let r = &rep.trials[i];
        let _ = writeln!(
            s,
            "  stopped: trial {i} ({}): {}",
            r.trial.adversary.describe(),
            r.stopped
                .as_ref()
                .map(ToString::to_string)
                .unwrap_or_default()
        );
    }
    let _ = writeln!(
        s,
        "  {}",
        match rep.verdict {
            Verdict::Held => "PASS: no trajectory left a certified bound".to_string(),
            Verdict::LocalExcursions => format!(
                "PASS: {} claim(s) left and {} trajectories stopped early, allowed for a local certificate",
                rep.worst_excursions.len(),
                rep.stopped.len()
            ),
            Verdict::Broken => format!(
                "FAIL: {} claim(s) of a {} certificate broken, {} trajectories stopped early (a bug somewhere)",
                rep.worst_excursions.len(),
                g.validity,
                rep.stopped.len()
            ),
            other => format!("{other:?}"),
        }
    );
    s
}

fn reference_short(r: &ReferencePlan) -> String {
    r.describe()
}

/// Runs `slipcert falsify`.
pub fn run(a: &FalsifyArgs) -> anyhow::Result<ExitCode> {
    let Some(cert_path) = &a.cert else {
        let shared = super::falsify_box::Shared {
            trials: a.trials,
            t_end: a.t_end,
            seed: a.seed,
            json: a.json,
            quiet: a.quiet,
        };
        return super::falsify_box::run(&a.box_flags, &shared);
    };
    let cfg = FalsifyConfig {
        trials: a.trials.unwrap_or(FalsifyConfig::default().trials),
        t_end: a.t_end,
        seed: a.seed,
        vary_reference: a.vary_reference,
        ..FalsifyConfig::default()
    };
    cfg.validate()?;
    super::args::within("--t-end", a.t_end, super::args::MAX_T_END, "t_end (s)")?;
    let file = super::certify::read_certificates(cert_path)?;
    let count = file.certificates.len();
    let label = |i: usize| {
        if count == 1 {
            cert_path.display().to_string()
        } else {
            format!("{}: certificates[{i}]", cert_path.display())
        }
    };
    // Validate every certificate before the (long) runs.
    let mut prepared = Vec::with_capacity(count);
    for (i, cert) in file.certificates.iter().enumerate() {
        prepared.push(prepare(cert).with_context(|| label(i))?);
    }
    let mut outputs = Vec::with_capacity(count);
    let mut pass = true;
    for (i, (cert, (gains, g))) in file.certificates.iter().zip(&prepared).enumerate() {
        let bar = if a.quiet {
            ProgressBar::hidden()
        } else {
            let bar = ProgressBar::new(cfg.trials as u64);
            if let Ok(style) =
                ProgressStyle::with_template("{prefix} [{wide_bar}] {pos}/{len} eta {eta}")
            {
                bar.set_style(style.progress_chars("=> "));
            }
            bar.set_prefix(format!("{} {}/{count}", g.method, i + 1));
            bar
        };
        let tick = || bar.inc(1);
        let rep = falsify(gains, g, &cfg, &tick).with_context(|| label(i))?;
        bar.finish_and_clear();
        pass &= rep.verdict != Verdict::Broken;
        if a.json {
            outputs.push(report_json(cert, g, &rep));
        } else {
            print!("{}", summary(i, count, cert, g, &rep));
        }
    }
    if a.json {
        let v = json!({
            "file": cert_path.display().to_string(),
            "note": "falsify trusts the file's numbers (it does not run verify)",
            "config": config_json(&cfg),
            "certificates": outputs,
            "pass": pass,
        });
        println!("{v}");
    } else {
        println!(
            "{}: {}",
            cert_path.display(),
            if pass {
                "PASS (no binding certified bound broken)"
            } else {
                "FAIL (a trajectory left a certified bound)"
            }
        );
    }
    Ok(if pass {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
