//! `slipcert paper`: prints the report of [`slipcert::analysis::paper`] (text, or JSON with
//! `--json`) and writes the figures, `report.json`, `table2.csv`, the certificates found and
//! `report.html` (tables and every figure on one page) to the output folder.

mod html;

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use super::io::write_atomic;
use super::simulate::{titles, FigureData};
use slipcert::analysis::paper::{
    reproduce_with, EllipsoidResult, Lemma1Result, NotFoundCause, PaperConfig, PaperReport,
    PaperRun, PaperValues, ProofCheck, ShellScenarioResult, Table2Row,
};
use slipcert::plot;
use slipcert::sim::{ReferenceProfile, Sampling, Scenario, SincConvention, SlipProfile, SlipState};

/// Arguments of `slipcert paper`.
#[derive(Debug, Clone, Args)]
pub struct PaperArgs {
    /// Folder for the figures, report.json, table2.csv, the certificates and report.html
    /// (created if missing).
    #[arg(long, default_value = "out/paper", value_name = "DIR")]
    pub out_dir: PathBuf,
    /// Print the report as one JSON object (the content of report.json) instead of the text.
    #[arg(long)]
    pub json: bool,
    /// Re-run the proofs (branch and bound of `verify`, several seconds of CPU) of the
    /// committed shell certificates the report shows. Without it they are reported as
    /// committed, proven by `slipcert verify`; they are written to the output folder, where
    /// `slipcert verify FILE` re-checks each.
    #[arg(long)]
    pub reprove: bool,
}

/// Output grid of the figures (s).
const FIGURE_STEP: f64 = 0.1;
/// Time span (s) of the paper-style x–y figures.
const XY_ZOOM: f64 = 100.0;

/// The report as JSON.
pub const REPORT_JSON: &str = "report.json";
/// Table 2 as CSV.
pub const TABLE2_CSV: &str = "table2.csv";
/// The page.
pub const REPORT_HTML: &str = "report.html";

/// One rendered figure.
pub struct Figure {
    /// File name.
    pub file: String,
    /// Its title (the page's caption).
    pub caption: String,
    /// The SVG.
    pub svg: String,
}

fn rel_dev(dev: f64) -> String {
    format!("{:+.2}%", 100.0 * dev)
}

fn scenarios_text(rep: &PaperReport) -> String {
    let mut s = String::new();
    let g = &rep.gains;
    let q = &rep.q0_pos;
    let _ = writeln!(
        s,
        "slipcert paper: the five simulations of Burghi, Iossaqui & Camino (Table 1)"
    );
    let _ = writeln!(
        s,
        "  gains k1={} k2={} k3={}; q_pos(0) = ({}, {}, {}); t_end = {} s",
        g.k1,
        g.k2,
        g.k3,
        q[0],
        q[1],
        angle_text(q[2]),
        rep.t_end
    );
    for sc in &rep.scenarios {
        let _ = writeln!(
            s,
            "  {:<4} {} | {}: {} steps, {} RHS evaluations",
            sc.name, sc.reference, sc.slip, sc.steps, sc.rhs_evaluations
        );
    }
    s
}

/// An angle, as `-pi/6` when it is that (the paper's initial heading).
pub fn angle_text(a: f64) -> String {
    if (a + std::f64::consts::FRAC_PI_6).abs() < 1e-15 {
        "-pi/6".to_string()
    } else {
        a.to_string()
    }
}

