//! `slipcert simulate`: one simulation of the robot under lateral slip.
//!
//! Exit 0 when the simulation ran — also when the robot diverged (that is an outcome, reported
//! in the summary and as `diverged` in the JSON); exit 2 for bad input or unwritable output.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context};
use clap::Args;
use serde_json::{json, Value};

use super::io::write_atomic;
use slipcert::model::Gains;
use slipcert::plot;
use slipcert::sim::{
    simulate, ReferenceProfile, Sampling, Scenario, SimConfig, SimResult, SincConvention,
    SlipProfile, TableProfile,
};

/// Arguments of `slipcert simulate`.
#[derive(Debug, Clone, Args)]
pub struct SimulateArgs {
    /// One of the paper's simulations I, II, III, IV, V (Table 1); other flags override parts of it.
    /// Without it: the paper's setup with reference (18) and no slip.
    #[arg(long, value_name = "I|II|III|IV|V")]
    pub scenario: Option<String>,
    /// Reference inputs: `paper` (eq. 18), `const:V,W` (v_ref = V > 0, omega_ref = W), or
    /// `file:PATH` (CSV t,v_ref,omega_ref, piecewise linear).
    #[arg(long, value_name = "SPEC")]
    pub reference: Option<String>,
    /// Slip: `const:S`, `sinc[:normalized|unnormalized]` (the paper's -2.8 e^{-0.03t} sinc(t-35)),
    /// `sin:A,F[,PHASE]` (A sin(2 pi F t + PHASE)), `random:A,DWELL,SEED`.
    #[arg(long, value_name = "SPEC")]
    pub slip: Option<String>,
    /// Gain k1 (default 1).
    #[arg(long, allow_hyphen_values = true)]
    pub k1: Option<f64>,
    /// Gain k2 (default 22).
    #[arg(long, allow_hyphen_values = true)]
    pub k2: Option<f64>,
    /// Gain k3 (default 0.8).
    #[arg(long, allow_hyphen_values = true)]
    pub k3: Option<f64>,
    /// Robot initial posture (default 0.5,-0.75,-pi/6).
    #[arg(long, value_name = "X,Y,THETA", allow_hyphen_values = true)]
    pub x0: Option<String>,
    /// Final time in seconds (default 800).
    #[arg(long, allow_hyphen_values = true)]
    pub t_end: Option<f64>,
    /// Steady-state window (default: the last 30 s).
    #[arg(long, value_name = "T0,T1", allow_hyphen_values = true)]
    pub window: Option<String>,
    /// Relative tolerance (default 1e-12).
    #[arg(long, allow_hyphen_values = true)]
    pub rtol: Option<f64>,
    /// Absolute tolerance (default 1e-12).
    #[arg(long, allow_hyphen_values = true)]
    pub atol: Option<f64>,
    /// Output grid step (s) of the CSV and the plots.
    #[arg(
        long,
        default_value_t = 0.05,
        value_name = "DT",
        allow_hyphen_values = true
    )]
    pub csv_step: f64,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Write samples t, x_ref, y_ref, theta_ref, x, y, theta, e1, e2, e3, v_ref, omega_ref,
    /// sigma, v_x, omega on the output grid.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Write one SVG with four panels: x-y path, theta(t), e(t), e(t) in the window.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// Write the four figures as separate SVG files xy.svg, theta.svg, error.svg, window.svg.
    #[arg(long, value_name = "DIR")]
    pub svg_dir: Option<PathBuf>,
}

fn numbers<const N: usize>(flag: &str, s: &str, what: &str) -> anyhow::Result<[f64; N]> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != N {
        bail!("{flag} {s:?}: expected {what} ({N} comma-separated numbers)");
    }
    let mut out = [0.0; N];
    for (o, p) in out.iter_mut().zip(&parts) {
        *o = p
            .parse::<f64>()
            .map_err(|_| anyhow::anyhow!("{flag} {s:?}: {p:?} is not a number"))?;
    }
    Ok(out)
}

