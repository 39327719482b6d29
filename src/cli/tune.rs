//! `slipcert tune`: search the gains (k1, k2, k3) for the best certified objective on a box —
//! a log-spaced grid, then a pattern search on the log-gains; the best certificate, a top-N
//! table, where the result stands against the paper's rule (17), JSON and an SVG heatmap.
//! With `--nonlinear` the objective is the largest M_σ with a shell certificate proven on the
//! true dynamics (the walk of `frontier --nonlinear`, per gain point, with a budget).

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context};
use clap::{Args, ValueEnum};

use super::certify::{ModelArgs, ObjectiveArg};
use super::frontier::LiftArg;
use super::io::write_atomic;
use slipcert::analysis::tune::{
    evaluate_value, rule17, tune, Evaluation, GainRange, Rule17, TuneConfig, TuneError,
    TuneObjective, TuneResult,
};
use slipcert::certificate::ellipsoid::EllipsoidConfig;
use slipcert::certificate::format::Objective;
use slipcert::plot::map::{render_map, Cells, MapChart, Marker};
use slipcert::SearchError;

/// `--objective`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TuneObjectiveArg {
    /// Smallest certified ellipsoid bound (--objective-on: norm or a component).
    MinBound,
    /// Largest M_σ with an ellipsoid certificate (bisection up to --max).
    MaxMsigma,
    /// Largest Lemma 1 δ_max = ρβd (admissible M_v·M_σ).
    MaxAdmissible,
    /// Largest ellipsoid decay rate α.
    MaxDecay,
}

/// Arguments of `slipcert tune`.
#[derive(Debug, Clone, Args)]
pub struct TuneArgs {
    /// The box, the domain, β and the baseline gains (--k1 --k2 --k3, compared with the result).
    #[command(flatten)]
    pub model: ModelArgs,
    /// What to optimize [default: min-bound; with --nonlinear: max-msigma, the only one].
    #[arg(long, value_enum)]
    pub objective: Option<TuneObjectiveArg>,
    /// What min-bound bounds: the norm or one component.
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Norm)]
    pub objective_on: ObjectiveArg,
    /// Range LO,HI of k1 (log-spaced grid; one number fixes the gain).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_gain_range, default_value = "0.25,4")]
    pub k1_range: (f64, f64),
    /// Range LO,HI of k2.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_gain_range, default_value = "5.5,88")]
    pub k2_range: (f64, f64),
    /// Range LO,HI of k3.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_gain_range, default_value = "0.2,3.2")]
    pub k3_range: (f64, f64),
    /// Grid points per gain N1,N2,N3 (or one N for all).
    #[arg(long, value_delimiter = ',', default_value = "5")]
    pub grid: Vec<usize>,
    /// Evaluation budget of the local refinement (0: grid only).
    #[arg(long, default_value_t = 60)]
    pub refine: usize,
    /// The refinement stops below this step in ln k.
    #[arg(long, default_value_t = 0.02, allow_negative_numbers = true)]
    pub min_step: f64,
    /// max-msigma: upper end of the bisection (with --nonlinear: of the walk, which also
    /// places the E1 seed at max, max/2, …).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub max: f64,
    /// Shell certificates V = z(e)ᵀPz(e) proven on the true dynamics (replaces --embedding
    /// and --tol; objective max-msigma): per gain point the continuation in M_σ of
    /// `frontier --nonlinear` from the E1 seed, quadratic basis unless --lift.
    #[arg(long)]
    pub nonlinear: bool,
    /// With --nonlinear: the richer basis the stalled quadratic is lifted into (default
    /// none: quadratic only, tens of seconds a point; quartic takes minutes a point).
    #[arg(long, value_enum, default_value_t = LiftArg::None, requires = "nonlinear")]
    pub lift: LiftArg,
    /// With --nonlinear: budget of SDP solves of each gain point's walk (each solve is
    /// followed by a proof).
    #[arg(long, default_value_t = BUDGET, value_name = "N", requires = "nonlinear")]
    pub budget: usize,
    /// A straight line at this speed: the box v_ref = V, ω_ref = 0 (instead of --mu, --mv,
    /// --momega).
    #[arg(long, value_name = "V", allow_negative_numbers = true, conflicts_with_all = ["mu", "mv", "momega"])]
    pub vref: Option<f64>,
    /// max-msigma: relative tolerance of the bisection.
    #[arg(long, default_value_t = 1e-3, allow_negative_numbers = true)]
    pub tol: f64,
    /// Rows of the top table.
    #[arg(long, default_value_t = 10)]
    pub top: usize,
    /// Write the best certificate (JSON) to this file.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Write a heatmap of the objective over the k2 × k3 grid slice at the best grid k1.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// Print one JSON object: best {gains, objective, certificate}, baseline {gains,
    /// objective}, top, rule17.
    #[arg(long)]
    pub json: bool,
    /// Attack the best certificate with this many adversarial-slip trials (the falsifier,
    /// as `slipcert falsify`) and print the certified vs the found late bound (0: off).
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub falsify: usize,
    /// Length (s) of each falsifier trial.
    #[arg(long, default_value_t = 200.0, allow_negative_numbers = true)]
    pub falsify_t_end: f64,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Leave the proof time of a shell certificate out (null) so that the same input gives a
    /// byte-identical --out file (the other kinds record no time here).
    #[arg(long)]
    pub reproducible: bool,
}

