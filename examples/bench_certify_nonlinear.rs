//! Whole-process timing of `slipcert certify --nonlinear` (shell certificates on the true
//! dynamics, every basis, export and re-verification included) on the paper's boxes:
//! simulation II's steady box (straight 0.6 m/s, |σ| ≤ 0.1), simulation V's box (straight
//! 0.3 m/s, |σ| ≤ 0.5) and the reference (18) box at |σ| ≤ 0.05 (issue 8's target). With
//! `--frontier`, also the full `frontier --nonlinear` walks on the 0.6 m/s line (to M_σ = 0.2)
//! and on the (18) box (to 0.05) — long runs (minutes).
//!
//! Each case runs the release binary next to this example (`cargo build --release` first) as
//! a child process, once per repetition, with the default options (`--shrink 1`: one round of
//! bound shrinking per basis, included in the time), and prints the median, least and largest
//! wall time, the median user CPU time of the child (Linux: from `/proc/self/stat`; "?"
//! elsewhere), the exit code and the lines that state the result (the best basis and its
//! bounds, or why none).
//!
//! Run: `cargo run --release --example bench_certify_nonlinear [-- --runs N] [--frontier]
//! [--only NAME]`.

use std::path::PathBuf;

/// User CPU seconds of this process's waited-for children so far (Linux `/proc/self/stat`,
/// field 16 `cutime`, in clock ticks of 1/100 s as on every Linux this runs on).
fn children_user_s() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = s.rsplit(')').next()?;
    let f: Vec<&str> = rest.split_whitespace().collect();
    // after the ")": field 3 is f[0], so cutime (field 16) is f[13]
    f.get(13)?.parse::<f64>().ok().map(|t| t / 100.0)
}
use std::process::Command;
use std::time::Instant;

fn binary() -> PathBuf {
    let exe = std::env::current_exe().expect("the example's path");
    // target/release/examples/<this> → target/release/slipcert
    let dir = exe
        .parent()
        .and_then(|d| d.parent())
        .expect("target/release");
    let bin = dir.join(format!("slipcert{}", std::env::consts::EXE_SUFFIX));
    assert!(
        bin.exists(),
        "{} missing: run `cargo build --release` first",
        bin.display()
    );
    bin
}

fn main() {
    let mut runs = 1usize;
    let mut frontier = false;
    let mut only: Option<String> = None;
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "--runs" => {
                runs = args
                    .get(i + 1)
                    .and_then(|a| a.parse().ok())
                    .filter(|&n| n >= 1)
                    .expect("--runs N (N >= 1)");
                i += 1;
            }
            "--frontier" => frontier = true,
            "--only" => {
                only = Some(args.get(i + 1).expect("--only NAME").clone());
                i += 1;
            }
            a => panic!("unknown argument {a}"),
        }
        i += 1;
    }
    let bin = binary();
    let straight = |v: &str, s: &str| -> Vec<String> {
        [
            "certify",
            "--nonlinear",
            "--mu",
            v,
            "--mv",
            v,
            "--momega",
            "0",
            "--msigma",
            s,
        ]
        .map(String::from)
        .to_vec()
    };
    let mut cases: Vec<(&str, Vec<String>)> = vec![
        ("II (0.6 m/s, |σ| ≤ 0.1)", straight("0.6", "0.1")),
        ("V (0.3 m/s, |σ| ≤ 0.5)", straight("0.3", "0.5")),
        (
            "(18) box, |σ| ≤ 0.05",
            ["certify", "--nonlinear", "--msigma", "0.05"]
                .map(String::from)
                .to_vec(),
        ),
    ];
    if frontier {
        cases.push((
            "frontier 0.6 m/s line to 0.2",
            [
                "frontier",
                "--nonlinear",
                "--vref",
                "0.6",
                "--max",
                "0.2",
                "--budget",
                "1000",
                "--quiet",
            ]
            .map(String::from)
            .to_vec(),
        ));
        cases.push((
            "frontier (18) box to 0.05",
            [
                "frontier",
                "--nonlinear",
                "--max",
                "0.05",
                "--budget",
                "1000",
                "--quiet",
            ]
            .map(String::from)
            .to_vec(),
        ));
    }
    if let Ok(l) = std::fs::read_to_string("/proc/loadavg") {
        println!(
            "load average (1, 5, 15 min): {}",
            l.split_whitespace().take(3).collect::<Vec<_>>().join(", ")
        );
    }
    println!(
        "whole-process timing of {} ({} run{} per case)",
        bin.display(),
        runs,
        if runs == 1 { "" } else { "s" }
    );
    for (name, args) in &cases {
        if only.as_deref().is_some_and(|o| !name.contains(o)) {
            continue;
        }
        let mut times = Vec::new();
        let mut users = Vec::new();
        let mut last = None;
        for _ in 0..runs {
            let u0 = children_user_s();
            let t = Instant::now();
            let out = Command::new(&bin)
                .args(args)
                .output()
                .expect("run slipcert");
            times.push(t.elapsed().as_secs_f64());
            if let (Some(a), Some(b)) = (u0, children_user_s()) {
                users.push(b - a);
            }
            last = Some(out);
        }
        users.sort_by(f64::total_cmp);
        let user = users
            .get(users.len() / 2)
            .map_or("?".to_string(), |u| format!("{u:.1} s"));
        let out = last.expect("at least one run");
        times.sort_by(f64::total_cmp);
        println!(
            "{name}: median {:.1} s wall (min {:.1}, max {:.1}), user CPU {user}, exit {:?} — slipcert {}",
            times[times.len() / 2],
            times[0],
            times[times.len() - 1],
            out.status.code(),
            args.join(" ")
        );
        let text = String::from_utf8_lossy(&out.stdout);
        for l in text.lines().filter(|l| {
            let t = l.trim_start();
            t.starts_with("quartic")
                || t.starts_with("trig")
                || t.starts_with("lifted")
                || t.starts_with("quadratic")
                || t.starts_with("proven")
                || t.starts_with("bound")
                || t.starts_with("none found")
                || t.starts_with("reached")
                || t.starts_with("walk")
                || t.starts_with("no M_σ")
        }) {
            println!("    {}", l.trim_start());
        }
    }
}