fn table2_text(rows: &[Table2Row]) -> String {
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
    for row in rows {
        let name = row.simulation;
        match (&row.paper, &row.deviation, &row.window) {
            (PaperValues::Final { e: p }, Some(d), _) => {
                let slipcert::analysis::paper::Deviation::Final { e: dev } = d else {
                    continue;
                };
                for i in 0..3 {
                    let _ = writeln!(
                        s,
                        "  {:<4} e{}(800) {:>+14.4e} {:>+12.2e} {:>10}",
                        if i == 0 { name } else { "" },
                        i + 1,
                        row.final_error[i],
                        p[i],
                        rel_dev(dev[i])
                    );
                }
            }
            (PaperValues::Envelope { min, max }, Some(d), Some(w)) => {
                let slipcert::analysis::paper::Deviation::Envelope {
                    min: dmin,
                    max: dmax,
                } = d
                else {
                    continue;
                };
                for i in 0..3 {
                    for (k, (got, want, dev)) in [
                        ("min", (w.min[i], min[i], dmin[i])),
                        ("max", (w.max[i], max[i], dmax[i])),
                    ] {
                        let _ = writeln!(
                            s,
                            "  {:<4} e{} {} {:>+14.4e} {:>+12.2e} {:>10}",
                            if i == 0 && k == "min" { name } else { "" },
                            i + 1,
                            k,
                            got,
                            want,
                            rel_dev(dev)
                        );
                    }
                }
                let _ = writeln!(
                    s,
                    "       oscillatory (limit cycle): the paper's e2, e3 extremes lie inside the simulated envelope: {}",
                    if row.paper_envelope_inside == Some(true) { "yes" } else { "NO" }
                );
            }
            (PaperValues::Envelope { .. }, _, _) => {
                let _ = writeln!(s, "  {name:<4} window not reached");
            }
            (PaperValues::SpinsAway, _, _) => {
                let e = &row.final_error;
                let _ = writeln!(
                    s,
                    "  {:<4} paper: spins away (no row). simulated: {}; e(800) = [{:+.3e}, {:+.3e}, {:+.3e}]",
                    name,
                    row.diverged.as_deref().unwrap_or("did NOT diverge"),
                    e[0],
                    e[1],
                    e[2]
                );
            }
            (PaperValues::Final { .. }, None, _) => {}
        }
    }
    s
}

fn sinc_text(rep: &PaperReport) -> String {
    let c = &rep.sinc_conventions;
    let p = c.paper_row;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Simulation I, both sinc conventions (paper row I: [{:+.2e}, {:+.2e}, {:+.2e}]):",
        p[0], p[1], p[2]
    );
    for r in &c.runs {
        let e = &r.final_error;
        let _ = writeln!(
            s,
            "  {:<28} e(800) = [{:+.3e}, {:+.3e}, {:+.3e}], max |e| in window {:.2e}",
            r.convention,
            e[0],
            e[1],
            e[2],
            r.window_max_norm.unwrap_or(f64::NAN)
        );
    }
    if c.indistinguishable {
        let _ = writeln!(
            s,
            "  both are below 1e-9 and at the level of the 1e-12 tolerance, so row I cannot tell the"
        );
        let _ = writeln!(
            s,
            "  conventions apart; the table and the figures use the normalized convention"
        );
    } else {
        let _ = writeln!(
            s,
            "  the runs are not both below 1e-9: row I can tell the conventions apart;\n  the table and the figures use the normalized convention"
        );
    }
    s
}

/// An eigenvalue as `-0.3750+2.7811i` or `-1.0107`.
fn complex_text(re: f64, im: f64) -> String {
    if im.abs() > 1e-12 {
        format!("{re:+.4}{im:+.4}i")
    } else {
        format!("{re:+.4}")
    }
}

fn equilibria_text(rep: &PaperReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Section 8: equilibria on the straight part (omega_ref = 0); the scalar equation reduces to tan e3 = sigma"
    );
    for q in &rep.equilibria {
        let ev = q
            .eigenvalues
            .iter()
            .map(|z| complex_text(z.re, z.im))
            .collect::<Vec<_>>()
            .join(", ");
        let _ = writeln!(
            s,
            "  {:<4} v_ref={} sigma={}: e* = [{:+.6e}, {:+.6e}, {:+.6e}], eigenvalues {ev}: {}",
            q.simulation, q.v_ref, q.sigma, q.e[0], q.e[1], q.e[2], q.description
        );
        let _ = writeln!(
            s,
            "       max |e(800) - e*| = {:.2e}{}",
            q.distance_at_end,
            if q.stable {
                ""
            } else {
                " (unstable equilibrium: the simulation does not settle there)"
            }
        );
        let _ = writeln!(s, "       {}", prediction_text(q));
    }
    s
}

