//! `slipcert falsify --box` driven through the real binary (short runs).

use serde_json::Value;

use crate::common::{assert_bad_input, code, run, stderr, stdout, tmp};

#[test]
fn a_short_box_attack_reports_json_and_writes_the_trajectory() {
    let dir = tmp("falsify-box");
    let csv = dir.join("worst.csv");
    let csv_s = csv.display().to_string();
    let o = run(&[
        "falsify", "--box", "--vref", "0.6", "--msigma", "0.1", "--trials", "10", "--t-end", "20",
        "--seed", "3", "--json", "--quiet", "--out", &csv_s,
    ]);
    assert_eq!(code(&o), 0, "stderr: {}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).expect("one JSON object");
    for key in [
        "box",
        "gains",
        "config",
        "corners",
        "resonance_rad_s",
        "late_window",
        "worst",
        "by_adversary",
        "verdict",
        "trials_run",
        "skipped",
        "witness",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    assert_eq!(v["box"]["m_sigma"], 0.1);
    assert_eq!(v["config"]["trials"], 10);
    assert_eq!(v["config"]["seed"], 3);
    assert_eq!(v["trials_run"], 10);
    assert_eq!(v["verdict"]["kind"], "bounded");
    let worst = v["worst"]["norm"]["value"].as_f64().unwrap();
    assert!(worst > 0.1 && worst < 1.0, "{worst}");
    assert_eq!(v["worst"]["components"].as_array().unwrap().len(), 3);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,e1,e2,e3,sigma,v_ref,omega_ref"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert!(rows.len() > 500, "{} rows", rows.len());
    assert!(rows
        .iter()
        .all(|r| r.len() == 7 && r[5] == 0.6 && r[6] == 0.0));
    assert!(rows.iter().all(|r| r[4].abs() <= 0.1));
    assert_eq!(rows.last().unwrap()[0], 20.0);
    // the CSV's late maximum is the reported one (the witness is the worst trial)
    let late = rows
        .iter()
        .filter(|r| r[0] >= 10.0)
        .map(|r| (r[1] * r[1] + r[2] * r[2] + r[3] * r[3]).sqrt())
        .fold(0.0, f64::max);
    assert!((late - worst).abs() <= 1e-12 * worst, "{late} vs {worst}");
}

#[test]
fn the_text_summary_names_the_verdict() {
    let o = run(&[
        "falsify", "--box", "--vref", "0.6", "--msigma", "1", "--trials", "10", "--t-end", "60",
        "--quiet",
    ]);
    assert_eq!(code(&o), 0, "stderr: {}", stderr(&o));
    let s = stdout(&o);
    assert!(s.contains("worst late |e|"), "{s}");
    assert!(s.contains("SPINS AWAY") || s.contains("LOOPS"), "{s}");
}

#[test]
fn bad_box_input_is_one_line_and_exit_2() {
    let o = run(&["falsify", "--box", "--msigma", "-0.1", "--quiet"]);
    assert_bad_input(&o, "m_sigma");
    let o = run(&["falsify", "--box", "--vref", "0", "--quiet"]);
    assert_bad_input(&o, "--vref 0");
    let o = run(&["falsify", "--box", "--t-end", "-5", "--quiet"]);
    assert_bad_input(&o, "t_end");
    let o = run(&["falsify", "--box", "--trials", "0", "--quiet"]);
    assert_bad_input(&o, "trials");
    let o = run(&["falsify", "--box", "--time-limit", "0", "--quiet"]);
    assert_bad_input(&o, "time_limit");
    let o = run(&["falsify", "--box", "--cert", "x.json"]);
    assert_eq!(code(&o), 2);
    let o = run(&["falsify", "--vref", "0.6"]);
    assert_eq!(code(&o), 2);
}
