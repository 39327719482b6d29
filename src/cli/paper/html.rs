//! `report.html`: the report's tables and every figure on one plain page (no JavaScript, no
//! external assets; the figures are the SVG files next to it, referenced relatively).

use std::fmt::Write as _;

use super::{
    and_list, bounds_text, complex_text, e1_outside, ellipsoid_text, lemma1_text,
    nonlinear_line_items, proof_text, shell_result_text, verdict_text, Figure, REPORT_JSON,
    TABLE2_CSV,
};
use slipcert::analysis::paper::{
    Deviation, EllipsoidResult, Lemma1Result, PaperReport, PaperValues, ShellScenarioResult,
};

/// Escapes text for HTML content and attribute values.
fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            _ => o.push(c),
        }
    }
    o
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222;line-height:1.4}
h1{font-size:1.6em}h2{margin-top:2em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;margin:1em 0;font-size:0.9em}
th,td{border:1px solid #bbb;padding:0.25em 0.6em;text-align:left;vertical-align:top}
th{background:#eee}td.num{text-align:right;font-family:monospace;white-space:nowrap}
.note{color:#555;font-size:0.9em}
nav li{display:inline;margin-right:1em}
.figs{display:grid;grid-template-columns:repeat(auto-fill,minmax(480px,1fr));gap:1em}
.figs figure.wide{grid-column:1/-1}
figure{margin:0;border:1px solid #ddd;padding:0.5em}
figure img{max-width:100%;height:auto;display:block;margin:auto}
figcaption{font-size:0.9em;color:#444;text-align:center;margin-top:0.3em}";

/// Table cell with a number in `{:+.4e}`-like formatting.
fn num(x: f64, digits: usize) -> String {
    format!("<td class=\"num\">{x:+.digits$e}</td>")
}

fn row(cells: &[String]) -> String {
    format!("<tr>{}</tr>\n", cells.concat())
}

fn td(s: &str) -> String {
    format!("<td>{}</td>", esc(s))
}

fn th(cols: &[&str]) -> String {
    let cells: String = cols
        .iter()
        .map(|c| format!("<th>{}</th>", esc(c)))
        .collect();
    format!("<tr>{cells}</tr>\n")
}

fn pct(dev: f64) -> String {
    format!("<td class=\"num\">{:+.2}%</td>", 100.0 * dev)
}

fn cert_link(file: Option<&str>, text: &str) -> String {
    match file {
        Some(f) => format!(
            "<td>{} (<a href=\"{}\">certificate</a>)</td>",
            esc(text),
            esc(f)
        ),
        None => td(text),
    }
}

fn lemma1_cell(o: &Lemma1Result) -> String {
    let file = match o {
        Lemma1Result::Certified { file, .. } => Some(file.as_str()),
        _ => None,
    };
    cert_link(file, &lemma1_text(o))
}

fn ellipsoid_cell(o: &EllipsoidResult) -> String {
    let file = match o {
        EllipsoidResult::Certified { file, .. } => Some(file.as_str()),
        _ => None,
    };
    cert_link(file, &ellipsoid_text(o))
}

fn scenarios(s: &mut String, rep: &PaperReport) {
    let g = &rep.gains;
    let _ = writeln!(
        s,
        "<p>Gains k1 = {}, k2 = {}, k3 = {}; initial robot posture ({}, {}, {}); t_end = {} s.</p>",
        g.k1,
        g.k2,
        g.k3,
        rep.q0_pos[0],
        rep.q0_pos[1],
        super::angle_text(rep.q0_pos[2]),
        rep.t_end
    );
    s.push_str("<h2 id=\"simulations\">The five simulations (Table 1)</h2>\n<table>\n");
    s.push_str(&th(&[
        "sim",
        "reference",
        "slip",
        "steps",
        "RHS evaluations",
        "outcome",
    ]));
    for sc in &rep.scenarios {
        s.push_str(&row(&[
            td(sc.name),
            td(&sc.reference),
            td(&sc.slip),
            format!("<td class=\"num\">{}</td>", sc.steps),
            format!("<td class=\"num\">{}</td>", sc.rhs_evaluations),
            td(sc.diverged.as_deref().unwrap_or("finished")),
        ]));
    }
    s.push_str("</table>\n");
}

fn table2(s: &mut String, rep: &PaperReport) {
    s.push_str("<h2 id=\"table2\">Table 2: steady-state posture error</h2>\n");
    s.push_str("<p>Simulated here next to the paper's values; window [770, 800] s sampled every 1 ms; rtol = atol = 1e-12. ");
    let _ = writeln!(
        s,
        "Also as <a href=\"{TABLE2_CSV}\">{TABLE2_CSV}</a>.</p>\n<table>"
    );
    s.push_str(&th(&[
        "sim",
        "quantity",
        "simulated",
        "paper",
        "relative deviation",
    ]));
    for r in &rep.table2 {
        let name = r.simulation;
        match (&r.paper, &r.deviation, &r.window) {
            (PaperValues::Final { e: p }, Some(Deviation::Final { e: d }), _) => {
                for i in 0..3 {
                    s.push_str(&row(&[
                        td(if i == 0 { name } else { "" }),
                        td(&format!("e{}(800)", i + 1)),
                        num(r.final_error[i], 4),
                        num(p[i], 2),
                        pct(d[i]),
                    ]));
                }
            }
            (
                PaperValues::Envelope { min, max },
                Some(Deviation::Envelope { min: dn, max: dx }),
                Some(w),
            ) => {
                for i in 0..3 {
                    for (k, got, want, dev) in [
                        ("min", w.min[i], min[i], dn[i]),
                        ("max", w.max[i], max[i], dx[i]),
                    ] {
                        s.push_str(&row(&[
                            td(if i == 0 && k == "min" { name } else { "" }),
                            td(&format!("e{} {k}", i + 1)),
                            num(got, 4),
                            num(want, 2),
                            pct(dev),
                        ]));
                    }
                }
                let _ = writeln!(
                    s,
                    "<tr><td></td><td colspan=\"4\" class=\"note\">oscillatory (limit cycle): the paper's e2, e3 extremes lie inside the simulated envelope: {}</td></tr>",
                    if r.paper_envelope_inside == Some(true) { "yes" } else { "NO" }
                );
            }
            (PaperValues::SpinsAway, _, _) => {
                let e = &r.final_error;
                let _ = writeln!(
                    s,
                    "<tr><td>{}</td><td colspan=\"4\">paper: spins away (no row). Simulated: {}; e(800) = [{:+.3e}, {:+.3e}, {:+.3e}]</td></tr>",
                    esc(name),
                    esc(r.diverged.as_deref().unwrap_or("did NOT diverge")),
                    e[0],
                    e[1],
                    e[2]
                );
            }
            _ => {
                let _ = writeln!(
                    s,
                    "<tr><td>{}</td><td colspan=\"4\">window not reached</td></tr>",
                    esc(name)
                );
            }
        }
    }
    s.push_str("</table>\n");
    let c = &rep.sinc_conventions;
    let p = c.paper_row;
    let _ = writeln!(
        s,
        "<h3>Simulation I, both sinc conventions</h3>\n<p>Paper row I: [{:+.2e}, {:+.2e}, {:+.2e}].</p>\n<table>",
        p[0], p[1], p[2]
    );
    s.push_str(&th(&["convention", "e(800)", "max ‖e‖ in window"]));
    for r in &c.runs {
        let e = &r.final_error;
        s.push_str(&row(&[
            td(r.convention),
            format!(
                "<td class=\"num\">[{:+.3e}, {:+.3e}, {:+.3e}]</td>",
                e[0], e[1], e[2]
            ),
            format!(
                "<td class=\"num\">{:.2e}</td>",
                r.window_max_norm.unwrap_or(f64::NAN)
            ),
        ]));
    }
    s.push_str("</table>\n");
    s.push_str(if c.indistinguishable {
        "<p class=\"note\">Both are below 1e-9, at the level of the 1e-12 tolerance: row I cannot tell the conventions apart. The table and the figures use the normalized convention.</p>\n"
    } else {
        "<p class=\"note\">The runs are not both below 1e-9: row I can tell the conventions apart. The table and the figures use the normalized convention.</p>\n"
    });
}

fn equilibria(s: &mut String, rep: &PaperReport) {
    s.push_str("<h2 id=\"equilibria\">Section 8: equilibria on the straight part</h2>\n<p>ω_ref = 0; the scalar equation reduces to tan e3 = σ.</p>\n<table>\n");
    s.push_str(&th(&[
        "sim",
        "v_ref",
        "σ",
        "e*",
        "eigenvalues",
        "stability",
        "max |e(800) − e*|",
        "predicted vs simulated",
    ]));
    for q in &rep.equilibria {
        let ev = q
            .eigenvalues
            .iter()
            .map(|z| complex_text(z.re, z.im))
            .collect::<Vec<_>>()
            .join(", ");
        s.push_str(&row(&[
            td(q.simulation),
            format!("<td class=\"num\">{}</td>", q.v_ref),
            format!("<td class=\"num\">{}</td>", q.sigma),
            format!(
                "<td class=\"num\">[{:+.6e}, {:+.6e}, {:+.6e}]</td>",
                q.e[0], q.e[1], q.e[2]
            ),
            format!("<td class=\"num\">{}</td>", esc(&ev)),
            td(q.description),
            format!("<td class=\"num\">{:.2e}</td>", q.distance_at_end),
            td(&super::prediction_text(q)),
        ]));
    }
    s.push_str("</table>\n");
}

fn certificates(s: &mut String, rep: &PaperReport) {
    let c = &rep.certificates;
    s.push_str("<h2 id=\"certificates\">Certificates</h2>\n<p>All exactly verified (each linked file passes <code>slipcert verify</code>). Lemma 1 and the first ellipsoid are on E0, the linearization at e = 0: <strong>local</strong> results. The E1 ellipsoid holds for the nonlinear robot (from its basin).</p>\n");
    let _ = writeln!(
        s,
        "<p>{}: {}.</p>",
        esc(&c.paper_box.label),
        esc(&lemma1_text(&c.paper_box.lemma1))
    );
    let f = &c.lemma1_frontier;
    match (f.certified, f.refuted) {
        (Some(a), Some(r)) => {
            let _ = writeln!(s, "<p>Largest M_σ with a CQLF for the paper box: in [{a:.4}, {r:.4}] (bisection; the paper only says \"sufficiently small\").</p>");
        }
        (a, r) => {
            let _ = writeln!(
                s,
                "<p>M_σ frontier: certified {}, refuted {}.</p>",
                esc(&format!("{a:?}")),
                esc(&format!("{r:?}"))
            );
        }
    }
    s.push_str("<table>\n");
    s.push_str(&th(&[
        "box",
        "v_ref, |ω_ref|, |σ|",
        "Lemma 1 (E0, local)",
        "invariant ellipsoid (E0, local)",
        "nonlinear ellipsoid (E1)",
    ]));
    for b in &c.boxes {
        s.push_str(&row(&[
            td(&b.label),
            format!("<td class=\"num\">{}</td>", esc(&bounds_text(&b.bounds))),
            lemma1_cell(&b.lemma1),
            ellipsoid_cell(&b.ellipsoid_e0),
            ellipsoid_cell(&b.ellipsoid_e1),
        ]));
    }
    s.push_str("</table>\n<p class=\"note\">No CQLF ⇒ no invariant ellipsoid either: its LMI implies AᵀP + PA ≺ −αP.</p>\n");
    let fs = &c.falsify_settings;
    let _ = writeln!(
        s,
        "<h3>Falsification of the ellipsoid certificates</h3>\n<p>{} admissible adversarial trials of {} s per box (worst-case, resonant bang-bang, random and constant slip); largest ‖e‖ in the last {} s.</p>\n<table>",
        fs.trials, fs.t_end, fs.late_window
    );
    s.push_str(&th(&[
        "box",
        "embedding",
        "certified ‖e‖",
        "found ‖e‖",
        "certified / found",
        "verdict",
    ]));
    for r in &c.falsification {
        s.push_str(&row(&[
            td(&r.label),
            td(r.embedding),
            format!(
                "<td class=\"num\">{:.3e}</td>",
                r.certified_norm.unwrap_or(f64::NAN)
            ),
            format!(
                "<td class=\"num\">{:.3e}</td>",
                r.found_norm.unwrap_or(f64::NAN)
            ),
            format!(
                "<td class=\"num\">{:.2}</td>",
                r.norm_ratio.unwrap_or(f64::NAN)
            ),
            td(verdict_text(r.verdict)),
        ]));
    }
    s.push_str("</table>\n<h3>Simulated steady state (window [770, 800] s)</h3>\n<table>\n");
    s.push_str(&th(&[
        "sim",
        "max ‖e‖",
        "max |e_i|",
        "E0 ellipsoid bound |e_i| (steady box)",
    ]));
    for (sc, st) in rep.scenarios.iter().zip(&c.steady_states) {
        let (norm, amp) = match (&sc.diverged, &sc.window) {
            (Some(why), _) => {
                s.push_str(&row(&[
                    td(sc.name),
                    format!("<td colspan=\"3\">diverged ({})</td>", esc(why)),
                ]));
                continue;
            }
            (None, Some(w)) => {
                let a = w.max_abs();
                (
                    format!("{:.3e}", w.max_norm),
                    format!("[{:.2e}, {:.2e}, {:.2e}]", a[0], a[1], a[2]),
                )
            }
            (None, None) => ("window not reached".to_string(), String::new()),
        };
        let bound = st.e0_component_bounds.map_or("—".to_string(), |b| {
            format!("[{:.2e}, {:.2e}, {:.2e}]", b[0], b[1], b[2])
        });
        s.push_str(&row(&[
            td(sc.name),
            td(&norm),
            format!("<td class=\"num\">{}</td>", esc(&amp)),
            format!("<td class=\"num\">{}</td>", esc(&bound)),
        ]));
    }
    s.push_str("</table>\n<p class=\"note\">The E0 bounds speak about the linearization");
    let outside = e1_outside(rep);
    if !outside.is_empty() {
        let _ = write!(
            s,
            "; e1 of {} lies outside {} e1 bound because the nonlinear v_ref (cos e3 − 1) term drives e1, which the linearization never does",
            esc(&and_list(&outside)),
            if outside.len() == 1 { "its" } else { "their" }
        );
    }
    let _ = writeln!(
        s,
        ". Nonlinear (E1) ellipsoids on the straight-line boxes above: {}; the largest M_σ of a line: <code>slipcert frontier --embedding e1 --method ellipsoid</code>.</p>",
        esc(&and_list(&nonlinear_line_items(rep)))
    );
}

fn shell_certificates(s: &mut String, rep: &PaperReport) {
    let c = &rep.shell_certificates;
    let _ = writeln!(
        s,
        "<h2 id=\"shell\">Certificates for the real robot (shell, true dynamics)</h2>\n<p>V = z(e)ᵀPz(e) proven by branch and bound on the true dynamics (docs/math.md §9), from the basin {{V ≤ γ_b}} ∩ R; per steady box (straight line, constant slip, t ≥ 50 s). The certificates are committed files{}.</p>\n<table>",
        if c.reproved {
            ", re-proven for this report by branch and bound (<code>--reprove</code>)"
        } else {
            " (linked; not re-proven for this report: check each with <code>slipcert verify FILE</code>, or run <code>slipcert paper --reprove</code>)"
        }
    );
    s.push_str(&th(&[
        "sim",
        "v_ref, |σ|",
        "shell certificate",
        "proof",
        "simulated max ‖e‖",
        "adversary: found ‖e‖",
        "certified / found",
        "verdict",
    ]));
    for r in &c.rows {
        let text = shell_result_text(&r.result, r.simulation);
        let sim = r
            .simulated_max_norm
            .map_or("—".to_string(), |n| format!("{n:.3e}"));
        let mut cells = vec![
            td(r.simulation),
            format!(
                "<td class=\"num\">{}, {}</td>",
                r.bounds.m_v, r.bounds.m_sigma
            ),
        ];
        match &r.result {
            ShellScenarioResult::Certified {
                file,
                proof,
                falsification: f,
                ..
            } => {
                cells.push(cert_link(Some(file), &text));
                cells.push(td(proof_text(proof)));
                cells.push(format!("<td class=\"num\">{}</td>", esc(&sim)));
                cells.push(format!(
                    "<td class=\"num\">{:.3e} ({} trials)</td>",
                    f.found_norm.unwrap_or(f64::NAN),
                    f.trials
                ));
                cells.push(format!(
                    "<td class=\"num\">{:.2}</td>",
                    f.norm_ratio.unwrap_or(f64::NAN)
                ));
                cells.push(td(verdict_text(f.verdict)));
            }
            ShellScenarioResult::NoneFound { frontier_file, .. } => {
                cells.push(format!(
                    "<td colspan=\"2\">{}</td>",
                    match frontier_file {
                        Some(f) => format!(
                            "{} (<a href=\"{}\">frontier certificate</a>)",
                            esc(&text),
                            esc(f)
                        ),
                        None => esc(&text),
                    }
                ));
                cells.push(format!("<td class=\"num\">{}</td>", esc(&sim)));
                cells.push("<td colspan=\"3\">—</td>".to_string());
            }
            ShellScenarioResult::NeverCertified { diverged } => {
                cells.push(format!("<td colspan=\"2\">{}</td>", esc(&text)));
                cells.push(format!("<td colspan=\"4\">{}</td>", esc(diverged)));
            }
            _ => cells.push(format!("<td colspan=\"6\">{}</td>", esc(&text))),
        }
        s.push_str(&row(&cells));
    }
    s.push_str("</table>\n");
}

fn figures(s: &mut String, figs: &[Figure]) {
    let (paper, more): (Vec<&Figure>, Vec<&Figure>) =
        figs.iter().partition(|f| f.file.starts_with("fig"));
    let mut paper = paper;
    paper.sort_by(|a, b| a.file.cmp(&b.file));
    for (id, title, list) in [
        ("figures", "Figures of the paper", paper),
        (
            "more-figures",
            "More figures (whole runs, steady-state windows, all panels)",
            more,
        ),
    ] {
        let _ = writeln!(
            s,
            "<h2 id=\"{id}\">{}</h2>\n<div class=\"figs\">",
            esc(title)
        );
        for f in list {
            // the title is inside the figure; the caption names the file
            let _ = writeln!(
                s,
                "<figure{}><img src=\"{}\" alt=\"{}\"><figcaption><a href=\"{}\">{}</a></figcaption></figure>",
                if f.file.ends_with("_panels.svg") { " class=\"wide\"" } else { "" },
                esc(&f.file),
                esc(&f.caption),
                esc(&f.file),
                esc(&f.file)
            );
        }
        s.push_str("</div>\n");
    }
}

/// The page.
pub fn page(rep: &PaperReport, figs: &[Figure]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>slipcert paper report</title>\n<style>\n{STYLE}\n</style>\n</head>\n<body>"
    );
    let _ = writeln!(
        s,
        "<h1>slipcert paper: the five simulations of Burghi, Iossaqui &amp; Camino</h1>\n<p>Everything on this page is in <a href=\"{REPORT_JSON}\">{REPORT_JSON}</a>; the figures are the SVG files next to it.</p>"
    );
    s.push_str("<nav><ul><li><a href=\"#simulations\">Simulations</a></li><li><a href=\"#table2\">Table 2</a></li><li><a href=\"#equilibria\">Equilibria</a></li><li><a href=\"#certificates\">Certificates</a></li><li><a href=\"#shell\">Real robot</a></li><li><a href=\"#figures\">Figures</a></li><li><a href=\"#more-figures\">More figures</a></li></ul></nav>\n");
    scenarios(&mut s, rep);
    table2(&mut s, rep);
    equilibria(&mut s, rep);
    certificates(&mut s, rep);
    shell_certificates(&mut s, rep);
    figures(&mut s, figs);
    s.push_str("</body>\n</html>\n");
    s
}
