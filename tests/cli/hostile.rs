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
        "trials = -1 violates the rule 1 <= trials <= 1000000",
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
            &format!("{name} = 1e308 violates the rule: 0 or magnitude in [1e-20, 1e6]"),
        );
    }
    refused(
        &["frontier", "--max", "1e308"],
        "--max = 1e308 violates the rule: 0 or magnitude in [1e-20, 1e6]",
    );
    refused(
        &["certify", "--msigma", "1e-300", "--method", "ellipsoid"],
        "m_sigma = 1e-300 violates the rule",
    );
}

/// Issue 10: the straight-line E0 ellipsoid search said "none found" for M_σ ≤ 1e-10 (1e-20
/// is the smallest M_σ the CLI takes).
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
        "1e-20",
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
/// The pipe's reader is closed before the child starts, so its first write fails for sure
/// (the test cannot pass by the child writing before the reader is gone).
#[test]
fn a_closed_stdout_ends_quietly() {
    use std::process::{Command, Stdio};
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader); // the reader is gone before the first line
    let o = Command::new(env!("CARGO_BIN_EXE_slipcert"))
        .args(["verify", SIM5])
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !err.contains("panicked") && !err.contains("Broken pipe"),
        "{err}"
    );
    assert_eq!(o.status.code(), Some(0), "{err}");
}

/// One case of the committed hostile corpus (tests/data/bad-certificates/manifest.json,
/// written by its generate.py from the committed certificates).
#[derive(serde::Deserialize)]
struct Case {
    file: String,
    exit: i32,
    reason: String,
    what: String,
}

/// The time bound per file (generous: the slowest measured is about 0.2 s on 2 busy cores;
/// the target is 1 s).
const PER_FILE: Duration = Duration::from_secs(2);

/// Runs `verify` on `path`; checks exit code, the one-line reason and the time bound.
/// Returns the time taken.
fn check_verify(path: &str, exit: i32, reason: &str, what: &str) -> Duration {
    let t = Instant::now();
    let o = run(&["verify", path]);
    let took = t.elapsed();
    let (out, err) = (stdout(&o), stderr(&o));
    assert_eq!(code(&o), exit, "{path} ({what}): {out}{err}");
    let line = match exit {
        0 => out.lines().last().unwrap_or("").to_string(),
        1 => out
            .lines()
            .find(|l| l.starts_with("FAIL"))
            .unwrap_or("")
            .to_string(),
        _ => {
            assert_eq!(err.trim_end().lines().count(), 1, "{path}: {err:?}");
            assert!(out.is_empty(), "{path}: stdout {out:?}");
            err.trim_end().to_string()
        }
    };
    assert!(
        line.contains(reason),
        "{path} ({what}): {line:?} lacks {reason:?}"
    );
    if exit != 2 {
        assert!(err.is_empty(), "{path}: stderr {err:?}");
    }
    assert!(took < PER_FILE, "{path} ({what}) took {took:?}");
    took
}

/// Issue 10, item 2: every claim key of every method tampered false (exit 1) and true
/// (exit 0), sets, duplicate keys, non-UTF-8, deep nesting, future schemas, the stall
/// (exit 2); each file's exit code, one-line reason and time.
#[test]
fn bad_certificate_corpus() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/bad-certificates");
    let cases: Vec<Case> =
        serde_json::from_str(&std::fs::read_to_string(format!("{dir}/manifest.json")).unwrap())
            .unwrap();
    assert!(cases.len() >= 40, "{} cases", cases.len());
    for prefix in [
        "lemma1-e0",
        "lemma1-e1",
        "ellipsoid-e0",
        "ellipsoid-e1",
        "infeasibility",
        "shell",
        "set-",
    ] {
        for exit in [0, 1] {
            assert!(
                cases
                    .iter()
                    .any(|c| c.file.starts_with(prefix) && c.exit == exit),
                "no {prefix} case with exit {exit}"
            );
        }
    }
    // every file of the folder is a case (a stale file from an older generator fails here)
    let listed: std::collections::BTreeSet<_> = cases.iter().map(|c| c.file.clone()).collect();
    for f in crate::common::listing(std::path::Path::new(dir)) {
        if !["generate.py", "manifest.json"].contains(&f.as_str()) {
            assert!(listed.contains(&f), "{f} is not in the manifest");
        }
    }
    let mut worst = (Duration::ZERO, String::new());
    for c in &cases {
        let took = check_verify(&format!("{dir}/{}", c.file), c.exit, &c.reason, &c.what);
        if took > worst.0 {
            worst = (took, c.file.clone());
        }
    }
    eprintln!(
        "bad-certificate corpus: {} files, slowest {:?} ({})",
        cases.len(),
        worst.0,
        worst.1
    );
}

