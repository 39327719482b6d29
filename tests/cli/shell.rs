//! Shell certificates (`"method": "shell"`, docs/math.md §9) through the real binary: the
//! committed one re-verifies and survives falsification, tampered copies fail `verify` with
//! exit 1, a malformed one exits 2, and `certify --nonlinear` runs end to end.

use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::common::{code, run, stdout, tmp};

fn committed() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("certificates/shell-quadratic-straight-v0.6-msigma0.08.json")
}

fn load() -> Value {
    serde_json::from_str(&std::fs::read_to_string(committed()).unwrap()).unwrap()
}

fn write(dir: &Path, name: &str, v: &Value) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, serde_json::to_string_pretty(v).unwrap()).unwrap();
    p
}

fn scale(v: &mut Value, f: f64) {
    *v = Value::from(v.as_f64().unwrap() * f);
}

#[test]
fn the_committed_shell_certificate_verifies_quickly() {
    let t = std::time::Instant::now();
    let o = run(&["verify", committed().to_str().unwrap()]);
    let s = stdout(&o);
    assert_eq!(code(&o), 0, "{s}");
    assert!(s.contains("proven on"), "{s}");
    assert!(
        t.elapsed().as_secs_f64() < 5.0,
        "verify took {:?}",
        t.elapsed()
    );
}

#[test]
fn tampered_shell_certificates_fail_verify_with_exit_1() {
    let d = tmp("shell-tamper");
    type Edit = fn(&mut Value);
    let cases: Vec<(&str, Edit, &str)> = vec![
        ("alpha", |v| scale(&mut v["alpha"], 3.0), "psi"),
        ("p-entry", |v| scale(&mut v["p"][1][1], 0.8), ""),
        (
            "p-asym",
            |v| scale(&mut v["p"][0][1], 1.5),
            "P is symmetric",
        ),
        ("gamma", |v| scale(&mut v["gamma_b"], 1.5), "boundary of R"),
        (
            "region",
            |v| scale(&mut v["region"][1], 0.5),
            "boundary of R",
        ),
        ("radius", |v| scale(&mut v["radius"], 0.9), "radius"),
        (
            "component",
            |v| scale(&mut v["component_bounds"][2], 0.9),
            "component_bounds[2]",
        ),
        ("box", |v| scale(&mut v["box"]["m_sigma"], 1.5), "w_bar"),
        (
            "negative",
            |v| v["component_bounds"][0] = Value::from(-1.0),
            "bounds ≥ 0",
        ),
        (
            "budget",
            |v| v["proof"]["verify_max_cells"] = Value::from(10),
            "budget",
        ),
    ];
    for (name, edit, needle) in cases {
        let mut v = load();
        edit(&mut v);
        let p = write(&d, &format!("{name}.json"), &v);
        let o = run(&["verify", p.to_str().unwrap()]);
        let s = stdout(&o);
        assert_eq!(code(&o), 1, "{name}: {s}");
        let failed: Vec<&str> = s.lines().filter(|l| l.starts_with("FAIL")).collect();
        assert!(
            failed.iter().any(|l| l.contains(needle)),
            "{name}: no failed check mentions {needle:?}: {failed:?}"
        );
    }
}

#[test]
fn a_malformed_shell_certificate_exits_2() {
    let d = tmp("shell-malformed");
    let mut v = load();
    v["p"].as_array_mut().unwrap().pop();
    let p = write(&d, "short-p.json", &v);
    let o = run(&["verify", p.to_str().unwrap()]);
    assert_eq!(code(&o), 2, "{}", stdout(&o));
}

#[test]
fn falsify_runs_on_a_shell_certificate() {
    let o = run(&[
        "falsify",
        "--cert",
        committed().to_str().unwrap(),
        "--trials",
        "30",
        "--t-end",
        "40",
        "--quiet",
        "--json",
    ]);
    let s = stdout(&o);
    assert_eq!(code(&o), 0, "{s}");
    let v: Value = serde_json::from_str(&s).unwrap();
    let c = &v["certificates"][0];
    assert_eq!(c["method"], "shell");
    assert_eq!(c["embedding"], "none");
    assert_eq!(c["certified"]["basin"]["kind"], "shell");
    assert_eq!(c["verdict"], "held");
}