/// Default `--budget` of `tune --nonlinear`: SDP solves per gain point.
pub const BUDGET: usize = 200;

/// The falsifier's attack on the best certificate: `(found, certified, verdict, adversary)` of
/// the late ‖e‖.
struct Attack {
    trials: usize,
    found: Option<f64>,
    adversary: Option<String>,
    certified: Option<f64>,
    verdict: &'static str,
}

fn attack(a: &TuneArgs, cert: &slipcert::certificate::Certificate) -> anyhow::Result<Attack> {
    use slipcert::analysis::falsify::{falsify, FalsifyConfig, Verdict};
    let g = &cert.gains;
    let gains = slipcert::model::Gains::new(g.k1, g.k2, g.k3)?;
    let guarantee = cert
        .try_guarantee()
        .ok_or_else(|| anyhow::anyhow!("the best certificate guarantees nothing to falsify"))?;
    let cfg = FalsifyConfig {
        trials: a.falsify,
        t_end: a.falsify_t_end,
        ..FalsifyConfig::default()
    };
    let bar = super::progress::bar(a.quiet, a.falsify, "falsify", "trials");
    let tick = || bar.inc(1);
    let rep = falsify(&gains, &guarantee, &cfg, &tick)?;
    bar.finish_and_clear();
    Ok(Attack {
        trials: a.falsify,
        found: rep.found_norm.map(|f| f.value),
        adversary: rep
            .found_norm
            .map(|f| rep.trials[f.trial].trial.adversary.describe()),
        certified: guarantee.norm_bound,
        verdict: match rep.verdict {
            Verdict::Held => "held",
            Verdict::LocalExcursions => {
                "local excursions (allowed: E0 speaks of the linearization)"
            }
            Verdict::Broken => "BROKEN",
            _ => "unknown",
        },
    })
}

/// `LO,HI` (`LO ≤ HI`) or one number `X` (the gain fixed at `X`).
fn parse_gain_range(s: &str) -> Result<(f64, f64), String> {
    let num = |t: &str| -> Result<f64, String> {
        t.trim()
            .parse::<f64>()
            .map_err(|_| format!("'{}' is not a number", t.trim()))
    };
    let parts: Vec<&str> = s.split(',').collect();
    let (lo, hi) = match parts.as_slice() {
        [x] => (num(x)?, num(x)?),
        [a, b] => (num(a)?, num(b)?),
        _ => return Err(format!("{s:?} is not LO,HI or one number")),
    };
    if hi < lo {
        return Err(format!("{lo},{hi} violates the rule lo <= hi"));
    }
    Ok((lo, hi))
}

fn objective_of(a: ObjectiveArg) -> Objective {
    match a {
        ObjectiveArg::Norm => Objective::Norm,
        ObjectiveArg::E1 => Objective::E1,
        ObjectiveArg::E2 => Objective::E2,
        ObjectiveArg::E3 => Objective::E3,
    }
}