/// The equilibrium analysis's prediction next to what the simulations do.
pub fn prediction_text(q: &slipcert::analysis::paper::EquilibriumReport) -> String {
    use slipcert::analysis::paper::RunBehaviour;
    let critical = match q.critical_sigma {
        Some(c) => format!(
            "critical sigma at v_ref = {} is {}",
            q.v_ref,
            super::equilibrium::sig6(c)
        ),
        None => "no critical sigma in [0, 5]".to_string(),
    };
    let run = match &q.simulated {
        RunBehaviour::Settles => "settles".to_string(),
        RunBehaviour::Oscillates { min, max } => {
            format!("oscillates, e1 in [{:+.3e}, {:+.3e}]", min[0], max[0])
        }
        RunBehaviour::SpinsAway { reason } => format!("spins away ({reason})"),
        RunBehaviour::Diverges { reason } => format!("diverges ({reason})"),
        other => format!("{other:?}"),
    };
    let near = match &q.near_equilibrium {
        slipcert::analysis::stability::Behaviour::LimitCycle { period, .. } => {
            format!("limit cycle, period {period:.4} s")
        }
        b => b.name().to_string(),
    };
    format!(
        "predicted: {} ({critical}); simulation: {run}; started 1e-3 off e* on the line: {near}{}",
        q.predicted,
        if q.agrees {
            ""
        } else {
            " (DISAGREES with the prediction)"
        }
    )
}

/// Lemma 1's result in a few words.
pub fn lemma1_text(o: &Lemma1Result) -> String {
    match o {
        Lemma1Result::Certified {
            u_b: Some(u_b),
            rho,
            ..
        } => format!("u_b = {u_b:.3e} (rho = {rho:.3e})"),
        Lemma1Result::Certified { u_b: None, rho, .. } => {
            format!("CQLF, not admissible: no bound (rho = {rho:.3e})")
        }
        Lemma1Result::NoCertificate => "no CQLF exists (infeasible)".to_string(),
        Lemma1Result::Inconclusive { .. } => "inconclusive (solver)".to_string(),
        other => format!("{other:?}"),
    }
}

/// An ellipsoid result in a few words.
pub fn ellipsoid_text(o: &EllipsoidResult) -> String {
    match o {
        EllipsoidResult::Skipped { .. } => "—".to_string(),
        EllipsoidResult::NotFound {
            cause: NotFoundCause::NoSelfConsistentDomain,
            ..
        } => "none: no self-consistent domain below |e3| < π".to_string(),
        EllipsoidResult::Certified {
            radius,
            component_bounds: c,
            ..
        } => format!(
            "‖e‖ ≤ {radius:.3e}, |e_i| ≤ [{:.2e}, {:.2e}, {:.2e}]",
            c[0], c[1], c[2]
        ),
        EllipsoidResult::NotFound { .. } => "none found".to_string(),
        EllipsoidResult::Inconclusive { .. } => "inconclusive (solver)".to_string(),
        other => format!("{other:?}"),
    }
}

/// A box's bounds as `[0.600, 0.6000], 0.000, 0.100`.
pub fn bounds_text(b: &slipcert::analysis::paper::BoxBounds) -> String {
    format!(
        "[{:.3}, {:.4}], {:.3}, {:.3}",
        b.mu, b.m_v, b.m_omega, b.m_sigma
    )
}

/// A verdict in words.
pub fn verdict_text(v: slipcert::analysis::paper::FalsifyVerdict) -> &'static str {
    use slipcert::analysis::paper::FalsifyVerdict as V;
    match v {
        V::Held => "held",
        V::LocalExcursions => "left a LOCAL bound (allowed: validity local)",
        V::Broken => "BROKEN (a bug somewhere)",
        _ => "unknown",
    }
}