/// Issue 10: the shell certificates the fuzzer found slow (fuzz/findings/, stated budget 2M
/// cells, refused now) at the largest budget `verify` grants: answered with exit 1 within the
/// time bound — the thin shell refuted at a point, the other's face proof out of budget.
#[test]
fn fuzz_findings_at_the_cell_cap_are_answered() {
    let dir = tmp("hostile-fuzz-cap");
    let cap = slipcert::certificate::format::MAX_VERIFY_CELLS;
    for (file, reason) in [
        (
            "shell-p22-1e17-verify-13s.json",
            "refuted (violated at a point",
        ),
        ("shell-slow-24s.json", "not verified (budget)"),
    ] {
        let src = concat!(env!("CARGO_MANIFEST_DIR"), "/fuzz/findings/");
        let text = std::fs::read_to_string(format!("{src}{file}")).unwrap();
        assert!(text.contains("\"verify_max_cells\":2000000"), "{file}");
        let capped = text.replace(
            "\"verify_max_cells\":2000000",
            &format!("\"verify_max_cells\":{cap}"),
        );
        let path = dir.join(file);
        std::fs::write(&path, capped).unwrap();
        let took = check_verify(path.to_str().unwrap(), 1, reason, file);
        eprintln!("{file} at {cap} cells: {took:?}");
    }
}

/// Issue 10: the whole file was read whatever its size; now at most 4 MiB (files too large
/// to commit, made here).
#[test]
fn huge_and_endless_certificate_files_are_cut_at_the_read_limit() {
    let dir = tmp("hostile-huge");
    let huge = dir.join("huge.json");
    let limit = slipcert::certificate::format::MAX_FILE_BYTES as usize;
    std::fs::write(&huge, vec![b' '; limit + 1]).unwrap();
    check_verify(
        huge.to_str().unwrap(),
        2,
        "larger than 4194304 bytes",
        "4 MiB + 1 of spaces",
    );
    check_verify(
        "/dev/zero",
        2,
        "larger than 4194304 bytes",
        "an endless device",
    );
    check_verify(dir.to_str().unwrap(), 2, "it is a folder", "a folder");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The committed corpus is what its generator makes from today's committed certificates
/// (so it tracks the schema and the certificates: regenerate with
/// `python3 tests/data/bad-certificates/generate.py` after either changes). Needs `python3`;
/// without one it says so and checks nothing.
#[test]
fn bad_certificate_corpus_is_what_its_generator_makes() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/bad-certificates");
    let out = tmp("corpus-regenerated");
    let made = std::process::Command::new("python3")
        .arg(format!("{dir}/generate.py"))
        .arg(&out)
        .output();
    let Ok(made) = made else {
        eprintln!("no python3: the corpus was not regenerated");
        return;
    };
    assert!(
        made.status.success(),
        "{}",
        String::from_utf8_lossy(&made.stderr)
    );
    let committed = crate::common::listing(std::path::Path::new(dir));
    let fresh = crate::common::listing(&out);
    assert_eq!(
        committed
            .iter()
            .filter(|f| *f != "generate.py")
            .collect::<Vec<_>>(),
        fresh.iter().collect::<Vec<_>>(),
        "the corpus files differ from the generator's: regenerate it"
    );
    for f in &fresh {
        let a = std::fs::read(format!("{dir}/{f}")).unwrap();
        let b = std::fs::read(out.join(f)).unwrap();
        assert!(
            a == b,
            "{f} differs from the generator's output: regenerate the corpus"
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// Found while hardening: `equilibrium --vref 1000 --sigma 0.5` integrated 10⁷ stiff steps
/// (21 s on a loaded machine) and then failed with the ODE's message printed twice. That run
/// now stops at its spin-away (t = 0.5 s); a stiff run that neither settles nor diverges
/// (`--sigma 0.01`: 10⁷ steps without the budget) has a step budget and says "undecided"
/// (exit 0: the linear analysis stands); the ODE options' rule names its number in exponent
/// form.
#[test]
fn a_stiff_equilibrium_run_is_undecided_quickly_and_ode_messages_are_said_once() {
    let t = Instant::now();
    let o = run(&["equilibrium", "--vref", "1000", "--sigma", "0.01"]);
    let took = t.elapsed();
    assert_eq!(code(&o), 0, "{}{}", stdout(&o), stderr(&o));
    assert!(stdout(&o).contains("undecided: the run spent its 1000000 integrator steps"));
    let o = run(&["equilibrium", "--vref", "1000", "--sigma", "0.5"]);
    assert_eq!(code(&o), 0, "{}{}", stdout(&o), stderr(&o));
    assert!(stdout(&o).contains("spins away"), "{}", stdout(&o));
    assert!(took < Duration::from_secs(5), "took {took:?}");
    let o = run(&["simulate", "--rtol", "1e-300"]);
    assert_bad_input(&o, "rtol must be finite and > 10·f64::EPSILON (got 1e-300)");
    assert_eq!(
        stderr(&o).matches("rtol must be").count(),
        1,
        "{}",
        stderr(&o)
    );
}