/// The configuration from the command line.
pub fn config(a: &TuneArgs) -> anyhow::Result<TuneConfig> {
    let pbox = box_of(a)?;
    let n: [usize; 3] = match a.grid.as_slice() {
        [n] => [*n; 3],
        [a, b, c] => [*a, *b, *c],
        other => bail!(
            "--grid {:?} violates the rule: one N or three N1,N2,N3",
            other
        ),
    };
    let mut ranges = [GainRange {
        lo: 1.0,
        hi: 1.0,
        n: 1,
    }; 3];
    for (i, r) in [a.k1_range, a.k2_range, a.k3_range].iter().enumerate() {
        let name = ["k1", "k2", "k3"][i];
        for v in [r.0, r.1] {
            super::args::model_value(&format!("--{name}-range"), v)?;
            if v <= 0.0 {
                bail!("--{name}-range {v} violates the rule: gains > 0");
            }
        }
        if r.1 < r.0 {
            bail!("--{name}-range {},{} violates the rule lo <= hi", r.0, r.1);
        }
        let ni = if r.0 == r.1 { 1 } else { n[i] };
        if ni < 2 && r.0 != r.1 {
            bail!(
                "--grid {} for {name} violates the rule: at least 2 points when lo < hi",
                ni
            );
        }
        ranges[i] = GainRange {
            lo: r.0,
            hi: r.1,
            n: ni,
        };
    }
    let objective = match (a.nonlinear, a.objective) {
        (true, None | Some(TuneObjectiveArg::MaxMsigma)) => {
            // the search's own rules (budget >= 1, target > 0) are its plan's: see below
            TuneObjective::MaxMSigmaShell {
                hi: a.max,
                lift_to: a.lift.basis(),
                max_solves: a.budget,
            }
        }
        (true, Some(o)) => bail!(
            "--objective {} violates the rule: --nonlinear tunes max-msigma only",
            o.to_possible_value()
                .map_or("?".into(), |v| v.get_name().to_string())
        ),
        (false, o) => objective_arg(a, o.unwrap_or(TuneObjectiveArg::MinBound)),
    };
    if a.top == 0 {
        bail!("--top 0 violates the rule top >= 1");
    }
    let cfg = TuneConfig {
        pbox,
        ranges,
        objective,
        embedding: a.model.embedding.embedding(),
        lemma1: slipcert::certificate::Lemma1Config {
            record_time: false,
            ..a.model.config()?
        },
        ellipsoid: EllipsoidConfig {
            record_time: false,
            factorization: a.model.factorization.factorization(),
            ..EllipsoidConfig::default()
        },
        refine_evals: a.refine,
        min_step: a.min_step,
        top: a.top,
    };
    cfg.validate().map_err(|e| match e {
        // the shell search's rules, named by the flags that set them
        TuneError::Shell(SearchError::Option { name, value, rule }) => {
            let flag = match name {
                "budget" => "--budget",
                "target" => "--max",
                other => other,
            };
            anyhow::anyhow!("{flag} {value} violates the rule {rule}")
        }
        e => e.into(),
    })?;
    if a.nonlinear {
        super::args::model_value("--max", a.max)?;
    }
    Ok(cfg)
}

/// The box: the model flags', or the straight line of `--vref` (its M_σ from --msigma).
fn box_of(a: &TuneArgs) -> anyhow::Result<slipcert::model::ParamBox> {
    let (_, pbox) = a.model.model()?;
    Ok(match a.vref {
        Some(v) => {
            super::args::model_value("--vref", v)?;
            slipcert::model::ParamBox::new(v, v, 0.0, pbox.m_sigma())
                .map_err(|e| anyhow::anyhow!("--vref {v}: {e}"))?
        }
        None => pbox,
    })
}

/// The objective of `--objective` without --nonlinear.
fn objective_arg(a: &TuneArgs, o: TuneObjectiveArg) -> TuneObjective {
    match o {
        TuneObjectiveArg::MinBound => TuneObjective::MinBound {
            on: objective_of(a.objective_on),
        },
        TuneObjectiveArg::MaxMsigma => TuneObjective::MaxMSigma {
            hi: a.max,
            rel_tol: a.tol,
        },
        TuneObjectiveArg::MaxAdmissible => TuneObjective::MaxAdmissible,
        TuneObjectiveArg::MaxDecay => TuneObjective::MaxDecay,
    }
}

