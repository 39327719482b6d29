//! Issue 10, item 4: the same input gives byte-identical output at 1, 2 and 8 threads — the
//! certificate JSON, the simulation CSV, the falsification report, the frontier and everything
//! `slipcert paper` writes (rayon's ordered collects; no result may depend on scheduling).

use std::process::Command;

use crate::common::tmp;

/// Runs `slipcert args` with `RAYON_NUM_THREADS = threads`; returns stdout and the bytes of
/// `file` (if given), asserting exit `code`.
fn output(threads: usize, args: &[&str], file: Option<&std::path::Path>, code: i32) -> Vec<u8> {
    if let Some(f) = file {
        let _ = std::fs::remove_file(f);
    }
    let o = Command::new(env!("CARGO_BIN_EXE_slipcert"))
        .args(args)
        .env("RAYON_NUM_THREADS", threads.to_string())
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(code),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let mut out = o.stdout;
    if let Some(f) = file {
        out.extend(std::fs::read(f).unwrap());
    }
    out
}

fn same_at_1_2_8(args: &[&str], file: Option<&std::path::Path>, code: i32) {
    let one = output(1, args, file, code);
    assert!(!one.is_empty(), "{args:?}: no output");
    for n in [2, 8] {
        assert!(
            output(n, args, file, code) == one,
            "{args:?}: {n} threads differ from 1"
        );
    }
}

#[test]
fn outputs_are_byte_identical_at_1_2_and_8_threads() {
    let dir = tmp("determinism");
    let cert = dir.join("c.json");
    let c = cert.to_str().unwrap();
    same_at_1_2_8(
        &[
            "certify",
            "--mu",
            "0.6",
            "--mv",
            "0.6",
            "--momega",
            "0",
            "--msigma",
            "0.05",
            "--embedding",
            "e1",
            "--method",
            "both",
            "--reproducible",
            "--out",
            c,
        ],
        Some(&cert),
        0,
    );
    let csv = dir.join("s.csv");
    same_at_1_2_8(
        &[
            "simulate",
            "--scenario",
            "II",
            "--t-end",
            "100",
            "--csv",
            csv.to_str().unwrap(),
        ],
        Some(&csv),
        0,
    );
    let both = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/certificates/e0-both-straight-v0.6-msigma0.1.json"
    );
    same_at_1_2_8(
        &[
            "falsify", "--cert", both, "--trials", "16", "--t-end", "50", "--json", "--quiet",
        ],
        None,
        0,
    );
    same_at_1_2_8(
        &[
            "frontier", "--mu", "0.6", "--mv", "0.6", "--momega", "0", "--msigma", "0.5", "--json",
        ],
        None,
        0,
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `slipcert paper` at 1, 2 and 8 threads: the same stdout and the same bytes in every file
/// it writes (report.json, table2.csv, the certificates, the 33 SVGs, report.html). Its
/// sections run in parallel with each other.
#[test]
fn paper_is_byte_identical_at_1_2_and_8_threads() {
    let dir = tmp("determinism-paper").join("out");
    let run = |threads: usize| {
        let _ = std::fs::remove_dir_all(&dir);
        let o = Command::new(env!("CARGO_BIN_EXE_slipcert"))
            .args(["paper", "--out-dir", dir.to_str().unwrap()])
            .env("RAYON_NUM_THREADS", threads.to_string())
            .output()
            .unwrap();
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let mut names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        let files: Vec<(String, Vec<u8>)> = names
            .into_iter()
            .map(|n| {
                let bytes = std::fs::read(dir.join(&n)).unwrap();
                (n, bytes)
            })
            .collect();
        (o.stdout, files)
    };
    let one = run(1);
    assert!(one.1.len() > 40, "{} files", one.1.len());
    for n in [2, 8] {
        let other = run(n);
        assert!(other.0 == one.0, "stdout at {n} threads differs from 1");
        assert_eq!(
            other.1.iter().map(|f| &f.0).collect::<Vec<_>>(),
            one.1.iter().map(|f| &f.0).collect::<Vec<_>>()
        );
        for (a, b) in one.1.iter().zip(&other.1) {
            assert!(a.1 == b.1, "{} at {n} threads differs from 1", a.0);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