/// `a`, `a and b`, `a, b and c`.
pub fn and_list(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

/// The simulations whose steady `e1` lies outside the E0 ellipsoid's `e1` bound.
pub fn e1_outside(rep: &PaperReport) -> Vec<String> {
    rep.certificates
        .steady_states
        .iter()
        .filter(|s| s.outside_e0[0])
        .map(|s| s.simulation.to_string())
        .collect()
}

/// `x` to three significant digits, trailing zeros dropped: `0.0133`, `0.1`, `1`.
pub fn sig3(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let decimals = (2 - x.abs().log10().floor() as i32).max(0) as usize;
    let t = format!("{x:.decimals$}");
    if t.contains('.') {
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        t
    }
}

/// What the straight-line boxes say of the E1 ellipsoids, per line, as
/// `found at M_σ = 0.0133, none at 0.1 (0.6 m/s)`.
pub fn nonlinear_line_items(rep: &PaperReport) -> Vec<String> {
    rep.certificates
        .nonlinear_lines
        .iter()
        .map(|l| {
            let what = match (l.certified, l.not_found) {
                (Some(c), Some(n)) => format!("found at M_σ = {}, none at {}", sig3(c), sig3(n)),
                (Some(c), None) => format!("found at M_σ = {}", sig3(c)),
                (None, Some(n)) => format!("none at M_σ = {}", sig3(n)),
                (None, None) => "not searched".to_string(),
            };
            format!("{what} ({} m/s)", l.v_ref)
        })
        .collect()
}

/// The certificate analysis: Lemma 1 for the paper's box (and the largest M_σ that has one),
/// and for each scenario its whole-run box and its steady-state box (t ≥ 50 s: straight line),
/// with Lemma 1's u_b and the invariant-ellipsoid bounds next to the simulated steady-state error.
fn certificate_text(rep: &PaperReport) -> String {
    let c = &rep.certificates;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Certificates (all exactly verified). Lemma 1 and the first ellipsoid are on E0 = the linearization at e = 0:\n  LOCAL results. The last column is the E1 ellipsoid: it holds for the nonlinear robot (from its basin)."
    );
    let _ = writeln!(
        s,
        "  {}: {}",
        c.paper_box.label,
        lemma1_text(&c.paper_box.lemma1)
    );
    match (c.lemma1_frontier.certified, c.lemma1_frontier.refuted) {
        (Some(a), Some(r)) => {
            let _ = writeln!(
                s,
                "  largest M_σ with a CQLF for the paper box: in [{a:.4}, {r:.4}] (bisection; the paper only says \"sufficiently small\")"
            );
        }
        (a, r) => {
            let _ = writeln!(s, "  M_σ frontier: certified {a:?}, refuted {r:?}");
        }
    }
    let _ = writeln!(
        s,
        "  {:<24} {:<46} {:<34} invariant ellipsoid (E0, local) | nonlinear ellipsoid (E1)",
        "box", "v_ref, |ω_ref|, |σ|", "Lemma 1"
    );
    for b in &c.boxes {
        let _ = writeln!(
            s,
            "  {:<24} {:<46} {:<34} {} | {}",
            b.label,
            bounds_text(&b.bounds),
            lemma1_text(&b.lemma1),
            ellipsoid_text(&b.ellipsoid_e0),
            ellipsoid_text(&b.ellipsoid_e1)
        );
    }
    let f = &c.falsify_settings;
    let _ = writeln!(
        s,
        "  falsification of the ellipsoid certificates ({} admissible adversarial trials of {} s per box: worst-case,\n  resonant bang-bang, random and constant slip; largest ‖e‖ in the last {} s, certified/found):",
        f.trials, f.t_end, f.late_window
    );
    for r in &c.falsification {
        let _ = writeln!(
            s,
            "    {:<24} {}: found ‖e‖ = {:.3e}, ratio {:.2}; {}",
            r.label,
            r.embedding,
            r.found_norm.unwrap_or(f64::NAN),
            r.norm_ratio.unwrap_or(f64::NAN),
            verdict_text(r.verdict)
        );
    }
    let _ = writeln!(s, "  simulated steady state (window [770, 800] s):");
    for sc in &rep.scenarios {
        match (&sc.diverged, &sc.window) {
            (Some(why), _) => {
                let _ = writeln!(s, "    {:<4} diverged ({why})", sc.name);
            }
            (None, Some(w)) => {
                let amp = w.max_abs();
                let _ = writeln!(
                    s,
                    "    {:<4} max ‖e‖ = {:.3e}, max |e_i| = [{:.2e}, {:.2e}, {:.2e}]",
                    sc.name, w.max_norm, amp[0], amp[1], amp[2]
                );
            }
            (None, None) => {}
        }
    }
    let _ = writeln!(
        s,
        "  (no CQLF ⇒ no invariant ellipsoid either: its LMI implies AᵀP + PA ≺ −αP)"
    );
    let outside = e1_outside(rep);
    let _ = write!(s, "  note: the E0 bounds speak about the linearization; ");
    if !outside.is_empty() {
        let _ = write!(
            s,
            "e1 of {} lies outside {} e1 bound because the\n  nonlinear v_ref (cos e3 − 1) term drives e1, which the linearization never does. ",
            and_list(&outside),
            if outside.len() == 1 { "its" } else { "their" }
        );
    }
    let _ = writeln!(
        s,
        "E1 ellipsoids (the polytope)\n  on the straight-line boxes above: {}; the largest M_σ of a line:\n  `slipcert frontier --embedding e1 --method ellipsoid`; the shell certificates on the true dynamics below\n  reach further (`slipcert frontier --nonlinear`).",
        and_list(&nonlinear_line_items(rep))
    );
    s
}