/// What the objective is read off, in words (`E0`, `E1`, or the shell walk's settings).
fn kind_name(cfg: &TuneConfig) -> String {
    match cfg.objective {
        TuneObjective::MaxMSigmaShell {
            lift_to,
            max_solves,
            ..
        } => format!(
            "the true dynamics (shell certificates, quadratic basis{}, {} SDP solves per point)",
            lift_to
                .map(|b| format!(" lifted into {}", b.name()))
                .unwrap_or_default(),
            max_solves
        ),
        _ => cfg.embedding.name().to_string(),
    }
}

/// Rule (17) for an evaluation: on the box, or — for the shell walk, whose box's M_σ is
/// replaced — on the box at the M_σ the point reached.
fn rule_at(cfg: &TuneConfig, e: &Evaluation) -> Rule17 {
    let at = match (cfg.objective, e.value) {
        (TuneObjective::MaxMSigmaShell { .. }, Some(m)) => cfg.pbox.with_m_sigma(m).ok(),
        _ => None,
    };
    rule17(e.gains, at.as_ref().unwrap_or(&cfg.pbox))
}

fn fmt_value(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.6}"))
        .unwrap_or_else(|| "none".into())
}

/// `1.234x`, or what an infinite ratio means (the bound is 0, e.g. for `M_ω = 0`).
fn ratio(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.3}x")
    } else {
        "the bound is 0".into()
    }
}

fn rule17_line(r: &Rule17, gains: [f64; 3]) -> String {
    format!(
        "rule (17): k2 = {:.4} vs k2 > {:.4} ({}), k3 = {:.4} vs k3 > {:.4} ({}): {}",
        gains[1],
        r.k2_min,
        ratio(r.k2_ratio),
        gains[2],
        r.k3_min,
        ratio(r.k3_ratio),
        if r.holds { "holds" } else { "does NOT hold" }
    )
}

fn text(cfg: &TuneConfig, r: &TuneResult, base: &Evaluation) -> String {
    let mut s = String::new();
    let b = &cfg.pbox;
    let _ = writeln!(
        s,
        "tune {} on {} (box mu = {}, M_v = {}, M_omega = {}, M_sigma {}): {} grid points, {} refinement evaluations{}",
        r.objective.name(),
        kind_name(cfg),
        b.mu(),
        b.m_v(),
        b.m_omega(),
        match cfg.objective {
            TuneObjective::MaxMSigmaShell { hi, .. } => format!("walked up to {hi}"),
            _ => format!("= {}", b.m_sigma()),
        },
        r.grid.len(),
        r.refinement.len(),
        if r.inconclusive > 0 {
            format!(", {} grid points inconclusive (solver failure)", r.inconclusive)
        } else {
            String::new()
        }
    );
    match &r.best {
        Some(best) => {
            let _ = writeln!(
                s,
                "best gains k1 = {:.6}, k2 = {:.6}, k3 = {:.6}: {} = {}",
                best.gains[0],
                best.gains[1],
                best.gains[2],
                r.objective.name(),
                fmt_value(best.value)
            );
            let _ = writeln!(s, "  {}", rule17_line(&rule_at(cfg, best), best.gains));
            for (i, rg) in cfg.ranges.iter().enumerate() {
                let g = best.gains[i];
                if rg.n > 1 && (g <= rg.lo || g >= rg.hi) {
                    let _ = writeln!(
                        s,
                        "  note: k{} = {g} is at the {} end of its range: a better value may lie beyond",
                        i + 1,
                        if g <= rg.lo { "lower" } else { "upper" }
                    );
                }
            }
            if let (
                TuneObjective::MaxMSigma { hi, .. } | TuneObjective::MaxMSigmaShell { hi, .. },
                Some(v),
            ) = (r.objective, best.value)
            {
                if v >= hi * (1.0 - 1e-9) {
                    let _ = writeln!(
                        s,
                        "  note: M_sigma reached --max {hi}: the largest certified may lie beyond"
                    );
                }
            }
        }
        None => {
            let _ = writeln!(s, "no gain point of the search is certified");
        }
    }
    let _ = writeln!(
        s,
        "baseline gains k1 = {}, k2 = {}, k3 = {}: {} = {}",
        base.gains[0],
        base.gains[1],
        base.gains[2],
        r.objective.name(),
        fmt_value(base.value)
    );
    let _ = writeln!(s, "  {}", rule17_line(&rule_at(cfg, base), base.gains));
    let _ = writeln!(s, "top {}:", r.top.len());
    let _ = writeln!(
        s,
        "  {:>10} {:>10} {:>10} {:>12}",
        "k1", "k2", "k3", "objective"
    );
    for e in &r.top {
        let _ = writeln!(
            s,
            "  {:>10.5} {:>10.5} {:>10.5} {:>12}",
            e.gains[0],
            e.gains[1],
            e.gains[2],
            fmt_value(e.value)
        );
    }
    s
}