/// Parses `--reference`.
pub fn parse_reference(s: &str) -> anyhow::Result<ReferenceProfile> {
    if s == "paper" {
        return Ok(ReferenceProfile::Paper18);
    }
    if let Some(rest) = s.strip_prefix("const:") {
        let [v, omega] = numbers::<2>("--reference", rest, "const:V,W")?;
        return Ok(ReferenceProfile::Constant { v, omega });
    }
    if let Some(path) = s.strip_prefix("file:") {
        // a reference table of at most 64 MiB (a million knots is about 40 MB)
        let text = super::io::read_text_limited(Path::new(path), 64 << 20)
            .with_context(|| format!("cannot read reference file {path}"))?;
        let tab =
            TableProfile::parse_csv(&text).with_context(|| format!("reference file {path}"))?;
        return Ok(ReferenceProfile::Table(tab));
    }
    bail!("--reference {s:?}: expected paper, const:V,W or file:PATH")
}

/// Parses `--slip`.
pub fn parse_slip(s: &str) -> anyhow::Result<SlipProfile> {
    const EXPECTED: &str =
        "expected const:S, sinc[:normalized|unnormalized], sin:A,F[,PHASE] or random:A,DWELL,SEED";
    match s {
        "sinc" | "sinc:normalized" => {
            return Ok(SlipProfile::paper_sinc(SincConvention::Normalized))
        }
        "sinc:unnormalized" => return Ok(SlipProfile::paper_sinc(SincConvention::Unnormalized)),
        _ => {}
    }
    if let Some(rest) = s.strip_prefix("const:") {
        let [c] = numbers::<1>("--slip", rest, "const:S")?;
        return Ok(SlipProfile::Constant(c));
    }
    if let Some(rest) = s.strip_prefix("sin:") {
        let n = rest.split(',').count();
        let (amplitude, frequency, phase) = if n == 2 {
            let [a, f] = numbers::<2>("--slip", rest, "sin:A,F[,PHASE]")?;
            (a, f, 0.0)
        } else {
            let [a, f, p] = numbers::<3>("--slip", rest, "sin:A,F[,PHASE]")?;
            (a, f, p)
        };
        return Ok(SlipProfile::Sinusoid {
            amplitude,
            frequency,
            phase,
        });
    }
    if let Some(rest) = s.strip_prefix("random:") {
        let parts: Vec<&str> = rest.split(',').map(str::trim).collect();
        if parts.len() != 3 {
            bail!("--slip {s:?}: expected random:A,DWELL,SEED");
        }
        let [amplitude, dwell] =
            numbers::<2>("--slip", &parts[..2].join(","), "random:A,DWELL,SEED")?;
        let seed = parts[2].parse::<u64>().map_err(|_| {
            anyhow::anyhow!(
                "--slip {s:?}: seed {:?} is not an unsigned integer",
                parts[2]
            )
        })?;
        return Ok(SlipProfile::RandomPiecewise {
            seed,
            amplitude,
            dwell,
        });
    }
    bail!("--slip {s:?}: {EXPECTED}")
}

/// Builds and validates the configuration from the flags.
pub fn config_from_args(a: &SimulateArgs) -> anyhow::Result<(Option<Scenario>, SimConfig)> {
    let scenario = a
        .scenario
        .as_deref()
        .map(str::parse::<Scenario>)
        .transpose()?;
    let mut cfg = match scenario {
        Some(s) => s.config(),
        None => {
            let mut c = Scenario::II.config();
            c.slip = SlipProfile::Constant(0.0);
            c
        }
    };
    if let Some(r) = &a.reference {
        cfg.reference = parse_reference(r)?;
    }
    if let Some(s) = &a.slip {
        cfg.slip = parse_slip(s)?;
    }
    if a.k1.is_some() || a.k2.is_some() || a.k3.is_some() {
        let g = cfg.gains;
        cfg.gains = Gains::new(
            a.k1.unwrap_or(g.k1()),
            a.k2.unwrap_or(g.k2()),
            a.k3.unwrap_or(g.k3()),
        )?;
    }
    if let Some(x) = &a.x0 {
        cfg.q0_pos = numbers::<3>("--x0", x, "X,Y,THETA")?;
    }
    if let Some(t) = a.t_end {
        cfg.t_end = t;
        cfg.window = None;
    }
    if let Some(w) = &a.window {
        let [t0, t1] = numbers::<2>("--window", w, "T0,T1")?;
        cfg.window = Some((t0, t1));
    }
    if let Some(r) = a.rtol {
        cfg.options.rtol = r;
    }
    if let Some(r) = a.atol {
        cfg.options.atol = r;
    }
    cfg.validate()?;
    check_sizes(&cfg, a)?;
    Ok((scenario, cfg))
}

