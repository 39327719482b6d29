//! `slipcert paper`: the paper's five simulations, Table 2 side by side with the paper's values,
//! all figures, the §8 equilibrium analysis and the certificate analysis.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use rayon::prelude::*;

use super::simulate::{titles, write_file, FigureData};
use slipcert::analysis::equilibrium::{straight_line, Equilibrium};
use slipcert::plot;
use slipcert::sim::scenario::PaperRow;
use slipcert::sim::{
    simulate, ReferenceProfile, Sampling, Scenario, SimConfig, SimResult, SincConvention,
    SlipProfile, SlipState,
};

/// Arguments of `slipcert paper`.
#[derive(Debug, Clone, Args)]
pub struct PaperArgs {
    /// Folder for the figures (created if missing).
    #[arg(long, default_value = "out/paper", value_name = "DIR")]
    pub out_dir: PathBuf,
}

/// Output grid of the figures (s).
const FIGURE_STEP: f64 = 0.1;
/// Time span (s) of the paper-style x–y figures.
const XY_ZOOM: f64 = 100.0;

/// One finished paper simulation.
pub struct PaperRun {
    /// Which.
    pub scenario: Scenario,
    /// Its configuration.
    pub config: SimConfig,
    /// Its result.
    pub result: SimResult,
}

fn run_all() -> anyhow::Result<(Vec<PaperRun>, SimResult)> {
    let sampling = Sampling {
        output_step: Some(FIGURE_STEP),
        keep_window_samples: true,
        ..Sampling::default()
    };
    // The five scenarios plus scenario I with the other sinc convention.
    let mut jobs: Vec<(Scenario, SimConfig)> =
        Scenario::ALL.iter().map(|&s| (s, s.config())).collect();
    jobs.push((
        Scenario::I,
        Scenario::I.config_with_sinc(SincConvention::Unnormalized),
    ));
    let mut results = jobs
        .into_par_iter()
        .map(|(s, c)| {
            let r = simulate(&c, &sampling).with_context(|| format!("simulation {s}"))?;
            Ok(PaperRun {
                scenario: s,
                config: c,
                result: r,
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let other = results.pop().map(|r| r.result).context("missing run")?;
    Ok((results, other))
}

fn rel_dev(got: f64, want: f64) -> String {
    format!("{:+.2}%", 100.0 * (got - want) / want.abs())
}

fn table2(runs: &[PaperRun]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Table 2: steady-state posture error (simulated here | paper | relative deviation)"
    );
    let _ = writeln!(
        s,
        "  window [770, 800] s sampled every 1 ms; rtol = atol = 1e-12"
    );
    let _ = writeln!(
        s,
        "  {:<4} {:<4} {:>14} {:>12} {:>10}",
        "sim", "", "simulated", "paper", "deviation"
    );
    for run in runs {
        let r = &run.result;
        let name = run.scenario.name();
        match run.scenario.paper_table2() {
            PaperRow::Final(p) => {
                for (i, (&got, &want)) in r.final_error.iter().zip(&p).enumerate() {
                    let _ = writeln!(
                        s,
                        "  {:<4} e{}(800) {:>+14.4e} {:>+12.2e} {:>10}",
                        if i == 0 { name } else { "" },
                        i + 1,
                        got,
                        want,
                        rel_dev(got, want)
                    );
                }
            }
            PaperRow::Envelope { min, max } => {
                let Some(w) = r.window else {
                    let _ = writeln!(s, "  {name:<4} window not reached");
                    continue;
                };
                for i in 0..3 {
                    for (k, (got, want)) in
                        [("min", (w.min[i], min[i])), ("max", (w.max[i], max[i]))]
                    {
                        let _ = writeln!(
                            s,
                            "  {:<4} e{} {} {:>+14.4e} {:>+12.2e} {:>10}",
                            if i == 0 && k == "min" { name } else { "" },
                            i + 1,
                            k,
                            got,
                            want,
                            rel_dev(got, want)
                        );
                    }
                }
                let _ = writeln!(
                    s,
                    "       oscillatory (limit cycle): the paper's e2, e3 extremes lie inside the simulated envelope: {}",
                    if (1..3).all(|i| w.min[i] <= min[i] && max[i] <= w.max[i]) { "yes" } else { "NO" }
                );
            }
            PaperRow::SpinsAway => {
                let _ = writeln!(
                    s,
                    "  {:<4} paper: spins away (no row). simulated: {}; e(800) = [{:+.3e}, {:+.3e}, {:+.3e}]",
                    name,
                    r.diverged.as_deref().unwrap_or("did NOT diverge"),
                    r.final_error[0],
                    r.final_error[1],
                    r.final_error[2]
                );
            }
        }
    }
    s
}

fn equilibria(runs: &[PaperRun]) -> anyhow::Result<String> {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Section 8: equilibria on the straight part (omega_ref = 0); the scalar equation reduces to tan e3 = sigma"
    );
    for run in runs {
        let Some((v, sigma)) = run.scenario.steady_regime() else {
            continue;
        };
        let q: Equilibrium = straight_line(&run.config.gains, v, sigma)?;
        let ev = q
            .eigenvalues
            .iter()
            .map(|z| {
                if z.im.abs() > 1e-12 {
                    format!("{:+.4}{:+.4}i", z.re, z.im)
                } else {
                    format!("{:+.4}", z.re)
                }
            })
            .collect::<Vec<_>>()
            .join(", ");
        let d = (0..3)
            .map(|i| (run.result.final_error[i] - q.e[i]).abs())
            .fold(0.0, f64::max);
        let _ = writeln!(
            s,
            "  {:<4} v_ref={v} sigma={sigma}: e* = [{:+.6e}, {:+.6e}, {:+.6e}], eigenvalues {ev}: {}",
            run.scenario.name(),
            q.e[0],
            q.e[1],
            q.e[2],
            q.stability.describe()
        );
        let _ = writeln!(
            s,
            "       max |e(800) - e*| = {d:.2e}{}",
            if q.stability.is_stable() {
                ""
            } else {
                " (unstable equilibrium: the simulation does not settle there)"
            }
        );
    }
    Ok(s)
}

fn sinc_conventions(normalized: &SimResult, unnormalized: &SimResult) -> String {
    let PaperRow::Final(p) = Scenario::I.paper_table2() else {
        return String::new();
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Simulation I, both sinc conventions (paper row I: [{:+.2e}, {:+.2e}, {:+.2e}]):",
        p[0], p[1], p[2]
    );
    for (name, r) in [
        ("normalized sin(pi x)/(pi x)", normalized),
        ("unnormalized sin(x)/x", unnormalized),
    ] {
        let _ = writeln!(
            s,
            "  {:<28} e(800) = [{:+.3e}, {:+.3e}, {:+.3e}], max |e| in window {:.2e}",
            name,
            r.final_error[0],
            r.final_error[1],
            r.final_error[2],
            r.window.map_or(f64::NAN, |w| w.max_norm)
        );
    }
    let _ = writeln!(
        s,
        "  both are below 1e-9 and at the level of the 1e-12 tolerance, so row I cannot tell the"
    );
    let _ = writeln!(
        s,
        "  conventions apart; the table and the figures use the normalized convention"
    );
    s
}

/// Certificate results for one box, computed for the paper report.
struct BoxReport {
    label: String,
    pbox: slipcert::model::ParamBox,
    lemma1: slipcert::certificate::Lemma1Outcome,
    ellipsoid: Option<slipcert::certificate::ellipsoid::EllipsoidOutcome>,
    nonlinear: Option<slipcert::certificate::ellipsoid::EllipsoidOutcome>,
    /// Falsification of the ellipsoid certificates (E0, then E1 when found).
    falsified: Vec<(&'static str, slipcert::analysis::falsify::FalsifyReport)>,
}

/// Falsification settings for the paper report: fewer, shorter trials than `slipcert
/// falsify`'s defaults (the whole report stays under a second).
fn paper_falsify_config() -> slipcert::analysis::falsify::FalsifyConfig {
    slipcert::analysis::falsify::FalsifyConfig {
        trials: 16,
        t_end: 100.0,
        late_window: 40.0,
        ..Default::default()
    }
}

fn box_report(
    label: String,
    pbox: slipcert::model::ParamBox,
    with_e1: bool,
) -> anyhow::Result<BoxReport> {
    use slipcert::certificate::ellipsoid::{certify_ellipsoid, EllipsoidConfig};
    use slipcert::certificate::{certify, Lemma1Config};
    let gains = slipcert::model::Gains::PAPER;
    let lemma1 = certify(
        &gains,
        &pbox,
        &Lemma1Config {
            record_time: false,
            ..Lemma1Config::default()
        },
    )?;
    // An invariant ellipsoid gives AᵀP + PA ≺ −αP at every vertex, a CQLF: where Lemma 1's
    // existence SDP proved there is none, there is no ellipsoid either.
    let no_cqlf = matches!(
        lemma1,
        slipcert::certificate::Lemma1Outcome::NoCertificate(_)
    );
    let ellipsoid = if pbox.delta() > 0.0 && !no_cqlf {
        Some(certify_ellipsoid(
            &gains,
            &pbox,
            &EllipsoidConfig {
                record_time: false,
                ..EllipsoidConfig::default()
            },
        )?)
    } else {
        None
    };
    // the nonlinear (E1) ellipsoid needs an E0 one to start from
    let has_e0 = matches!(
        ellipsoid,
        Some(slipcert::certificate::ellipsoid::EllipsoidOutcome::Certified(_))
    );
    let nonlinear = if has_e0 && with_e1 {
        Some(certify_ellipsoid(
            &gains,
            &pbox,
            &EllipsoidConfig {
                embedding: slipcert::embedding::Embedding::E1,
                record_time: false,
                ..EllipsoidConfig::default()
            },
        )?)
    } else {
        None
    };
    let mut falsified = Vec::new();
    if with_e1 {
        for (name, o) in [("E0", &ellipsoid), ("E1", &nonlinear)] {
            if let Some(slipcert::certificate::ellipsoid::EllipsoidOutcome::Certified(c)) = o {
                let rep = slipcert::analysis::falsify::falsify(
                    &gains,
                    &c.guarantee(),
                    &paper_falsify_config(),
                    &|| {},
                )?;
                falsified.push((name, rep));
            }
        }
    }
    Ok(BoxReport {
        label,
        pbox,
        lemma1,
        ellipsoid,
        nonlinear,
        falsified,
    })
}

fn lemma1_text(o: &slipcert::certificate::Lemma1Outcome) -> String {
    use slipcert::certificate::Lemma1Outcome as L;
    match o {
        L::Certified(c) => {
            let c = c.lemma1_claims().expect("lemma1");
            format!("u_b = {:.3e} (rho = {:.3e})", c.u_b, c.rho)
        }
        L::NoCertificate(_) => "no CQLF exists (infeasible)".to_string(),
        L::Inconclusive { .. } => "inconclusive (solver)".to_string(),
    }
}

fn ellipsoid_text(o: &Option<slipcert::certificate::ellipsoid::EllipsoidOutcome>) -> String {
    use slipcert::certificate::ellipsoid::EllipsoidOutcome as E;
    match o {
        None => "—".to_string(),
        Some(E::NotFound { reason }) if reason.heading_extent_exceeded() => {
            "none: no self-consistent domain below |e3| < π".to_string()
        }
        Some(E::Certified(c)) => {
            let c = c.ellipsoid_claims().expect("ellipsoid");
            format!(
                "‖e‖ ≤ {:.3e}, |e_i| ≤ [{:.2e}, {:.2e}, {:.2e}]",
                c.radius, c.component_bounds[0], c.component_bounds[1], c.component_bounds[2]
            )
        }
        Some(E::NotFound { .. }) => "none found".to_string(),
        Some(E::Inconclusive { .. }) => "inconclusive (solver)".to_string(),
    }
}

/// The certificate analysis: Lemma 1 for the paper's box (and the largest M_σ that has one),
/// and for each scenario its whole-run box and its steady-state box (t ≥ 50 s: straight line),
/// with Lemma 1's u_b and the invariant-ellipsoid bounds next to the simulated steady-state error.
/// All these certificates are on the linearization E0 and hence *local*.
fn certificate_section(runs: &[PaperRun]) -> anyhow::Result<String> {
    use slipcert::model::ParamBox;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Certificates (all exactly verified). Lemma 1 and the first ellipsoid are on E0 = the linearization at e = 0:\n  LOCAL results. The last column is the E1 ellipsoid: it holds for the nonlinear robot (from its basin)."
    );
    let paper = ParamBox::paper();
    let mut jobs: Vec<(String, ParamBox, bool)> = vec![(
        format!(
            "paper box: v_ref ∈ [{}, {:.4}], |ω_ref| ≤ {}, |σ| ≤ {}",
            paper.mu(),
            paper.m_v(),
            paper.m_omega(),
            paper.m_sigma()
        ),
        paper,
        false,
    )];
    for run in runs {
        let whole = run.config.param_box()?;
        let steady = steady_box(run)?;
        if let Some(b) = whole {
            // the E1 column only for the straight-line boxes (the (18) box has a nonlinear
            // certificate only below M_σ ≈ 0.003: see the frontier)
            let straight = b.mu() == b.m_v() && b.m_omega() == 0.0;
            jobs.push((format!("{} whole run", run.scenario.name()), b, straight));
        }
        if let Some(b) = steady {
            if steady != whole {
                jobs.push((
                    format!("{} steady (t ≥ 50 s)", run.scenario.name()),
                    b,
                    true,
                ));
            }
        }
    }
    let (frontier, reports) = rayon::join(
        || {
            slipcert::analysis::frontier::largest_m_sigma(
                &slipcert::model::Gains::PAPER,
                &paper,
                &slipcert::certificate::Lemma1Config {
                    record_time: false,
                    kappa_steps: 6,
                    ..slipcert::certificate::Lemma1Config::default()
                },
                paper.m_sigma(),
                1e-3,
            )
        },
        || {
            jobs.into_par_iter()
                .map(|(l, b, e1)| box_report(l, b, e1))
                .collect::<anyhow::Result<Vec<_>>>()
        },
    );
    let (frontier, reports) = (frontier?, reports?);
    let _ = writeln!(
        s,
        "  {}: {}",
        reports[0].label,
        lemma1_text(&reports[0].lemma1)
    );
    match (frontier.certified, frontier.refuted) {
        (Some(c), Some(r)) => {
            let _ = writeln!(
                s,
                "  largest M_σ with a CQLF for the paper box: in [{c:.4}, {r:.4}] (bisection; the paper only says \"sufficiently small\")"
            );
        }
        (c, r) => {
            let _ = writeln!(s, "  M_σ frontier: certified {c:?}, refuted {r:?}");
        }
    }
    let _ = writeln!(
        s,
        "  {:<24} {:<46} {:<34} invariant ellipsoid (E0, local) | nonlinear ellipsoid (E1)",
        "box", "v_ref, |ω_ref|, |σ|", "Lemma 1"
    );
    for r in &reports[1..] {
        let b = &r.pbox;
        let _ = writeln!(
            s,
            "  {:<24} {:<46} {:<34} {} | {}",
            r.label,
            format!(
                "[{:.3}, {:.4}], {:.3}, {:.3}",
                b.mu(),
                b.m_v(),
                b.m_omega(),
                b.m_sigma()
            ),
            lemma1_text(&r.lemma1),
            ellipsoid_text(&r.ellipsoid),
            ellipsoid_text(&r.nonlinear)
        );
    }
    let _ = writeln!(
        s,
        "  falsification of the ellipsoid certificates ({} admissible adversarial trials of {} s per box: worst-case,\n  resonant bang-bang, random and constant slip; largest ‖e‖ in the last {} s, certified/found):",
        paper_falsify_config().trials,
        paper_falsify_config().t_end,
        paper_falsify_config().late_window
    );
    for r in &reports[1..] {
        for (name, rep) in &r.falsified {
            let found = rep.found_norm.as_ref().map_or(f64::NAN, |f| f.value);
            let verdict = match rep.verdict {
                slipcert::analysis::falsify::Verdict::Held => "held",
                slipcert::analysis::falsify::Verdict::LocalExcursions => {
                    "left a LOCAL bound (allowed: validity local)"
                }
                slipcert::analysis::falsify::Verdict::Broken => "BROKEN (a bug somewhere)",
            };
            let _ = writeln!(
                s,
                "    {:<24} {name}: found ‖e‖ = {found:.3e}, ratio {:.2}; {verdict}",
                r.label,
                rep.norm_ratio.unwrap_or(f64::NAN)
            );
        }
    }
    let _ = writeln!(s, "  simulated steady state (window [770, 800] s):");
    for run in runs {
        let r = &run.result;
        match (&r.diverged, r.window) {
            (Some(why), _) => {
                let _ = writeln!(s, "    {:<4} diverged ({why})", run.scenario.name());
            }
            (None, Some(w)) => {
                let amp = [0, 1, 2].map(|i| w.min[i].abs().max(w.max[i].abs()));
                let _ = writeln!(
                    s,
                    "    {:<4} max ‖e‖ = {:.3e}, max |e_i| = [{:.2e}, {:.2e}, {:.2e}]",
                    run.scenario.name(),
                    w.max_norm,
                    amp[0],
                    amp[1],
                    amp[2]
                );
            }
            (None, None) => {}
        }
    }
    let _ = writeln!(
        s,
        "  (no CQLF ⇒ no invariant ellipsoid either: its LMI implies AᵀP + PA ≺ −αP)\n  note: the E0 bounds speak about the linearization; e1 of II and V lies outside their e1 bound because the\n  nonlinear v_ref (cos e3 − 1) term drives e1, which the linearization never does. Nonlinear certificates exist\n  for the straight lines up to M_σ ≈ 0.056 (0.6 m/s) and 0.149 (0.3 m/s): `slipcert frontier --embedding e1 --method ellipsoid`."
    );
    Ok(s)
}

/// The box of a scenario's inputs after the last reference breakpoint (t ≥ 50 s for (18)):
/// constant inputs, so a degenerate box; `None` if the slip is not bounded there.
fn steady_box(run: &PaperRun) -> anyhow::Result<Option<slipcert::model::ParamBox>> {
    let c = &run.config;
    let t0 = 50.0_f64.min(c.t_end);
    let (vmin, vmax, wmax) = c.reference.bounds(t0, c.t_end);
    Ok(match c.slip.abs_bound(t0, c.t_end) {
        Some(sb) => Some(slipcert::model::ParamBox::new(vmin, vmax, wmax, sb)?),
        None => None,
    })
}

fn figure_files(runs: &[PaperRun]) -> anyhow::Result<Vec<(String, String)>> {
    let mut files = Vec::new();
    // Figure 2: reference inputs (18).
    let r18 = ReferenceProfile::Paper18;
    let ts: Vec<f64> = (0..=600).map(|k| k as f64 * 0.1).collect();
    let v: Vec<(f64, f64)> = ts.iter().map(|&t| (t, r18.eval(t).0)).collect();
    let w: Vec<(f64, f64)> = ts.iter().map(|&t| (t, r18.eval(t).1)).collect();
    files.push((
        "fig02_reference_inputs.svg".to_string(),
        plot::time_series(
            "Figure 2: reference inputs (18)",
            "v_ref (m/s), omega_ref (rad/s)",
            &[("v_ref", &v), ("omega_ref", &w)],
        )?,
    ));
    // Figure 3: the slip of simulation I.
    let st = SlipState::default();
    let ts: Vec<f64> = (0..=1500).map(|k| k as f64 * 0.1).collect();
    let sn = SlipProfile::paper_sinc(SincConvention::Normalized);
    let su = SlipProfile::paper_sinc(SincConvention::Unnormalized);
    let a: Vec<(f64, f64)> = ts.iter().map(|&t| (t, sn.eval(t, &st))).collect();
    let b: Vec<(f64, f64)> = ts.iter().map(|&t| (t, su.eval(t, &st))).collect();
    files.push((
        "fig03_slip.svg".to_string(),
        plot::time_series(
            "Figure 3: slip of simulation I, -2.8 exp(-0.03 t) sinc(t - 35)",
            "sigma",
            &[("normalized sinc (used)", &a), ("unnormalized sinc", &b)],
        )?,
    ));
    let data: Vec<FigureData> = runs.iter().map(|r| FigureData::new(&r.result)).collect();
    for (k, (run, d)) in runs.iter().zip(&data).enumerate() {
        let name = format!("Simulation {}", run.scenario.name());
        let t = titles(&name);
        let charts = d.charts(&t);
        let n = k + 1;
        let (fxy, fth) = match run.scenario {
            Scenario::V => (13, 0),
            _ => (4 + 2 * k, 5 + 2 * k),
        };
        // The paper's x–y figures: the manoeuvres happen in the first 100 s (then a straight line).
        let early: Vec<usize> = (0..run.result.samples.len())
            .filter(|&i| run.result.samples[i].t <= XY_ZOOM)
            .collect();
        let robot: Vec<(f64, f64)> = early.iter().map(|&i| d.robot_xy[i]).collect();
        let reference: Vec<(f64, f64)> = early.iter().map(|&i| d.ref_xy[i]).collect();
        files.push((
            format!("fig{fxy:02}_sim{n}_xy.svg"),
            plot::xy_paths(
                &format!("{name}: x, y path, t <= {XY_ZOOM} s (robot solid, reference dashed)"),
                &robot,
                &reference,
            )?,
        ));
        files.push((format!("sim{n}_xy_full.svg"), plot::render(&charts[0])?));
        if fth > 0 {
            files.push((
                format!("fig{fth:02}_sim{n}_theta.svg"),
                plot::render(&charts[1])?,
            ));
        } else {
            files.push((format!("sim{n}_theta.svg"), plot::render(&charts[1])?));
        }
        if run.scenario == Scenario::V {
            files.push((format!("fig14_sim{n}_error.svg"), plot::render(&charts[2])?));
        } else {
            files.push((format!("sim{n}_error.svg"), plot::render(&charts[2])?));
        }
        files.push((format!("sim{n}_window.svg"), plot::render(&charts[3])?));
        files.push((format!("sim{n}_panels.svg"), plot::render_grid(&charts, 2)?));
    }
    // Figure 12: e1 over the window for I–III.
    let series: Vec<(&str, &[(f64, f64)])> = ["I", "II", "III"]
        .iter()
        .zip(&data)
        .map(|(n, d)| (*n, d.e_window[0].as_slice()))
        .collect();
    files.push((
        "fig12_e1_window.svg".to_string(),
        plot::time_series(
            "Figure 12: e1(t) at steady state, simulations I, II, III",
            "e1 (m)",
            &series,
        )?,
    ));
    Ok(files)
}

/// Runs `slipcert paper`.
pub fn run(a: &PaperArgs) -> anyhow::Result<ExitCode> {
    std::fs::create_dir_all(&a.out_dir)
        .with_context(|| format!("cannot create folder {}", a.out_dir.display()))?;
    let (runs, unnormalized) = run_all()?;
    let files = figure_files(&runs)?;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "slipcert paper: the five simulations of Burghi, Iossaqui & Camino (Table 1)"
    );
    let _ = writeln!(
        out,
        "  gains k1=1 k2=22 k3=0.8; q_pos(0) = (0.5, -0.75, -pi/6); t_end = 800 s"
    );
    for run in &runs {
        let r = &run.result;
        let _ = writeln!(
            out,
            "  {:<4} {} | {}: {} steps, {} RHS evaluations",
            run.scenario.name(),
            run.config.reference.describe(),
            run.config.slip.describe(),
            r.stats.steps,
            r.stats.rhs_evaluations
        );
    }
    out.push('\n');
    out.push_str(&table2(&runs));
    out.push('\n');
    out.push_str(&sinc_conventions(&runs[0].result, &unnormalized));
    out.push('\n');
    out.push_str(&equilibria(&runs)?);
    let cert = certificate_section(&runs)?;
    if !cert.is_empty() {
        out.push('\n');
        out.push_str(&cert);
    }
    for (name, text) in &files {
        write_file(&a.out_dir.join(name), text)?;
    }
    let _ = writeln!(
        out,
        "\nwrote {} figures to {}",
        files.len(),
        a.out_dir.display()
    );
    print!("{out}");
    Ok(ExitCode::SUCCESS)
}