/// A heatmap of the grid values over k2 × k3 at the k1 of the best grid point (8 classes,
/// log-spaced between the smallest and largest certified value, blank where none).
pub fn svg(cfg: &TuneConfig, r: &TuneResult) -> anyhow::Result<String> {
    let [ra, rb, rc] = cfg.ranges;
    let best_i = r
        .grid
        .iter()
        .position(|e| {
            e.value.is_some()
                && r.grid
                    .iter()
                    .all(|f| !slipcert::analysis::tune::better(&cfg.objective, f.value, e.value))
        })
        .map(|p| p / (rb.n * rc.n))
        .unwrap_or(0);
    let slice: Vec<&Evaluation> = (0..rb.n * rc.n)
        .map(|q| &r.grid[best_i * rb.n * rc.n + q])
        .collect();
    // classes on a log scale of the value (certified values are positive): a few bad gains
    // with huge bounds would otherwise put every other cell in the first class
    let vals: Vec<f64> = slice
        .iter()
        .filter_map(|e| e.value)
        .filter(|v| *v > 0.0)
        .map(f64::ln)
        .collect();
    let (lo, hi) = vals
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    const N: usize = 8;
    let class: Vec<usize> = slice
        .iter()
        .map(|e| match e.value {
            Some(v) if v > 0.0 && hi > lo => {
                (((v.ln() - lo) / (hi - lo) * N as f64) as usize).min(N - 1)
            }
            Some(v) if v > 0.0 => 0,
            _ => N,
        })
        .collect();
    let labels: Vec<String> = (0..N)
        .map(|c| {
            let a = (lo + (hi - lo) * c as f64 / N as f64).exp();
            let b = (lo + (hi - lo) * (c + 1) as f64 / N as f64).exp();
            format!("{a:.4} to {b:.4}")
        })
        .collect();
    let ramp = |c: usize| {
        let t = c as f64 / (N - 1) as f64;
        (
            (30.0 + 220.0 * t) as u8,
            (80.0 + 120.0 * (1.0 - (2.0 * t - 1.0).abs())) as u8,
            (230.0 - 200.0 * t) as u8,
        )
    };
    let classes: Vec<(&str, (u8, u8, u8))> = labels
        .iter()
        .enumerate()
        .map(|(c, l)| (l.as_str(), ramp(c)))
        .collect();
    let xs: Vec<f64> = (0..rb.n).map(|j| rb.value(j)).collect();
    let ys: Vec<f64> = (0..rc.n).map(|k| rc.value(k)).collect();
    let title = format!(
        "tune {} on {}: objective over k2 x k3 at k1 = {:.4} (blank: none certified)",
        r.objective.name(),
        if cfg.objective.shell() {
            "shell"
        } else {
            cfg.embedding.name()
        },
        ra.value(best_i)
    );
    let mut markers = Vec::new();
    if let Some(b) = &r.best {
        markers.push(Marker {
            x: b.gains[1],
            y: b.gains[2],
            label: "best",
        });
    }
    let chart = MapChart {
        title: &title,
        x_label: "k2",
        y_label: "k3",
        cells: Some(Cells {
            xs: &xs,
            ys: &ys,
            class: &class,
            classes: &classes,
        }),
        series: Vec::new(),
        markers,
    };
    Ok(render_map(&chart)?)
}