/// How the proof of an embedded shell certificate stands, in words.
pub fn proof_text(p: &ProofCheck) -> &'static str {
    match p {
        ProofCheck::Reproved { valid: true } => "re-proven here",
        ProofCheck::Reproved { valid: false } => "FAILED its re-proof here (a bug)",
        ProofCheck::Committed => {
            "committed, proven by slipcert verify (not re-run here: --reprove)"
        }
        _ => "unknown",
    }
}

/// A shell scenario result in a few words (the certificate column).
pub fn shell_result_text(r: &ShellScenarioResult, simulation: &str) -> String {
    match r {
        ShellScenarioResult::Certified {
            file,
            basis,
            m_sigma,
            radius,
            component_bounds: c,
            ..
        } => format!(
            "{} V: ‖e‖ ≤ {radius:.3e}, |e_i| ≤ [{:.2e}, {:.2e}, {:.2e}] ({file}, M_σ ≤ {m_sigma})",
            basis.name(),
            c[0],
            c[1],
            c[2]
        ),
        ShellScenarioResult::NoneFound {
            needed_m_sigma,
            line_frontier,
            frontier_file,
        } => match (line_frontier, frontier_file) {
            (Some(m), Some(f)) => format!(
                "none found (frontier: M_σ ≤ {m} proven on this line, {f}; {simulation} needs {needed_m_sigma})"
            ),
            _ => format!("none found (no committed certificate on this line; {simulation} needs M_σ = {needed_m_sigma})"),
        },
        ShellScenarioResult::NeverCertified { .. } => {
            "never certified (the robot spins away)".to_string()
        }
        other => format!("{other:?}"),
    }
}