#[test]
fn certify_nonlinear_reports_every_basis_and_writes_a_certificate_that_verifies() {
    let d = tmp("shell-certify");
    let out = d.join("shell.json");
    let o = run(&[
        "certify",
        "--nonlinear",
        "--mu",
        "0.6",
        "--mv",
        "0.6",
        "--momega",
        "0",
        "--msigma",
        "0.05",
        "--reproducible",
        "--out",
        out.to_str().unwrap(),
    ]);
    let s = stdout(&o);
    assert_eq!(code(&o), 0, "{s}");
    for b in ["quartic", "trig", "lifted", "quadratic"] {
        assert!(s.lines().any(|l| l.trim_start().starts_with(b)), "{b}: {s}");
    }
    assert!(s.contains("certified: ‖e‖ ≤"), "{s}");
    let o = run(&["verify", out.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", stdout(&o));
}

/// IV's box (0.6 m/s, M_σ = 1: the robot spins away): every basis is "none found" (never "none
/// exists"), the answer is no (exit 1), nothing claims a bound, and the text points to the
/// frontier's sextic class. ≈ 6 s.
#[test]
fn certify_nonlinear_on_ivs_box_finds_nothing_and_says_where_to_look_next() {
    let o = run(&[
        "certify",
        "--nonlinear",
        "--mu",
        "0.6",
        "--mv",
        "0.6",
        "--momega",
        "0",
        "--msigma",
        "1",
    ]);
    let s = stdout(&o);
    assert_eq!(code(&o), 1, "{s}");
    for b in ["quartic", "trig", "lifted", "quadratic"] {
        assert!(
            s.lines().any(|l| l.trim_start().starts_with(b)
                && l.contains("none found (not a proof that none exists)")),
            "{b}: {s}"
        );
    }
    assert!(!s.contains("certified"), "{s}");
    assert!(
        s.contains("frontier --nonlinear") && s.contains("sextic"),
        "{s}"
    );
}

/// Where the quadratic homotopy stalls below the box (0.6 m/s line: at M_σ ≈ 0.112 < 0.12), the
/// richer bases continue from its last proven V to the box, as `frontier --nonlinear` does: the
/// quadratic is "none found beyond" its stall point (never "none exists"), a richer basis is
/// certified at the box itself, and that certificate is the one written and it verifies. Before
/// the richer attempts continued, every basis reported the quadratic's stall (exit 1). ≈ 15 s:
/// the smallest straight box found where the quadratic stalls and a richer class gets there.
#[test]
fn certify_nonlinear_continues_in_a_richer_basis_where_the_quadratic_stalls() {
    let d = tmp("shell-certify-lift");
    let out = d.join("shell.json");
    let o = run(&[
        "certify",
        "--nonlinear",
        "--mu",
        "0.6",
        "--mv",
        "0.6",
        "--momega",
        "0",
        "--msigma",
        "0.12",
        "--json",
        "--reproducible",
        "--out",
        out.to_str().unwrap(),
    ]);
    let s = stdout(&o);
    assert_eq!(code(&o), 0, "{s}");
    let v: Value = serde_json::from_str(&s).unwrap();
    let kinds = v["kinds"].as_array().unwrap();
    let kind = |b: &str| kinds.iter().find(|k| k["basis"] == b).unwrap();
    let q = kind("quadratic");
    assert_eq!(q["status"], "none_found", "{q}");
    let r = q["reason"].as_str().unwrap();
    let stall: f64 = r
        .strip_prefix("none found beyond M_σ = ")
        .and_then(|t| t.split_whitespace().next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("{r}"));
    assert!(stall > 0.05 && stall < 0.12, "{r}");
    let richer: Vec<_> = ["quartic", "lifted"]
        .into_iter()
        .filter(|b| kind(b)["status"] == "certified")
        .collect();
    assert!(!richer.is_empty(), "{s}");
    let file: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let c = file.get("certificates").map_or(&file, |c| &c[0]);
    assert_eq!(c["validity"], "nonlinear", "{c}");
    assert_eq!(c["box"]["m_sigma"].as_f64(), Some(0.12), "{c}");
    assert!(richer.contains(&c["basis"].as_str().unwrap()), "{c}");
    let ver = run(&["verify", out.to_str().unwrap()]);
    assert_eq!(code(&ver), 0, "{}", stdout(&ver));
}

/// Default options (`--shrink 1`, the wide-band shrink) on the 0.6 m/s line at M_σ = 0.05, where
/// the quadratic reaches the box: the quartic and the lifted basis are each shrunk from the
/// quadratic's V to a strictly smaller proven ‖e‖ bound (before, they were that V written in
/// their basis, the same bound), the quartic's is the best and the one written, and it verifies.
/// With `--shrink 0` the richer bases are reported as the quadratic's own V (not exported and
/// re-verified a second time) and the quadratic is written.
#[test]
fn certify_nonlinear_shrinks_the_richer_bases_by_default_and_reports_an_unshrunk_lift_as_such() {
    let d = tmp("shell-certify-shrink");
    let out = d.join("shell.json");
    let args = |extra: &[&'static str]| {
        let mut a = vec![
            "certify",
            "--nonlinear",
            "--mu",
            "0.6",
            "--mv",
            "0.6",
            "--momega",
            "0",
            "--msigma",
            "0.05",
            "--json",
            "--reproducible",
            "--out",
            out.to_str().unwrap(),
        ];
        a.extend_from_slice(extra);
        a
    };
    let o = run(&args(&[]));
    let s = stdout(&o);
    assert_eq!(code(&o), 0, "{s}");
    let v: Value = serde_json::from_str(&s).unwrap();
    let kinds = v["kinds"].as_array().unwrap();
    let radius = |b: &str| {
        let k = kinds.iter().find(|k| k["basis"] == b).unwrap();
        assert_eq!(k["status"], "certified", "{k}");
        k["radius"].as_f64().unwrap()
    };
    let (q, l, r4) = (radius("quadratic"), radius("lifted"), radius("quartic"));
    assert!(r4 < q && l < q, "quartic {r4}, lifted {l}, quadratic {q}");
    let basis_written = || {
        let f: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        f.get("certificates").map_or(&f, |c| &c[0])["basis"].clone()
    };
    assert_eq!(basis_written(), "quartic");
    let ver = run(&["verify", out.to_str().unwrap()]);
    assert_eq!(code(&ver), 0, "{}", stdout(&ver));

    let o = run(&args(&["--shrink", "0"]));
    let s = stdout(&o);
    assert_eq!(code(&o), 0, "{s}");
    let v: Value = serde_json::from_str(&s).unwrap();
    for k in v["kinds"].as_array().unwrap() {
        let want = match k["basis"].as_str().unwrap() {
            "quadratic" => "certified",
            "trig" => "none_found",
            _ => "same_as_quadratic",
        };
        assert_eq!(k["status"], want, "{k}");
    }
    assert_eq!(basis_written(), "quadratic");
    let ver = run(&["verify", out.to_str().unwrap()]);
    assert_eq!(code(&ver), 0, "{}", stdout(&ver));
}
