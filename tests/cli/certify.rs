//! `slipcert certify`, `verify` and `frontier` driven through the real binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_slipcert"))
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("run slipcert")
}

fn code(o: &Output) -> i32 {
    o.status.code().expect("exit code")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh temporary folder per test.
fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("slipcert-it-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

const SMALL_BOX: &[&str] = &[
    "--mu", "0.1", "--mv", "0.6", "--momega", "0.7", "--msigma", "0.1",
];

#[test]
fn paper_box_has_no_certificate_exit_1_with_evidence() {
    let o = run(&["certify", "--mv", "1.0425", "--json"]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["status"], "no_certificate");
    assert_eq!(v["evidence"]["solver_status"], "primal_infeasible");
    assert!(v["evidence"]["trace"].as_f64().unwrap() > 0.0);
}

#[test]
fn small_box_certificate_has_the_documented_keys_and_verifies() {
    let d = tmp("keys");
    let f = d.join("c.json");
    let mut args = vec!["certify", "--json", "--out", f.to_str().unwrap()];
    args.extend_from_slice(SMALL_BOX);
    let o = run(&args);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    for key in [
        "schema",
        "tool_version",
        "controller",
        "gains",
        "box",
        "embedding",
        "validity",
        "domain",
        "beta",
        "p",
        "c1",
        "c2",
        "c3",
        "c4",
        "rho",
        "delta",
        "delta_max",
        "admissible",
        "u_b",
        "basin_radius",
        "decay_rate",
        "vertices",
        "margins",
        "solver",
    ] {
        assert!(v.get(key).is_some(), "missing key {key}");
    }
    assert_eq!(v["schema"], "slipcert-certificate/2");
    assert_eq!(v["controller"], "fierro-lewis");
    assert_eq!(v["embedding"], "e0");
    assert_eq!(v["validity"], "local");
    assert_eq!(v["gains"]["k2"], 22.0);
    assert_eq!(v["box"]["m_sigma"], 0.1);
    assert_eq!(v["vertices"].as_array().unwrap().len(), 8);
    for k in ["status", "iterations", "solve_time_s"] {
        assert!(v["solver"].get(k).is_some(), "solver.{k}");
    }
    // the file and stdout hold the same certificate
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
    assert_eq!(file, v);
    let o = run(&["verify", f.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}{}", stdout(&o), stderr(&o));
    assert!(stdout(&o).contains("valid"));
}

#[test]
fn reproducible_output_is_byte_identical() {
    let d = tmp("repro");
    let (a, b) = (d.join("a.json"), d.join("b.json"));
    for f in [&a, &b] {
        let mut args = vec!["certify", "--reproducible", "--out", f.to_str().unwrap()];
        args.extend_from_slice(SMALL_BOX);
        assert_eq!(code(&run(&args)), 0);
    }
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

/// Edits one value of a certificate file through serde_json and returns the new path.
fn edited(
    src: &Path,
    dir: &Path,
    name: &str,
    edit: impl FnOnce(&mut serde_json::Value),
) -> PathBuf {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(src).unwrap()).unwrap();
    edit(&mut v);
    let p = dir.join(name);
    std::fs::write(&p, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    p
}

#[test]
fn verify_rejects_tampered_certificates_with_exit_1() {
    let d = tmp("tamper");
    let src = repo().join("certificates/e0-lemma1-mv0.6-msigma0.1.json");
    let cases: Vec<(PathBuf, &str)> = vec![
        (
            edited(&src, &d, "p.json", |v| {
                let x = v["p"][1][2].as_f64().unwrap();
                v["p"][1][2] = (x * 1.001).into();
            }),
            "P is symmetric",
        ),
        (
            edited(&src, &d, "c3.json", |v| {
                let x = v["c3"].as_f64().unwrap();
                v["c3"] = (x * 1.01).into();
            }),
            "LMI",
        ),
        (
            edited(&src, &d, "box.json", |v| {
                v["box"]["m_sigma"] = 0.2.into();
            }),
            "listed vertex matrices",
        ),
    ];
    for (path, what) in cases {
        let o = run(&["verify", path.to_str().unwrap()]);
        assert_eq!(
            code(&o),
            1,
            "{}: {}{}",
            path.display(),
            stdout(&o),
            stderr(&o)
        );
        let out = stdout(&o);
        assert!(out.contains("FAIL") && out.contains(what), "{what}: {out}");
        assert!(out.contains("INVALID"));
    }
}

#[test]
fn verify_malformed_files_exit_2_with_one_line() {
    let d = tmp("malformed");
    let src = repo().join("certificates/e0-lemma1-mv0.6-msigma0.1.json");
    let garbage = d.join("garbage.json");
    std::fs::write(&garbage, "{ not json").unwrap();
    let schema = edited(&src, &d, "schema.json", |v| {
        v["schema"] = "slipcert-certificate/99".into()
    });
    let missing = edited(&src, &d, "missing.json", |v| {
        v.as_object_mut().unwrap().remove("c3");
    });
    let badgain = edited(&src, &d, "gain.json", |v| v["gains"]["k1"] = (-1.0).into());
    let cases = [
        (d.join("does-not-exist.json"), "cannot read"),
        (garbage, "malformed certificate"),
        (schema, "unsupported schema"),
        (missing, "c3"),
        (badgain, "k1 = -1 violates the rule k1 > 0"),
    ];
    for (p, msg) in cases {
        let o = run(&["verify", p.to_str().unwrap()]);
        assert_eq!(code(&o), 2, "{}", p.display());
        let err = stderr(&o);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(msg), "{msg}: {err}");
        assert!(!err.contains("panicked"));
    }
}

#[test]
fn committed_certificates_verify() {
    let dir = repo().join("certificates");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "json") {
            let o = run(&["verify", p.to_str().unwrap()]);
            assert_eq!(code(&o), 0, "{}: {}", p.display(), stdout(&o));
            n += 1;
        }
    }
    assert!(n >= 4, "expected the committed certificates, found {n}");
}

#[test]
fn bad_certify_input_exits_2_with_one_line_and_writes_nothing() {
    let d = tmp("badinput");
    let out = d.join("never.json");
    let o_s = out.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["certify", "--k1", "0"],
            "k1 = 0 violates the rule k1 > 0",
        ),
        (
            vec!["certify", "--k3", "nan"],
            "k3 = NaN is not a finite number",
        ),
        (
            vec!["certify", "--mu", "0.7", "--mv", "0.6"],
            "0 < mu <= m_v",
        ),
        (
            vec!["certify", "--msigma", "-0.1"],
            "m_sigma = -0.1 violates the rule m_sigma >= 0",
        ),
        (
            vec!["certify", "--momega", "inf"],
            "m_omega = inf is not a finite number",
        ),
        (
            vec!["certify", "--beta", "1.5", "--out", o_s],
            "beta = 1.5 violates the rule 0 < beta < 1",
        ),
        (vec!["certify", "--frobnicate"], "--frobnicate"),
        (vec!["certify", "--k2", "lots"], "invalid value 'lots'"),
    ];
    for (args, msg) in cases {
        let o = run(&args);
        assert_eq!(code(&o), 2, "{args:?}");
        let err = stderr(&o);
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(msg), "{args:?}: {err}");
    }
    let mut args = vec!["certify", "--out", "/nonexistent-dir-slipcert/c.json"];
    args.extend_from_slice(SMALL_BOX);
    let o = run(&args);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("cannot write /nonexistent-dir-slipcert/c.json"));
    assert!(!out.exists());
    assert_eq!(
        std::fs::read_dir(&d).unwrap().count(),
        0,
        "nothing half-written"
    );
}

