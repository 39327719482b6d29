//! `slipcert falsify` driven through the real binary.

use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::common::{assert_bad_input, code, run, stderr, stdout, tmp};

fn cert(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("certificates")
        .join(name)
        .display()
        .to_string()
}

const STRAIGHT_06: &str = "e0-both-straight-v0.6-msigma0.1.json";

fn json_of(out: &std::process::Output) -> Value {
    serde_json::from_str(&stdout(out)).expect("one JSON object on stdout")
}

/// The straight v_ref = 0.6 file with its ellipsoid's radius divided by 10 and its validity
/// claimed nonlinear.
fn tampered(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(cert(STRAIGHT_06)).unwrap();
    let mut v: Value = serde_json::from_str(&text).unwrap();
    let list = v["certificates"].as_array_mut().unwrap();
    let ell = list
        .iter_mut()
        .find(|c| c["method"] == "ellipsoid")
        .unwrap();
    let r = ell["radius"].as_f64().unwrap();
    ell["radius"] = Value::from(r / 10.0);
    ell["validity"] = Value::from("nonlinear");
    let p = dir.join("tampered.json");
    std::fs::write(&p, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    p
}

#[test]
fn straight_box_passes_and_the_ellipsoid_is_not_beaten() {
    let c = cert(STRAIGHT_06);
    let o = run(&[
        "falsify", "--cert", &c, "--trials", "20", "--t-end", "60", "--json", "--quiet",
    ]);
    assert_eq!(code(&o), 0, "stderr: {}", stderr(&o));
    let v = json_of(&o);
    assert_eq!(v["pass"], true);
    assert_eq!(v["config"]["trials"], 20);
    assert_eq!(v["config"]["rtol"], 1e-9);
    let certs = v["certificates"].as_array().unwrap();
    assert_eq!(certs.len(), 2);
    let ell = certs.iter().find(|c| c["method"] == "ellipsoid").unwrap();
    assert_eq!(ell["validity"], "local");
    let ratio = ell["ratios"]["norm"].as_f64().unwrap();
    let found = ell["found"]["norm"]["value"].as_f64().unwrap();
    let radius = ell["certified"]["norm_bound"].as_f64().unwrap();
    assert!(ratio >= 1.0, "certified / found = {ratio}");
    assert!((ratio - radius / found).abs() < 1e-12);
    // The adversaries reach the resonance: well above the constant-slip equilibrium (~0.1).
    assert!(found > 0.3, "found |e| = {found}");
    // The nonlinear e1 leaves the E0 e1 bound: reported as a local excursion, not a failure.
    assert_eq!(ell["verdict"], "local-excursions");
    let ex = ell["excursions"].as_array().unwrap();
    assert!(ex
        .iter()
        .any(|x| x["claim"] == "e1" && x["allowed"] == true));
    // Lemma 1 of this box is not admissible: no bound, nothing broken.
    let l1 = certs.iter().find(|c| c["method"] == "lemma1").unwrap();
    assert_eq!(l1["verdict"], "held");
    assert!(l1["ratios"]["norm"].is_null());
}

#[test]
fn human_summary_names_bounds_ratios_and_verdict() {
    let c = cert(STRAIGHT_06);
    let o = run(&["falsify", "--cert", &c, "--trials", "10", "--t-end", "30"]);
    assert_eq!(code(&o), 0, "stderr: {}", stderr(&o));
    let s = stdout(&o);
    assert!(
        s.contains("certificate 2/2: ellipsoid (validity local"),
        "{s}"
    );
    assert!(s.contains("tightness certified/found: |e| "), "{s}");
    assert!(
        s.contains("outside the LOCAL bound (allowed: validity local)"),
        "{s}"
    );
    assert!(s.contains("rtol = atol = 1e-9"), "{s}");
    assert!(
        s.trim_end()
            .ends_with("PASS (no binding certified bound broken)"),
        "{s}"
    );
    // No terminal: the progress bar hides itself.
    assert!(stderr(&o).is_empty(), "stderr: {}", stderr(&o));
}

#[test]
fn same_seed_same_json() {
    let c = cert(STRAIGHT_06);
    let args = [
        "falsify", "--cert", &c, "--trials", "8", "--t-end", "20", "--seed", "5", "--json",
    ];
    let a = run(&args);
    let b = run(&args);
    assert_eq!(code(&a), 0);
    assert_eq!(stdout(&a), stdout(&b));
}

#[test]
fn tampered_nonlinear_certificate_fails_with_exit_1() {
    let d = tmp("falsify-tampered");
    let p = tampered(&d);
    let ps = p.display().to_string();
    let o = run(&["falsify", "--cert", &ps, "--trials", "10", "--t-end", "20"]);
    assert_eq!(code(&o), 1, "stdout: {}", stdout(&o));
    let s = stdout(&o);
    assert!(
        s.contains("BROKEN: |e(t)| <= certified norm bound: trial "),
        "{s}"
    );
    assert!(s.contains("FAIL"), "{s}");
    let o = run(&[
        "falsify", "--cert", &ps, "--trials", "10", "--t-end", "20", "--json",
    ]);
    assert_eq!(code(&o), 1);
    let v = json_of(&o);
    assert_eq!(v["pass"], false);
    let ell = &v["certificates"][1];
    assert_eq!(ell["verdict"], "broken");
    let norm = ell["excursions"]
        .as_array()
        .unwrap()
        .iter()
        .find(|x| x["claim"] == "norm")
        .expect("norm bound broken");
    assert!(norm["value"].as_f64().unwrap() > norm["bound"].as_f64().unwrap());
    assert_eq!(norm["allowed"], false);
    assert!(norm["t"].as_f64().is_some() && norm["trial"].as_u64().is_some());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_inputs_exit_2_with_one_line() {
    let c = cert(STRAIGHT_06);
    assert_bad_input(
        &run(&["falsify", "--cert", &c, "--trials", "0"]),
        "trials = 0 violates the rule 1 <= trials <= 1000000",
    );
    assert_bad_input(
        &run(&["falsify", "--cert", &c, "--trials", "2000000"]),
        "trials = 2000000 violates the rule 1 <= trials <= 1000000",
    );
    assert_bad_input(
        &run(&["falsify", "--cert", &c, "--t-end", "0"]),
        "t_end = 0 violates the rule t_end > 0",
    );
    assert_bad_input(
        &run(&["falsify", "--cert", &c, "--t-end", "-3"]),
        "t_end = -3 violates the rule t_end > 0",
    );
    assert_bad_input(
        &run(&["falsify", "--cert", &c, "--t-end", "inf"]),
        "t_end = inf violates the rule t_end > 0",
    );
    assert_bad_input(
        &run(&["falsify", "--cert", "/nonexistent/cert.json"]),
        "cannot read /nonexistent/cert.json",
    );
    assert_bad_input(
        &run(&["falsify", "--cert", &c, "--trials", "x"]),
        "--trials",
    );
    let d = tmp("falsify-bad");
    let p = d.join("bad.json");
    std::fs::write(&p, "{not json").unwrap();
    assert_bad_input(
        &run(&["falsify", "--cert", &p.display().to_string()]),
        "malformed certificate",
    );
    // A certificate whose P is not positive definite.
    let text = std::fs::read_to_string(cert("e0-lemma1-sim5-box.json")).unwrap();
    let mut v: Value = serde_json::from_str(&text).unwrap();
    v["p"][0][0] = Value::from(-1.0);
    std::fs::write(&p, v.to_string()).unwrap();
    assert_bad_input(
        &run(&["falsify", "--cert", &p.display().to_string()]),
        "P is not positive definite",
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn help_says_falsify_does_not_verify() {
    let o = run(&["falsify", "--help"]);
    assert_eq!(code(&o), 0);
    let s = stdout(&o);
    assert!(s.contains("trusts the file: does not verify"), "{s}");
    assert!(
        s.contains("run `slipcert verify` for the exact check"),
        "{s}"
    );
}

/// Trajectories of the real (nonlinear) robot from the certified basin of the committed
/// E1 certificate, under admissible adversarial slip, stay inside every certified bound.
#[test]
fn nonlinear_certificate_holds_under_adversarial_slip() {
    let o = run(&[
        "falsify",
        "--cert",
        &cert("e1-both-straight-v0.6-msigma0.05.json"),
        "--trials",
        "40",
        "--t-end",
        "100",
        "--json",
    ]);
    assert_eq!(code(&o), 0, "{}{}", stdout(&o), stderr(&o));
    let v = json_of(&o);
    assert_eq!(v["pass"], Value::from(true), "{v}");
    let certs = v["certificates"].as_array().unwrap();
    assert_eq!(certs.len(), 2);
    for c in certs {
        assert_eq!(c["validity"], "nonlinear", "{c}");
        assert_eq!(c["verdict"], "held", "{c}");
    }
}

/// A shell file whose region R is shrunk to a tenth (everything else true): trajectories from
/// the small basin leave R under constant slip, falsify exits 1 and names the region claim.
#[test]
fn a_shell_certificate_whose_region_is_too_small_fails_with_the_region_claim() {
    let d = tmp("falsify-region");
    let text =
        std::fs::read_to_string(cert("shell-quadratic-straight-v0.6-msigma0.08.json")).unwrap();
    let mut v: Value = serde_json::from_str(&text).unwrap();
    for r in v["region"].as_array_mut().unwrap() {
        *r = Value::from(r.as_f64().unwrap() * 0.1);
    }
    let p = d.join("small-region.json");
    std::fs::write(&p, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let o = run(&[
        "falsify",
        "--cert",
        p.to_str().unwrap(),
        "--trials",
        "10",
        "--t-end",
        "40",
        "--json",
        "--quiet",
    ]);
    assert_eq!(code(&o), 1, "{}", stdout(&o));
    let v = json_of(&o);
    let c = &v["certificates"][0];
    assert_eq!(c["verdict"], "broken", "{c}");
    let claims: Vec<&str> = c["excursions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["claim"].as_str().unwrap())
        .collect();
    assert!(claims.contains(&"region"), "{claims:?}");
}