/// The shell certificates on the true dynamics, per scenario box with slip.
fn shell_text(rep: &PaperReport, out_dir: &std::path::Path) -> String {
    let c = &rep.shell_certificates;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Shell certificates V = z(e)ᵀPz(e) on the true dynamics (docs/math.md §9; for the real robot, from the basin\n  {{V ≤ γ_b}} ∩ R), per steady box (straight line, constant slip, t ≥ 50 s); the committed certificates are\n  {}; they are written to {}, where `slipcert verify FILE` re-proves each:",
        if c.reproved {
            "re-proven here by branch and bound (--reprove)"
        } else {
            "not re-proven here (`slipcert paper --reprove` does)"
        },
        out_dir.display()
    );
    for r in &c.rows {
        let _ = writeln!(
            s,
            "  {:<4} v_ref = {}, |σ| ≤ {}: {}",
            r.simulation,
            r.bounds.m_v,
            r.bounds.m_sigma,
            shell_result_text(&r.result, r.simulation)
        );
        match (&r.result, r.simulated_max_norm) {
            (
                ShellScenarioResult::Certified {
                    proof,
                    falsification: f,
                    contains_simulated,
                    ..
                },
                _,
            ) => {
                let _ = writeln!(
                    s,
                    "       proof: {}; simulated max ‖e‖ = {}{}; adversary ({} trials of {} s): found ‖e‖ = {:.3e}, certified/found {:.2}, {}",
                    proof_text(proof),
                    r.simulated_max_norm
                        .map_or("—".to_string(), |n| format!("{n:.3e}")),
                    match contains_simulated {
                        Some(true) => " (inside the component bounds)",
                        Some(false) => " (OUTSIDE the component bounds: a bug)",
                        None => "",
                    },
                    f.trials,
                    f.t_end,
                    f.found_norm.unwrap_or(f64::NAN),
                    f.norm_ratio.unwrap_or(f64::NAN),
                    verdict_text(f.verdict)
                );
            }
            (ShellScenarioResult::NeverCertified { diverged }, _) => {
                let _ = writeln!(s, "       simulated: {diverged}");
            }
            (ShellScenarioResult::NoneFound { .. }, Some(n)) => {
                let _ = writeln!(s, "       simulated max ‖e‖ = {n:.3e}");
            }
            (ShellScenarioResult::NoneFound { .. }, None) => {}
            _ => {}
        }
    }
    s
}

/// The whole text output except the last line.
fn report_text(rep: &PaperReport) -> String {
    let mut out = scenarios_text(rep);
    out.push('\n');
    out.push_str(&table2_text(&rep.table2));
    out.push('\n');
    out.push_str(&sinc_text(rep));
    out.push('\n');
    out.push_str(&equilibria_text(rep));
    out.push('\n');
    out.push_str(&certificate_text(rep));
    out
}

/// A CSV field: quoted when it holds a comma, a quote or a line break.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Table 2 as CSV: one row per simulation, ours next to the paper's; empty where a value does
/// not apply (the paper prints `e(800)` for I, II, V, window extremes for III, nothing for IV).
fn table2_csv(rows: &[Table2Row]) -> String {
    let mut head = vec!["simulation".to_string(), "paper_row".to_string()];
    for i in 1..=3 {
        head.push(format!("e{i}_800_ours"));
        head.push(format!("e{i}_800_paper"));
    }
    for i in 1..=3 {
        for k in ["min", "max"] {
            head.push(format!("e{i}_{k}_ours"));
            head.push(format!("e{i}_{k}_paper"));
        }
    }
    head.push("diverged".to_string());
    let mut s = head.join(",");
    s.push('\n');
    let num = |x: f64| format!("{x:e}");
    for r in rows {
        let (kind, p_final, p_env) = match &r.paper {
            PaperValues::Final { e } => ("final", Some(*e), None),
            PaperValues::Envelope { min, max } => ("envelope", None, Some((*min, *max))),
            PaperValues::SpinsAway => ("spins_away", None, None),
        };
        let mut f = vec![r.simulation.to_string(), kind.to_string()];
        for i in 0..3 {
            f.push(num(r.final_error[i]));
            f.push(p_final.map_or(String::new(), |p| num(p[i])));
        }
        for i in 0..3 {
            for k in 0..2 {
                f.push(r.window.map_or(String::new(), |w| {
                    num(if k == 0 { w.min[i] } else { w.max[i] })
                }));
                f.push(p_env.map_or(String::new(), |(lo, hi)| {
                    num(if k == 0 { lo[i] } else { hi[i] })
                }));
            }
        }
        f.push(csv_field(r.diverged.as_deref().unwrap_or("")));
        s.push_str(&f.join(","));
        s.push('\n');
    }
    s
}

fn figure(file: String, caption: &str, svg: String) -> Figure {
    Figure {
        file,
        caption: caption.to_string(),
        svg,
    }
}