#[test]
fn schema_1_files_still_verify() {
    let f = repo().join("tests/data/schema1-lemma1-e0.json");
    let text = std::fs::read_to_string(&f).unwrap();
    assert!(text.contains("\"slipcert-certificate/1\""));
    let o = run(&["verify", f.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}{}", stdout(&o), stderr(&o));
}

#[test]
fn frontier_brackets_the_largest_m_sigma() {
    let o = run(&["frontier", "--json", "--tol", "1e-2"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let c = v["certified"].as_f64().unwrap();
    let r = v["refuted"].as_f64().unwrap();
    assert!(c < r && r - c <= 1e-2 && c > 0.4 && r < 0.7, "{v}");
}

/// The paper's full box has no E0 CQLF: `certify --out` writes the exactly checked Farkas
/// proof (exit 1: no certificate), `verify` accepts it (exit 0), and a tampered proof fails
/// (exit 1).
#[test]
fn infeasibility_proof_is_written_verified_and_tamper_evident() {
    let d = tmp("infeasible");
    let f = d.join("proof.json");
    let o = run(&[
        "certify",
        "--mv",
        "1.0425",
        "--reproducible",
        "--out",
        f.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(stdout(&o).contains("exact check: passed"), "{}", stdout(&o));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
    assert_eq!(v["method"], "lemma1-infeasibility");
    assert_eq!(v["domain"], "unbounded");
    assert_eq!(v["z"].as_array().unwrap().len(), 8);
    let o = run(&["verify", f.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}{}", stdout(&o), stderr(&o));
    assert!(stdout(&o).contains("Z_0 := Σ_j"), "{}", stdout(&o));
    // a multiplier made indefinite, a widened box, and a ray reduced to one vertex all fail
    let cases: Vec<(PathBuf, &str)> = vec![
        (
            edited(&f, &d, "neg.json", |v| v["z"][0][0][0] = (-1.0).into()),
            "Z_1 ⪰ 0",
        ),
        (
            edited(&f, &d, "box.json", |v| v["box"]["m_sigma"] = 0.1.into()),
            "listed vertex matrices",
        ),
        (
            edited(&f, &d, "one.json", |v| {
                for k in 1..8 {
                    v["z"][k] =
                        serde_json::json!([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]);
                }
            }),
            "Z_0",
        ),
    ];
    for (path, what) in cases {
        let o = run(&["verify", path.to_str().unwrap()]);
        assert_eq!(code(&o), 1, "{what}: {}{}", stdout(&o), stderr(&o));
        let out = stdout(&o);
        assert!(out.contains("FAIL") && out.contains(what), "{what}: {out}");
    }
}

/// The committed proof for the paper's full box (μ = 0.1, M_v = 1.0425, M_ω = 0.7, M_σ = 1)
/// is a `lemma1-infeasibility` certificate and verifies (with every other committed file in
/// `committed_certificates_verify`).
#[test]
fn committed_infeasibility_proof_for_the_paper_box_verifies() {
    let f = repo().join("certificates/e0-lemma1-infeasible-paper-box-msigma1.json");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
    assert_eq!(v["method"], "lemma1-infeasibility");
    assert_eq!(v["box"]["m_v"], 1.0425);
    assert_eq!(v["box"]["m_sigma"], 1.0);
    let o = run(&["verify", "--json", f.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}{}", stdout(&o), stderr(&o));
    let r: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(r["valid"], true);
}