/// Runs `tune`: exit 0 when a certified point was found, 1 when none of the search is.
pub fn run(a: &TuneArgs) -> anyhow::Result<ExitCode> {
    let (base_gains, _) = a.model.model()?;
    let cfg = config(a)?;
    let bar = super::progress::bar(
        a.quiet,
        cfg.grid_points() + cfg.refine_evals,
        "tune",
        "evaluations",
    );
    let tick = || bar.inc(1);
    let mut r = tune(&cfg, &tick)?;
    if a.reproducible {
        if let Some(c) = &mut r.certificate {
            if let slipcert::certificate::format::Claims::Shell(s) = &mut c.claims {
                s.proof.time_s = None;
            }
        }
    }
    bar.finish_and_clear();
    let base_g = [base_gains.k1(), base_gains.k2(), base_gains.k3()];
    // the baseline's value (no certificate needed); a point the search evaluated already is
    // not walked again (the evaluation is deterministic)
    let base = match r
        .grid
        .iter()
        .chain(&r.refinement)
        .find(|e| e.gains == base_g)
    {
        Some(e) => *e,
        None => evaluate_value(base_g, &cfg)?,
    };
    if let (Some(p), Some(c)) = (&a.out, &r.certificate) {
        write_atomic(p, c.to_json().as_bytes())?;
    }
    if let Some(p) = &a.svg {
        let doc = svg(&cfg, &r).context("tune heatmap SVG")?;
        write_atomic(p, doc.as_bytes())?;
    }
    let attacked = match (&r.certificate, a.falsify) {
        (Some(c), n) if n > 0 => Some(attack(a, c)?),
        _ => None,
    };
    if a.json {
        let cert = match &r.certificate {
            Some(c) => serde_json::from_str::<serde_json::Value>(&c.to_json())?,
            None => serde_json::Value::Null,
        };
        let v = serde_json::json!({
            "objective": r.objective,
            "embedding": cfg.embedding.name(),
            "method": if cfg.objective.shell() { "shell" } else { "embedding" },
            "validity": if cfg.objective.shell() { "nonlinear".to_string() } else { cfg.embedding.validity().to_string() },
            "best": r.best.map(|b| serde_json::json!({
                "gains": b.gains,
                "objective": b.value,
                "certificate": cert,
                "rule17": rule_at(&cfg, &b),
            })),
            "baseline": {
                "gains": base.gains,
                "objective": base.value,
                "rule17": rule_at(&cfg, &base),
            },
            "top": r.top,
            "grid_points": r.grid.len(),
            "refinement_evaluations": r.refinement.len(),
            "inconclusive": r.inconclusive,
            "falsify": attacked.as_ref().map(|t| serde_json::json!({
                "trials": t.trials,
                "found_norm": t.found,
                "adversary": t.adversary,
                "certified_norm": t.certified,
                "verdict": t.verdict,
            })),
        });
        println!("{v}");
    } else {
        print!("{}", text(&cfg, &r, &base));
        if let (Some(p), Some(_)) = (&a.out, &r.certificate) {
            println!("best certificate written to {}", p.display());
        }
        if r.best.is_some() && r.certificate.is_none() {
            println!(
                "the best point's certificate could not be exported (its bounds were not proven within the budget): none written"
            );
        }
        if let Some(t) = &attacked {
            println!(
                "falsifier on the best gains ({} trials of {} s): found late |e| = {} ({}), certified |e| <= {}: {}",
                t.trials,
                a.falsify_t_end,
                fmt_value(t.found),
                t.adversary.as_deref().unwrap_or("-"),
                fmt_value(t.certified),
                t.verdict
            );
        }
    }
    Ok(if r.best.is_some() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rule_17_on_a_straight_line_says_the_bound_is_0_not_infx() {
        let r = Rule17 {
            k2_min: 0.0,
            k3_min: 0.0,
            k2_ratio: f64::INFINITY,
            k3_ratio: f64::INFINITY,
            holds: true,
        };
        let line = rule17_line(&r, [1.0, 22.0, 0.8]);
        assert!(!line.contains("inf"), "{line}");
        assert!(line.contains("k2 > 0.0000 (the bound is 0)"), "{line}");
        let r = Rule17 {
            k2_ratio: 2.5,
            k2_min: 8.8,
            ..r
        };
        assert!(rule17_line(&r, [1.0, 22.0, 0.8]).contains("(2.500x)"));
    }
}
