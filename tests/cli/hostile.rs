//! Issue 10, through the real binary: hostile arguments get exit 2 and one line naming the
//! value and the rule — before any work (each case is timed) — and a closed stdout ends the
//! run quietly.

use std::time::{Duration, Instant};

use crate::common::{assert_bad_input, code, run, stderr, stdout, tmp};

const SIM5: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/certificates/e0-lemma1-sim5-box.json"
);

/// Runs `args`, asserts the bad-input contract with `needle`, and that it took < 5 s.
fn refused(args: &[&str], needle: &str) {
    let t = Instant::now();
    let o = run(args);
    let took = t.elapsed();
    assert_bad_input(&o, needle);
    assert!(took < Duration::from_secs(5), "{args:?} took {took:?}");
}

/// Issue 10: "unexpected argument '-1' found" named no rule.
#[test]
fn negative_max_tol_trials_seed_name_the_rule() {
    refused(
        &["frontier", "--max", "-1"],
        "-1 violates the rule: a finite number > 0",
    );
    refused(
        &["frontier", "--tol", "-1"],
        "-1 violates the rule: a finite number > 0",
    );
    refused(
        &["falsify", "--cert", SIM5, "--trials", "-1"],
        "-1 violates the rule: an integer ≥ 1",
    );
    refused(
        &["falsify", "--cert", SIM5, "--seed", "-1"],
        "-1 violates the rule: an integer in 0..=18446744073709551615",
    );
}

/// Issue 10: `verify` without FILE printed a cut message (its first line only).
#[test]
fn verify_without_file_names_the_missing_argument() {
    refused(&["verify"], "required arguments were not provided: <FILE>");
}

/// Issue 10: capacity-overflow panic, a 16 TB allocation, several GB of slip pieces, a
/// 20 s+ sinusoid, an unbounded falsify run: each size is checked before work.
#[test]
fn sizes_that_scale_time_or_memory_are_checked_before_work() {
    let dir = tmp("hostile-sizes");
    let csv = dir.join("x.csv");
    let csv = csv.to_str().unwrap();
    refused(
        &["simulate", "--csv-step", "1e-300", "--csv", csv],
        "t_end / csv-step = 7.999999999999999e302 violates the rule the number of output samples ≤ 1e6",
    );
    assert!(!std::path::Path::new(csv).exists());
    refused(
        &["simulate", "--t-end", "1e12"],
        "t_end = 1e12 violates the rule t_end (s) ≤ 1e4",
    );
    refused(
        &["simulate", "--slip", "random:0.1,1e-300,5"],
        "violates the rule the number of random slip pieces ≤ 1e5",
    );
    refused(
        &["simulate", "--slip", "sin:1,1e300"],
        "violates the rule the number of slip periods ≤ 1e5",
    );
    refused(
        &["falsify", "--cert", SIM5, "--t-end", "1e12"],
        "--t-end = 1e12 violates the rule t_end (s) ≤ 1e4",
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 10: "constraint 6: coefficient NaN is not finite" named no input.
#[test]
fn absurd_magnitudes_of_gains_and_box_name_the_value() {
    for (flag, name) in [
        ("--mv", "m_v"),
        ("--msigma", "m_sigma"),
        ("--momega", "m_omega"),
    ] {
        refused(
            &["certify", flag, "1e308"],
            &format!("{name} = 1e308 violates the rule: 0 or magnitude in [1e-9, 1e6]"),
        );
    }
    refused(
        &["frontier", "--max", "1e308"],
        "--max = 1e308 violates the rule: 0 or magnitude in [1e-9, 1e6]",
    );
    refused(
        &["certify", "--msigma", "1e-300", "--method", "ellipsoid"],
        "m_sigma = 1e-300 violates the rule",
    );
}

/// Issue 10: the straight-line E0 ellipsoid search said "none found" for M_σ ≤ 1e-10.
#[test]
fn tiny_slip_gets_an_ellipsoid_that_verifies() {
    let dir = tmp("hostile-tiny");
    let out = dir.join("tiny.json");
    let o = run(&[
        "certify",
        "--mu",
        "0.6",
        "--mv",
        "0.6",
        "--momega",
        "0",
        "--msigma",
        "1e-9",
        "--method",
        "ellipsoid",
        "--reproducible",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}{}", stdout(&o), stderr(&o));
    let v = run(&["verify", out.to_str().unwrap()]);
    assert_eq!(code(&v), 0, "{}", stdout(&v));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 10: `slipcert paper | head -1` panicked "failed printing to stdout: Broken pipe".
#[test]
fn a_closed_stdout_ends_quietly() {
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_slipcert"))
        .args(["verify", SIM5])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader is gone before the first line
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !err.contains("panicked") && !err.contains("Broken pipe"),
        "{err}"
    );
    assert_eq!(o.status.code(), Some(0), "{err}");
}
