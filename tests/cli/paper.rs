//! `slipcert paper` driven through the real binary.

use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::OnceLock;

use crate::common::{code, listing, run, stderr, stdout, tmp};

/// One `slipcert paper` run shared by the tests of this file (it takes seconds).
fn paper() -> &'static (PathBuf, Output) {
    static RUN: OnceLock<(PathBuf, Output)> = OnceLock::new();
    RUN.get_or_init(|| {
        let out = tmp("paper").join("figs");
        let o = run(&["paper", "--out-dir", out.to_str().unwrap()]);
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        (out, o)
    })
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn report(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&read(&dir.join("report.json"))).expect("report.json parses")
}

#[test]
fn paper_prints_table2_and_writes_the_figures() {
    let (out, o) = paper();
    let s = stdout(o);
    for needle in [
        "Table 2",
        "II   e1(800)     -2.9777e-3     -2.98e-3",
        "V    e1(800)     -3.1672e-2     -3.16e-2",
        "e1 min     -8.8453e-2     -8.84e-2",
        "the paper's e2, e3 extremes lie inside the simulated envelope: yes",
        "IV   paper: spins away (no row). simulated: heading error e3",
        "unstable focus",
        "sinc normalized: sin(pi x)/(pi x)",
    ] {
        assert!(s.contains(needle), "missing {needle:?} in\n{s}");
    }
    let files = listing(out);
    for f in [
        "fig02_reference_inputs.svg",
        "fig03_slip.svg",
        "fig04_sim1_xy.svg",
        "fig05_sim1_theta.svg",
        "fig10_sim4_xy.svg",
        "fig11_sim4_theta.svg",
        "fig12_e1_window.svg",
        "fig13_sim5_xy.svg",
        "fig14_sim5_error.svg",
        "report.json",
        "report.html",
        "table2.csv",
    ] {
        assert!(files.contains(&f.to_string()), "missing {f} in {files:?}");
    }
    assert!(
        files
            .iter()
            .all(|f| !f.starts_with('.') && !f.contains(".tmp")),
        "no temporary files: {files:?}"
    );
    let fig12 = read(&out.join("fig12_e1_window.svg"));
    assert!(fig12.contains("Figure 12") && fig12.contains("e1 (m)"));
}