/// The sizes that scale time or memory, against their stated limits ([`super::args`]),
/// before any work: simulated time, output samples, slip pieces, sinusoid periods. (The
/// window's dense samples, every 1 ms, are bounded by the simulated time.)
fn check_sizes(cfg: &SimConfig, a: &SimulateArgs) -> anyhow::Result<()> {
    use super::args::{within, MAX_PERIODS, MAX_PIECES, MAX_SAMPLES, MAX_T_END};
    within("t_end", cfg.t_end, MAX_T_END, "t_end (s)")?;
    // (a csv-step ≤ 0 is the simulator's to refuse, with its own rule)
    let sampled = a.csv.is_some() || a.svg.is_some() || a.svg_dir.is_some();
    if sampled && a.csv_step > 0.0 {
        within(
            "t_end / csv-step",
            cfg.t_end / a.csv_step,
            MAX_SAMPLES,
            "the number of output samples",
        )?;
    }
    match cfg.slip {
        SlipProfile::RandomPiecewise { dwell, .. } => {
            if !(dwell.is_finite() && dwell > 0.0) {
                bail!("--slip random dwell {dwell} violates the rule dwell > 0");
            }
            within(
                "t_end / dwell",
                cfg.t_end / dwell,
                MAX_PIECES,
                "the number of random slip pieces",
            )?;
        }
        SlipProfile::Sinusoid { frequency, .. } => within(
            "|frequency| · t_end",
            frequency.abs() * cfg.t_end,
            MAX_PERIODS,
            "the number of slip periods",
        )?,
        _ => {}
    }
    Ok(())
}