/// The six figures of run `k` (0-based) of I–V.
fn run_figures(k: usize, run: &PaperRun, d: &FigureData) -> anyhow::Result<Vec<Figure>> {
    let mut files = Vec::new();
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
    let title = format!("{name}: x, y path, t <= {XY_ZOOM} s (robot solid, reference dashed)");
    files.push(figure(
        format!("fig{fxy:02}_sim{n}_xy.svg"),
        &title,
        plot::xy_paths(&title, &robot, &reference)?,
    ));
    files.push(figure(
        format!("sim{n}_xy_full.svg"),
        &t[0],
        plot::render(&charts[0])?,
    ));
    let theta = if fth > 0 {
        format!("fig{fth:02}_sim{n}_theta.svg")
    } else {
        format!("sim{n}_theta.svg")
    };
    files.push(figure(theta, &t[1], plot::render(&charts[1])?));
    let error = if run.scenario == Scenario::V {
        format!("fig14_sim{n}_error.svg")
    } else {
        format!("sim{n}_error.svg")
    };
    files.push(figure(error, &t[2], plot::render(&charts[2])?));
    files.push(figure(
        format!("sim{n}_window.svg"),
        &t[3],
        plot::render(&charts[3])?,
    ));
    files.push(figure(
        format!("sim{n}_panels.svg"),
        &format!("{name}: all four panels"),
        plot::render_grid(&charts, 2)?,
    ));
    Ok(files)
}

