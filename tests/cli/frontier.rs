//! `slipcert frontier --nonlinear`: the continuation in M_σ on the true dynamics, through the
//! real binary. The cases are capped (`--max 0.06` on the 0.6 m/s line: a few seconds) but
//! still beyond the E1 ellipsoid's reach, so a frontier that only reported its seed fails.

use serde_json::Value;

use crate::common::{assert_bad_input, code, run, stdout, tmp};

fn cert_m_sigma(path: &std::path::Path) -> f64 {
    let v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let c = v.get("certificates").map_or(&v, |c| &c[0]);
    assert_eq!(c["method"], "shell", "{c}");
    assert_eq!(c["validity"], "nonlinear", "{c}");
    c["box"]["m_sigma"].as_f64().unwrap()
}

/// Beyond E1: the E1 ellipsoid finds nothing at M_σ = 0.06 on the 0.6 m/s line, the walk from
/// its seed at 0.03 proves 0.06, and the written certificate is that one and passes `verify`.
#[test]
fn frontier_nonlinear_walks_past_e1_and_writes_what_verify_proves() {
    let e1 = run(&[
        "certify",
        "--mu",
        "0.6",
        "--mv",
        "0.6",
        "--momega",
        "0",
        "--msigma",
        "0.06",
        "--method",
        "ellipsoid",
        "--embedding",
        "e1",
    ]);
    assert_eq!(
        code(&e1),
        1,
        "E1 alone must not reach 0.06: {}",
        stdout(&e1)
    );
    let d = tmp("frontier-nonlinear");
    let out = d.join("shell.json");
    let o = run(&[
        "frontier",
        "--nonlinear",
        "--vref",
        "0.6",
        "--max",
        "0.06",
        "--json",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    let s = stdout(&o);
    assert_eq!(code(&o), 0, "{s}");
    let v: Value = serde_json::from_str(&s).unwrap();
    let f = &v["frontier"];
    assert_eq!(f["status"], "reached", "{f}");
    assert!(f["seed_m_sigma"].as_f64().unwrap() < 0.06, "{f}");
    let p = &f["proven"];
    assert_eq!(p["m_sigma"].as_f64(), Some(0.06), "{f}");
    assert_eq!(p["basis"], "quadratic", "{f}");
    assert!(f["stages"].as_array().unwrap().len() == 1, "{f}");
    assert_eq!(v["written"], true);
    assert_eq!(cert_m_sigma(&out), 0.06);
    let file: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let c = file.get("certificates").map_or(&file, |c| &c[0]);
    assert_eq!(c["radius"].as_f64(), p["radius"].as_f64());
    assert_eq!(c["alpha"].as_f64(), p["alpha"].as_f64());
    let ver = run(&["verify", out.to_str().unwrap()]);
    assert_eq!(code(&ver), 0, "{}", stdout(&ver));
}

/// A spent budget stops the walk below the target: the last proven M_σ is reported as "none
/// found beyond", never as "none exists", and the certificate written is that last one.
#[test]
fn a_spent_budget_is_none_found_beyond_and_the_last_proven_is_written() {
    let d = tmp("frontier-budget");
    let out = d.join("shell.json");
    let o = run(&[
        "frontier",
        "--nonlinear",
        "--vref",
        "0.6",
        "--max",
        "0.06",
        "--budget",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    let s = stdout(&o);
    assert_eq!(code(&o), 0, "{s}");
    assert!(s.contains("none found beyond M_σ = "), "{s}");
    assert!(s.contains("not a proof that none exists"), "{s}");
    assert!(s.contains("budget of 1 SDP solves spent"), "{s}");
    assert!(!s.contains("reached the upper end"), "{s}");
    let m = cert_m_sigma(&out);
    assert!(m < 0.06, "{m}");
    assert!(
        s.contains(&format!("proven (branch and bound) up to M_σ = {m:.6}")),
        "{s}"
    );
    let ver = run(&["verify", out.to_str().unwrap()]);
    assert_eq!(code(&ver), 0, "{}", stdout(&ver));
}

#[test]
fn frontier_nonlinear_bad_input_exits_2() {
    let o = run(&["frontier", "--nonlinear", "--vref", "0.6", "--budget", "0"]);
    assert_bad_input(&o, "--budget 0");
    let o = run(&["frontier", "--nonlinear", "--vref", "-0.6"]);
    assert_bad_input(&o, "--vref -0.6");
    let o = run(&["frontier", "--nonlinear", "--vref", "0.6", "--mu", "0.5"]);
    assert_bad_input(&o, "--mu");
    let o = run(&["frontier", "--budget", "3"]);
    assert_bad_input(&o, "required");
    // the sextic follows the quartic only (its z begins with the quartic's)
    for lift in ["lifted", "none"] {
        let o = run(&[
            "frontier",
            "--nonlinear",
            "--vref",
            "0.6",
            "--lift",
            lift,
            "--then",
            "sextic",
        ]);
        assert_bad_input(&o, "--then sextic");
    }
    let o = run(&["frontier", "--then", "sextic"]);
    assert_bad_input(&o, "required");
    let o = run(&["frontier", "--nonlinear", "--then", "quartic"]);
    assert_bad_input(&o, "--then");
}