fn num(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

fn arr(x: &[f64]) -> Value {
    Value::Array(x.iter().map(|&v| num(v)).collect())
}

/// The JSON object of one run (keys documented in the README).
pub fn result_json(scenario: Option<Scenario>, cfg: &SimConfig, r: &SimResult) -> Value {
    let window = r.window.map_or(Value::Null, |w| {
        json!({ "t0": w.t0, "t1": w.t1, "min": arr(&w.min), "max": arr(&w.max), "samples": w.count })
    });
    json!({
        "scenario": scenario.map(|s| s.name()),
        "reference": cfg.reference.describe(),
        "slip": cfg.slip.describe(),
        "gains": [cfg.gains.k1(), cfg.gains.k2(), cfg.gains.k3()],
        "q0_pos": arr(&cfg.q0_pos),
        "rtol": cfg.options.rtol,
        "atol": cfg.options.atol,
        "t_end": cfg.t_end,
        "t_reached": r.t_reached,
        "final_error": arr(&r.final_error),
        "final_state": arr(&r.final_state),
        "window": window,
        "max_norm_in_window": r.window.map_or(Value::Null, |w| num(w.max_norm)),
        "max_abs_e3": num(r.max_abs_e3),
        "segments": r.segments,
        "steps": r.stats.steps,
        "rejected_steps": r.stats.rejected,
        "rhs_evaluations": r.stats.rhs_evaluations,
        "diverged": r.diverged,
    })
}

fn v3(x: &[f64; 3]) -> String {
    format!("[{:+.4e}, {:+.4e}, {:+.4e}]", x[0], x[1], x[2])
}

/// The human summary of one run.
pub fn summary(scenario: Option<Scenario>, cfg: &SimConfig, r: &SimResult) -> String {
    let mut s = String::new();
    let name = scenario.map_or("custom".to_string(), |s| format!("simulation {s}"));
    let _ = writeln!(
        s,
        "{name}: reference {}, slip {}",
        cfg.reference.describe(),
        cfg.slip.describe()
    );
    let _ = writeln!(
        s,
        "gains k1={} k2={} k3={}, q_pos(0)=({}, {}, {}), t_end={} s, rtol={:e} atol={:e}",
        cfg.gains.k1(),
        cfg.gains.k2(),
        cfg.gains.k3(),
        cfg.q0_pos[0],
        cfg.q0_pos[1],
        cfg.q0_pos[2],
        cfg.t_end,
        cfg.options.rtol,
        cfg.options.atol
    );
    let _ = writeln!(s, "e({}) = {}", r.t_reached, v3(&r.final_error));
    match r.window {
        Some(w) => {
            let _ = writeln!(s, "window [{}, {}] ({} samples):", w.t0, w.t1, w.count);
            let _ = writeln!(s, "  min {}", v3(&w.min));
            let _ = writeln!(s, "  max {}", v3(&w.max));
            let _ = writeln!(s, "  max |e| = {:.4e}", w.max_norm);
        }
        None => {
            let _ = writeln!(s, "window: not reached");
        }
    }
    let _ = writeln!(
        s,
        "integration: {} segments, {} steps ({} rejected), {} RHS evaluations",
        r.segments, r.stats.steps, r.stats.rejected, r.stats.rhs_evaluations
    );
    match &r.diverged {
        Some(why) => {
            let _ = writeln!(s, "diverged: yes: {why}");
        }
        None => {
            let _ = writeln!(s, "diverged: no (max |e3| = {:.4})", r.max_abs_e3);
        }
    }
    s
}

/// The CSV of the output-grid samples.
pub fn samples_csv(r: &SimResult) -> String {
    let mut s = String::with_capacity(r.samples.len() * 200 + 100);
    s.push_str("t,x_ref,y_ref,theta_ref,x,y,theta,e1,e2,e3,v_ref,omega_ref,sigma,v_x,omega\n");
    for p in &r.samples {
        let g = &p.signals;
        let vals = [
            p.t,
            p.y[0],
            p.y[1],
            p.y[2],
            p.y[3],
            p.y[4],
            p.y[5],
            g.e[0],
            g.e[1],
            g.e[2],
            g.v_ref,
            g.omega_ref,
            g.sigma,
            g.v_x,
            g.omega,
        ];
        for (i, v) in vals.iter().enumerate() {
            if i > 0 {
                s.push(',');
            }
            let _ = write!(s, "{v}");
        }
        s.push('\n');
    }
    s
}

/// Plot data of one run: paths, headings and errors on the output grid, window errors.
pub struct FigureData {
    /// Robot path (x, y).
    pub robot_xy: Vec<(f64, f64)>,
    /// Reference path.
    pub ref_xy: Vec<(f64, f64)>,
    /// (t, θ) of robot and reference.
    pub theta: [Vec<(f64, f64)>; 2],
    /// (t, e_i).
    pub e: [Vec<(f64, f64)>; 3],
    /// (t, e_i) in the window, at most about 3000 points each.
    pub e_window: [Vec<(f64, f64)>; 3],
}

impl FigureData {
    /// Extracts the plot data from samples (and window samples when kept).
    pub fn new(r: &SimResult) -> Self {
        let robot_xy = r.samples.iter().map(|p| (p.y[3], p.y[4])).collect();
        let ref_xy = r.samples.iter().map(|p| (p.y[0], p.y[1])).collect();
        let theta = [
            r.samples.iter().map(|p| (p.t, p.y[5])).collect(),
            r.samples.iter().map(|p| (p.t, p.y[2])).collect(),
        ];
        let e = std::array::from_fn(|i| r.samples.iter().map(|p| (p.t, p.signals.e[i])).collect());
        let stride = r.window_samples.len().div_ceil(3000).max(1);
        let e_window = std::array::from_fn(|i| {
            let mut v: Vec<(f64, f64)> = r
                .window_samples
                .iter()
                .step_by(stride)
                .map(|p| (p.0, p.1[i]))
                .collect();
            if let Some(last) = r.window_samples.last() {
                if v.last().map(|q| q.0) != Some(last.0) {
                    v.push((last.0, last.1[i]));
                }
            }
            v
        });
        FigureData {
            robot_xy,
            ref_xy,
            theta,
            e,
            e_window,
        }
    }

    /// The four charts: x–y, θ(t), e(t), e(t) in the window, with these titles.
    pub fn charts<'a>(&'a self, titles: &'a [String; 4]) -> Vec<plot::Chart<'a>> {
        let xy = plot::xy_chart(&titles[0], &self.robot_xy, &self.ref_xy);
        let mut th = plot::time_chart(
            &titles[1],
            "theta (rad)",
            &[("robot", &self.theta[0]), ("reference", &self.theta[1])],
        );
        th.series[1].dashed = true;
        th.series[1].color = 3;
        let e = plot::time_chart(
            &titles[2],
            "error",
            &[
                ("e1 (m)", &self.e[0]),
                ("e2 (m)", &self.e[1]),
                ("e3 (rad)", &self.e[2]),
            ],
        );
        let w = plot::time_chart(
            &titles[3],
            "error",
            &[
                ("e1 (m)", &self.e_window[0]),
                ("e2 (m)", &self.e_window[1]),
                ("e3 (rad)", &self.e_window[2]),
            ],
        );
        vec![xy, th, e, w]
    }
}

/// Titles of the four charts of [`FigureData::charts`].
pub fn titles(name: &str) -> [String; 4] {
    [
        format!("{name}: x, y path (robot solid, reference dashed)"),
        format!("{name}: heading theta(t)"),
        format!("{name}: posture error e(t)"),
        format!("{name}: e(t) in the steady-state window"),
    ]
}

/// Runs `slipcert simulate`.
pub fn run(a: &SimulateArgs) -> anyhow::Result<ExitCode> {
    let (scenario, cfg) = config_from_args(a)?;
    let want_plots = a.svg.is_some() || a.svg_dir.is_some();
    let sampling = Sampling {
        output_step: (a.csv.is_some() || want_plots).then_some(a.csv_step),
        keep_window_samples: want_plots,
        ..Sampling::default()
    };
    let r = simulate(&cfg, &sampling)?;

    // Render everything first, then write: a bad path fails before any file is touched.
    let mut files: Vec<(PathBuf, String)> = Vec::new();
    if let Some(p) = &a.csv {
        files.push((p.clone(), samples_csv(&r)));
    }
    if want_plots {
        let name = scenario.map_or("custom".to_string(), |s| format!("Simulation {s}"));
        let t = titles(&name);
        let data = FigureData::new(&r);
        let charts = data.charts(&t);
        if let Some(p) = &a.svg {
            files.push((p.clone(), plot::render_grid(&charts, 2)?));
        }
        if let Some(dir) = &a.svg_dir {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create folder {}", dir.display()))?;
            for (c, f) in charts
                .iter()
                .zip(["xy.svg", "theta.svg", "error.svg", "window.svg"])
            {
                files.push((dir.join(f), plot::render(c)?));
            }
        }
    }
    for (p, text) in &files {
        write_file(p, text)?;
    }
    if a.json {
        println!("{}", result_json(scenario, &cfg, &r));
    } else {
        print!("{}", summary(scenario, &cfg, &r));
        for (p, _) in &files {
            println!("wrote {}", p.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

pub(crate) fn write_file(p: &Path, text: &str) -> anyhow::Result<()> {
    write_atomic(p, text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_specs() {
        assert_eq!(parse_reference("paper").unwrap(), ReferenceProfile::Paper18);
        assert_eq!(
            parse_reference("const:0.3,-0.1").unwrap(),
            ReferenceProfile::Constant {
                v: 0.3,
                omega: -0.1
            }
        );
        assert!(parse_reference("const:0.3")
            .unwrap_err()
            .to_string()
            .contains("expected const:V,W"));
        assert!(matches!(
            parse_slip("sinc").unwrap(),
            SlipProfile::Sinc {
                convention: SincConvention::Normalized,
                ..
            }
        ));
        assert!(matches!(
            parse_slip("sinc:unnormalized").unwrap(),
            SlipProfile::Sinc {
                convention: SincConvention::Unnormalized,
                ..
            }
        ));
        assert!(
            matches!(parse_slip("sin:0.2,0.1").unwrap(), SlipProfile::Sinusoid { phase, .. } if phase == 0.0)
        );
        assert!(matches!(
            parse_slip("random:0.2,1.5,7").unwrap(),
            SlipProfile::RandomPiecewise { seed: 7, .. }
        ));
        assert_eq!(
            parse_slip("wobble").unwrap_err().to_string(),
            "--slip \"wobble\": expected const:S, sinc[:normalized|unnormalized], sin:A,F[,PHASE] or random:A,DWELL,SEED"
        );
        assert_eq!(
            parse_slip("const:x").unwrap_err().to_string(),
            "--slip \"x\": \"x\" is not a number"
        );
    }
}