#[test]
fn paper_is_deterministic_and_json_prints_the_report() {
    let (out, _) = paper();
    // A second run, with --json: the same bytes in every file, and the report on stdout.
    let out2 = tmp("paper-json").join("again");
    let o = run(&["paper", "--json", "--out-dir", out2.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let files = listing(out);
    assert_eq!(files, listing(&out2));
    for f in &files {
        assert_eq!(
            std::fs::read(out.join(f)).unwrap(),
            std::fs::read(out2.join(f)).unwrap(),
            "{f}"
        );
    }
    assert_eq!(stdout(&o), read(&out2.join("report.json")));
}

#[test]
fn paper_report_json_has_every_section() {
    let (out, _) = paper();
    let r = report(out);
    assert_eq!(r["schema"], "slipcert-paper-report/2");
    for k in [
        "gains",
        "scenarios",
        "table2",
        "sinc_conventions",
        "equilibria",
        "certificates",
        "shell_certificates",
    ] {
        assert!(r.get(k).is_some(), "missing {k}");
    }
    for k in [
        "paper_box",
        "lemma1_frontier",
        "boxes",
        "falsification",
        "steady_states",
        "nonlinear_lines",
    ] {
        assert!(
            r["certificates"].get(k).is_some(),
            "missing certificates.{k}"
        );
    }
    assert_eq!(r["scenarios"].as_array().unwrap().len(), 5);
    assert_eq!(r["table2"][2]["paper"]["kind"], "envelope");
    assert_eq!(r["table2"][3]["paper"]["kind"], "spins_away");
    assert_eq!(
        r["certificates"]["paper_box"]["lemma1"]["status"],
        "no_certificate"
    );
    // the sentence on nonlinear (E1) ellipsoids reads the boxes' own E1 column: on the
    // 0.6 m/s line found at I's steady M_σ and none from II's on, on the 0.3 m/s line none at V's
    let lines = r["certificates"]["nonlinear_lines"].as_array().unwrap();
    let boxes = r["certificates"]["boxes"].as_array().unwrap();
    let m_sigma = |key: &str| {
        let b = boxes.iter().find(|b| b["key"] == key).unwrap();
        b["bounds"]["m_sigma"].as_f64().unwrap()
    };
    let line = |v: f64| lines.iter().find(|l| l["v_ref"] == v).unwrap();
    assert_eq!(lines.len(), 2);
    assert_eq!(line(0.6)["certified"].as_f64(), Some(m_sigma("i_steady")));
    assert_eq!(line(0.6)["not_found"].as_f64(), Some(m_sigma("ii_steady")));
    assert_eq!(line(0.3)["certified"], serde_json::Value::Null);
    assert_eq!(line(0.3)["not_found"].as_f64(), Some(m_sigma("v_whole")));
    let s = stdout(&paper().1);
    assert!(
        s.contains("found at M_σ = 0.0133, none at 0.1 (0.6 m/s) and none at M_σ = 0.5 (0.3 m/s)"),
        "{s}"
    );
}

#[test]
fn paper_table2_csv_has_a_header_and_five_rows() {
    let (out, _) = paper();
    let csv = read(&out.join("table2.csv"));
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 6, "{csv}");
    let head: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(
        &head[..4],
        ["simulation", "paper_row", "e1_800_ours", "e1_800_paper"]
    );
    assert_eq!(head.last(), Some(&"diverged"));
    for (line, sim) in lines[1..].iter().zip(["I", "II", "III", "IV", "V"]) {
        assert!(line.starts_with(&format!("{sim},")), "{line}");
        // no field holds a comma here, so every row splits into the header's columns
        assert_eq!(line.split(',').count(), head.len(), "{line}");
    }
    let ii: Vec<&str> = lines[2].split(',').collect();
    let e1: f64 = ii[2].parse().unwrap();
    assert!((e1 + 2.9777e-3).abs() < 1e-7, "{e1}");
    assert_eq!(ii[3], "-2.98e-3");
}

/// The `file` fields of the report's certificate results.
fn certificate_files(r: &serde_json::Value) -> Vec<String> {
    let mut boxes = vec![r["certificates"]["paper_box"].clone()];
    boxes.extend(
        r["certificates"]["boxes"]
            .as_array()
            .unwrap()
            .iter()
            .cloned(),
    );
    let mut files = Vec::new();
    for b in &boxes {
        for k in ["lemma1", "ellipsoid_e0", "ellipsoid_e1"] {
            if let Some(f) = b[k]["file"].as_str() {
                files.push(f.to_string());
            }
        }
    }
    files
}

#[test]
fn every_certificate_written_by_paper_verifies() {
    let (out, _) = paper();
    let files = certificate_files(&report(out));
    let on_disk: Vec<String> = listing(out)
        .into_iter()
        .filter(|f| f.starts_with("cert_"))
        .collect();
    let mut sorted = files.clone();
    sorted.sort();
    assert_eq!(
        sorted, on_disk,
        "the report names exactly the files written"
    );
    assert!(files.len() >= 10, "{files:?}");
    assert!(files.iter().any(|f| f.ends_with("_ellipsoid_e1.json")));
    for f in &files {
        let o = run(&["verify", out.join(f).to_str().unwrap()]);
        assert_eq!(code(&o), 0, "{f}: {}{}", stdout(&o), stderr(&o));
    }
}

#[test]
fn paper_report_page_shows_every_figure_and_links_the_files() {
    let (out, _) = paper();
    let html = read(&out.join("report.html"));
    assert!(html.starts_with("<!DOCTYPE html>"));
    let files = listing(out);
    let figures: Vec<&String> = files.iter().filter(|f| f.ends_with(".svg")).collect();
    assert_eq!(figures.len(), 33);
    for f in &figures {
        assert!(html.contains(&format!("<img src=\"{f}\"")), "{f} not shown");
    }
    for f in files.iter().filter(|f| f.starts_with("cert_")) {
        assert!(html.contains(&format!("href=\"{f}\"")), "{f} not linked");
    }
    assert!(html.contains("href=\"report.json\"") && html.contains("href=\"table2.csv\""));
    assert!(html.contains("Table 2") && html.contains("-2.9777e-3"));
    assert!(!html.contains("<script"), "no JavaScript");
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "no external assets"
    );
}

