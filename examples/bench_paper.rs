//! Timing of `slipcert paper` (issue 10: the whole process under 1 s on this 2-core machine).
//!
//! The whole `slipcert paper --out-dir DIR` process (five simulations and I's second sinc
//! convention, 11 boxes certified, 6 ellipsoid and 2 shell certificates falsified, the
//! stability analysis per scenario, 33 figures, the report files): wall clock and the CPU
//! time of the child (user + system, from `/proc/self/stat`, Linux), `--runs N` runs (default
//! 5) after one warm-up, min and median; then once with `--reprove` (the three embedded
//! shell certificates re-proven by branch and bound). In process, [`reproduce`] with the
//! command's settings on all cores and on one thread (the work, without the figures and
//! files). Prints the load average first: on a shared machine quote medians with it.
//!
//! Run: `cargo build --release && cargo run --release --example bench_paper [-- --runs N]`.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use slipcert::analysis::paper::{reproduce, PaperConfig};
use slipcert::Sampling;

/// The CPU time (s) of this process's waited-for children so far (`cutime + cstime`).
fn children_cpu() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // the fields after the command name in parentheses (which may hold spaces)
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    // fields 16 and 17 of proc(5), the 14th and 15th after the state (field 3)
    let cutime: f64 = f.get(13)?.parse().ok()?;
    let cstime: f64 = f.get(14)?.parse().ok()?;
    // USER_HZ is 100 on every Linux configuration this runs on
    Some((cutime + cstime) / 100.0)
}

fn min_median(mut v: Vec<f64>) -> (f64, f64) {
    v.sort_by(f64::total_cmp);
    (v[0], v[v.len() / 2])
}

/// `runs` timed runs of the whole process after one warm-up: (wall, CPU) as (min, median).
fn whole_process(bin: &Path, args: &[&str], runs: usize) -> ((f64, f64), Option<(f64, f64)>) {
    let once = || {
        let cpu0 = children_cpu();
        let t = Instant::now();
        let o = Command::new(bin).args(args).output().expect("runs");
        let wall = t.elapsed().as_secs_f64();
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        (wall, cpu0.zip(children_cpu()).map(|(a, b)| b - a))
    };
    once();
    let (walls, cpus): (Vec<f64>, Vec<Option<f64>>) = (0..runs).map(|_| once()).unzip();
    let cpus: Option<Vec<f64>> = cpus.into_iter().collect();
    (min_median(walls), cpus.map(min_median))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let runs = match args.iter().position(|a| a == "--runs") {
        Some(i) => args
            .get(i + 1)
            .and_then(|n| n.parse::<usize>().ok())
            .filter(|&n| n >= 1)
            .expect("--runs N with N >= 1"),
        None => 5,
    };
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    let load: Vec<&str> = load.split_whitespace().take(3).collect();
    println!(
        "{} threads; load average {} (1, 5, 15 min)",
        rayon::current_num_threads(),
        load.join(" ")
    );

    let exe = std::env::current_exe().expect("the example's path");
    let bin = exe
        .parent()
        .and_then(Path::parent)
        .expect("target/release/examples")
        .join("slipcert");
    if bin.exists() {
        let dir = std::env::temp_dir().join(format!("bench_paper_{}", std::process::id()));
        let d = dir.to_str().expect("a UTF-8 temporary folder");
        let show = |what: &str, (wall, cpu): ((f64, f64), Option<(f64, f64)>), n: usize| {
            let cpu = cpu.map_or("CPU not readable".to_string(), |(min, med)| {
                format!("CPU min {min:.2} s, median {med:.2} s")
            });
            println!(
                "{what}: wall min {:.3} s, median {:.3} s; {cpu} ({n} run{})",
                wall.0,
                wall.1,
                if n == 1 { "" } else { "s" }
            );
        };
        show(
            "whole `slipcert paper` process",
            whole_process(&bin, &["paper", "--out-dir", d], runs),
            runs,
        );
        show(
            "whole `slipcert paper --reprove` process",
            whole_process(&bin, &["paper", "--reprove", "--out-dir", d], 1),
            1,
        );
        let _ = std::fs::remove_dir_all(&dir);
    } else {
        println!("(build the binary with `cargo build --release` to time the whole process)");
    }

    // The command's settings: the figures' 0.1 s grid and the window samples.
    let cfg = PaperConfig {
        sampling: Sampling {
            output_step: Some(0.1),
            keep_window_samples: true,
            ..Sampling::default()
        },
        reprove_shell: false,
    };
    let time = |n: usize, f: &dyn Fn()| {
        min_median(
            (0..n)
                .map(|_| {
                    let t = Instant::now();
                    f();
                    t.elapsed().as_secs_f64()
                })
                .collect(),
        )
    };
    let all = time(runs, &|| {
        std::hint::black_box(reproduce(&cfg).expect("the paper's settings are valid"));
    });
    let one_thread = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool");
    let one = time(runs, &|| {
        one_thread.install(|| {
            std::hint::black_box(reproduce(&cfg).expect("the paper's settings are valid"));
        })
    });
    println!(
        "in process, reproduce (no figures, no files): {} threads min {:.3} s, median {:.3} s; one thread min {:.3} s, median {:.3} s",
        rayon::current_num_threads(),
        all.0,
        all.1,
        one.0,
        one.1
    );
}