/// Every figure, in page order; the runs' figures are rendered in parallel.
fn figure_files(runs: &[PaperRun]) -> anyhow::Result<Vec<Figure>> {
    use rayon::prelude::*;
    let mut files = Vec::new();
    // Figure 2: reference inputs (18).
    let r18 = ReferenceProfile::Paper18;
    let ts: Vec<f64> = (0..=600).map(|k| k as f64 * 0.1).collect();
    let v: Vec<(f64, f64)> = ts.iter().map(|&t| (t, r18.eval(t).0)).collect();
    let w: Vec<(f64, f64)> = ts.iter().map(|&t| (t, r18.eval(t).1)).collect();
    let title = "Figure 2: reference inputs (18)";
    files.push(figure(
        "fig02_reference_inputs.svg".to_string(),
        title,
        plot::time_series(
            title,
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
    let title = "Figure 3: slip of simulation I, -2.8 exp(-0.03 t) sinc(t - 35)";
    files.push(figure(
        "fig03_slip.svg".to_string(),
        title,
        plot::time_series(
            title,
            "sigma",
            &[("normalized sinc (used)", &a), ("unnormalized sinc", &b)],
        )?,
    ));
    let data: Vec<FigureData> = runs
        .par_iter()
        .map(|r| FigureData::new(&r.result))
        .collect();
    let per_run = runs
        .par_iter()
        .zip(&data)
        .enumerate()
        .map(|(k, (run, d))| run_figures(k, run, d))
        .collect::<anyhow::Result<Vec<_>>>()?;
    files.extend(per_run.into_iter().flatten());
    // Figure 12: e1 over the window for I–III.
    let series: Vec<(&str, &[(f64, f64)])> = ["I", "II", "III"]
        .iter()
        .zip(&data)
        .map(|(n, d)| (*n, d.e_window[0].as_slice()))
        .collect();
    let title = "Figure 12: e1(t) at steady state, simulations I, II, III";
    files.push(figure(
        "fig12_e1_window.svg".to_string(),
        title,
        plot::time_series(title, "e1 (m)", &series)?,
    ));
    Ok(files)
}

/// Most files written at once by [`write_all`].
const WRITERS: usize = 16;

/// Writes `files` into `dir`, each atomically ([`write_atomic`]), several at once: each
/// write waits for its `fsync`, and concurrent ones share the file system's journal commits.
/// On failure, the error of the first failing file in list order.
fn write_all(dir: &std::path::Path, files: &[(String, Vec<u8>)]) -> anyhow::Result<()> {
    if files.is_empty() {
        return Ok(());
    }
    let per = files.len().div_ceil(WRITERS);
    let results: Vec<anyhow::Result<()>> = std::thread::scope(|scope| {
        let handles: Vec<_> = files
            .chunks(per)
            .map(|chunk| {
                scope.spawn(move || {
                    chunk
                        .iter()
                        .map(|(name, bytes)| write_atomic(&dir.join(name), bytes))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("a writer thread panicked"))
            .collect()
    });
    results.into_iter().collect()
}

/// Runs `slipcert paper`.
pub fn run(a: &PaperArgs) -> anyhow::Result<ExitCode> {
    std::fs::create_dir_all(&a.out_dir)
        .with_context(|| format!("cannot create folder {}", a.out_dir.display()))?;
    // The figures need only the runs: drawn, and written by a thread of their own, while the
    // certificates are searched (each file's write waits for its fsync: that wait overlaps
    // the computation instead of following it).
    let (paper, figures, json) = std::thread::scope(|scope| -> anyhow::Result<_> {
        let dir = a.out_dir.clone();
        let (paper, drawn) = reproduce_with(
            &PaperConfig {
                sampling: Sampling {
                    output_step: Some(FIGURE_STEP),
                    keep_window_samples: true,
                    ..Sampling::default()
                },
                reprove_shell: a.reprove,
            },
            |runs, _| -> anyhow::Result<_> {
                let figures = figure_files(runs)?;
                let bytes: Vec<(String, Vec<u8>)> = figures
                    .iter()
                    .map(|f| (f.file.clone(), f.svg.clone().into_bytes()))
                    .collect();
                let writer = scope.spawn(move || write_all(&dir, &bytes));
                Ok((figures, writer))
            },
        )?;
        let (figures, writer) = drawn?;
        let rep = &paper.report;
        let mut json = serde_json::to_string_pretty(rep)?;
        json.push('\n');
        // Then the certificates; the page and the report that refer to them all last.
        let mut files: Vec<(String, Vec<u8>)> = Vec::new();
        for c in &paper.certificates {
            files.push((c.file.clone(), c.certificate.to_json().into_bytes()));
        }
        for (file, text) in &paper.shell_files {
            files.push((file.clone(), text.clone().into_bytes()));
        }
        files.push((TABLE2_CSV.to_string(), table2_csv(&rep.table2).into_bytes()));
        let pages: Vec<(String, Vec<u8>)> = vec![
            (REPORT_JSON.to_string(), json.clone().into_bytes()),
            (
                REPORT_HTML.to_string(),
                html::page(rep, &figures).into_bytes(),
            ),
        ];
        let written = write_all(&a.out_dir, &files);
        writer.join().expect("the figure writer panicked")?;
        written?;
        write_all(&a.out_dir, &pages)?;
        Ok((paper, figures, json))
    })?;
    let rep = &paper.report;
    if a.json {
        print!("{json}");
    } else {
        let mut out = report_text(rep);
        out.push('\n');
        out.push_str(&shell_text(rep, &a.out_dir));
        let _ = writeln!(
            out,
            "\nwrote {} figures to {}",
            figures.len(),
            a.out_dir.display()
        );
        let _ = writeln!(
            out,
            "wrote {REPORT_HTML} (tables and figures on one page), {REPORT_JSON}, {TABLE2_CSV} and {} certificates",
            paper.certificates.len()
        );
        let _ = writeln!(
            out,
            "wrote the {} committed shell certificate{} shown ({})",
            paper.shell_files.len(),
            if paper.shell_files.len() == 1 {
                ""
            } else {
                "s"
            },
            paper
                .shell_files
                .iter()
                .map(|(f, _)| f.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        );
        print!("{out}");
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_fields_are_quoted_only_when_needed() {
        assert_eq!(csv_field("plain"), "plain");
        assert_eq!(csv_field("a, b"), "\"a, b\"");
        assert_eq!(csv_field("say \"x\""), "\"say \"\"x\"\"\"");
    }

    #[test]
    fn lists_read_as_english() {
        let l = |v: &[&str]| and_list(&v.iter().map(|s| s.to_string()).collect::<Vec<_>>());
        assert_eq!(l(&[]), "");
        assert_eq!(l(&["II"]), "II");
        assert_eq!(l(&["II", "V"]), "II and V");
        assert_eq!(l(&["II", "III", "V"]), "II, III and V");
    }
}