#[test]
fn paper_with_unusable_out_dir_exits_2() {
    let d = tmp("paper-bad");
    let file = d.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let o = run(&["paper", "--out-dir", file.join("sub").to_str().unwrap()]);
    assert_eq!(code(&o), 2);
    assert_eq!(stderr(&o).trim_end().lines().count(), 1);
    assert!(
        stderr(&o).contains("cannot create folder"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn paper_says_what_each_equilibrium_predicts_next_to_what_the_simulation_does() {
    let (out, o) = paper();
    let r = report(out);
    let rows: Vec<(&str, &str, &str, bool)> = r["equilibria"]
        .as_array()
        .unwrap()
        .iter()
        .map(|q| {
            (
                q["simulation"].as_str().unwrap(),
                q["simulated"]["kind"].as_str().unwrap(),
                q["near_equilibrium"]["kind"].as_str().unwrap(),
                q["agrees"].as_bool().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        rows,
        [
            ("II", "settles", "settles", true),
            ("III", "oscillates", "limit_cycle", true),
            ("IV", "spins_away", "spins_away", true),
            ("V", "settles", "settles", true),
        ]
    );
    // III and IV lie past the Hopf point of their line, II before it
    let sc = r["equilibria"][0]["critical_sigma"].as_f64().unwrap();
    assert!(0.1 < sc && sc < 0.5, "{sc}");
    let text = stdout(o);
    assert!(
        text.contains("predicted: settles at e* (critical sigma at v_ref = 0.6 is 0.423397)"),
        "{text}"
    );
}

/// The shell section: one row per simulation with slip (II–V) in the text, report.json and
/// report.html; IV is never certified; every committed shell certificate the report names is
/// written next to it, byte for byte, and passes `verify` there.
#[test]
fn paper_shows_the_shell_certificates_per_scenario_and_writes_them() {
    let (out, o) = paper();
    let s = stdout(o);
    assert!(
        s.contains("Shell certificates V = z(e)ᵀPz(e) on the true dynamics"),
        "{s}"
    );
    assert!(
        s.contains("IV   v_ref = 0.6, |σ| ≤ 1: never certified (the robot spins away)"),
        "{s}"
    );
    assert!(
        s.contains("not re-proven here (`slipcert paper --reprove` does)"),
        "{s}"
    );
    assert!(s.contains("`slipcert verify FILE` re-proves each"), "{s}");
    let r = report(out);
    let sh = &r["shell_certificates"];
    assert_eq!(sh["reproved"], false);
    let rows = sh["rows"].as_array().unwrap();
    let names: Vec<&str> = rows
        .iter()
        .map(|r| r["simulation"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["II", "III", "IV", "V"]);
    assert_eq!(rows[2]["result"]["status"], "never_certified");
    for row in rows {
        let st = row["result"]["status"].as_str().unwrap();
        assert!(
            ["certified", "none_found", "never_certified"].contains(&st),
            "{row}"
        );
        if st == "certified" {
            assert_eq!(row["result"]["proof"]["kind"], "committed", "{row}");
            assert_eq!(row["result"]["falsification"]["verdict"], "held", "{row}");
            assert_eq!(row["result"]["falsification"]["trials"], 30, "{row}");
            assert_eq!(row["result"]["contains_simulated"], true, "{row}");
        }
    }
    let html = read(&out.join("report.html"));
    assert!(html.contains("id=\"shell\"") && html.contains("never certified"));
    let files = sh["files"].as_array().unwrap();
    assert!(!files.is_empty());
    let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("certificates");
    for f in files {
        let f = f.as_str().unwrap();
        assert_eq!(read(&out.join(f)), read(&committed.join(f)), "{f}");
        let v = run(&["verify", out.join(f).to_str().unwrap()]);
        assert_eq!(code(&v), 0, "{f}: {}", stdout(&v));
        assert!(s.contains(f), "{f} not named in the text");
    }
}

/// `--reprove` re-runs the committed shell proofs (the branch and bound of `verify`) and says
/// so; the rest of the report is that of the default run.
#[test]
fn paper_reprove_reruns_the_shell_proofs_and_says_so() {
    let out = tmp("paper-reprove").join("r");
    let o = run(&["paper", "--reprove", "--out-dir", out.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let s = stdout(&o);
    assert!(
        s.contains("re-proven here by branch and bound (--reprove)"),
        "{s}"
    );
    let r = report(&out);
    assert_eq!(r["shell_certificates"]["reproved"], true);
    let mut certified = 0;
    for row in r["shell_certificates"]["rows"].as_array().unwrap() {
        if row["result"]["status"] == "certified" {
            assert_eq!(row["result"]["proof"]["kind"], "reproved", "{row}");
            assert_eq!(row["result"]["proof"]["valid"], true, "{row}");
            certified += 1;
        }
    }
    assert_eq!(certified, 2, "II and V");
    // only the proof fields differ from the default run
    let mut default = report(&paper().0);
    let mut reproved = r;
    for rep in [&mut default, &mut reproved] {
        rep["shell_certificates"]["reproved"] = serde_json::Value::Null;
        for row in rep["shell_certificates"]["rows"].as_array_mut().unwrap() {
            row["result"]["proof"] = serde_json::Value::Null;
        }
    }
    assert_eq!(default, reproved);
}
