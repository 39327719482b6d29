//! Sharded sweeps: `--shard K/N --out FILE` and `slipcert merge` give byte for byte the
//! unsharded `--json` (stability-map, frontier --map), whatever the order of the files; the
//! example script for GNU parallel and Slurm arrays does the same; broken shard sets exit 2.

use std::path::Path;
use std::process::Command;

use crate::common::{assert_bad_input, code, run, stderr, stdout, tmp};

const STAB: [&str; 7] = ["stability-map", "--nv", "7", "--ns", "5", "--step", "1e-2"];
const FRONT: [&str; 14] = [
    "frontier",
    "--map",
    "--nmv",
    "3",
    "--nms",
    "3",
    "--max",
    "0.3",
    "--tol",
    "0.1",
    "--also",
    "ellipsoid-e0",
    "--target",
    "0.4",
];

fn ok(args: &[&str]) -> Vec<u8> {
    let o = run(args);
    assert_eq!(code(&o), 0, "{args:?}: {}", stderr(&o));
    o.stdout
}

fn shards(base: &[&str], n: usize, dir: &Path) -> Vec<String> {
    (1..=n)
        .map(|k| {
            let file = dir
                .join(format!("s{k}.jsonl"))
                .to_str()
                .unwrap()
                .to_string();
            let shard = format!("{k}/{n}");
            let mut a = base.to_vec();
            a.extend(["--quiet", "--shard", &shard, "--out", &file]);
            ok(&a);
            file
        })
        .collect()
}

#[test]
fn shard_and_merge_equal_the_unsharded_run_byte_for_byte() {
    let dir = tmp("shard-merge");
    for (base, n) in [(&STAB[..], 3), (&FRONT[..], 4)] {
        let mut full = base.to_vec();
        full.extend(["--json", "--quiet"]);
        let want = ok(&full);
        let mut files = shards(base, n, &dir);
        files.reverse();
        let mut m = vec!["merge"];
        m.extend(files.iter().map(String::as_str));
        m.push("--json");
        assert_eq!(ok(&m), want, "{base:?}");
        // the text output too
        m.pop();
        let mut text = base.to_vec();
        text.push("--quiet");
        assert_eq!(stdout(&run(&m)), stdout(&run(&text)));
        // a missing shard, a shard twice, shards of another run: exit 2, one line
        assert_bad_input(&run(&m[..m.len() - 1]), "is missing");
        let mut twice = m.clone();
        twice.push(m[1]);
        assert_bad_input(&run(&twice), "was already given by");
    }
    let a = shards(&STAB, 2, &dir);
    let other = dir.join("other.jsonl");
    ok(&[
        "stability-map",
        "--nv",
        "7",
        "--ns",
        "6",
        "--quiet",
        "--shard",
        "2/2",
        "--out",
        other.to_str().unwrap(),
    ]);
    assert_bad_input(
        &run(&["merge", &a[0], other.to_str().unwrap()]),
        "not a shard of the same run",
    );
    std::fs::write(dir.join("junk.jsonl"), "{\"hello\": 1}\n").unwrap();
    assert_bad_input(
        &run(&["merge", dir.join("junk.jsonl").to_str().unwrap()]),
        "not a shard header",
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_shard_flags_are_one_line_exit_2() {
    assert_bad_input(
        &run(&["stability-map", "--shard", "0/2", "--out", "x"]),
        "is not K/N",
    );
    assert_bad_input(
        &run(&["stability-map", "--shard", "3/2", "--out", "x"]),
        "is not K/N",
    );
    assert_bad_input(
        &run(&["stability-map", "--shard", "1/2"]),
        "--shard needs --out FILE",
    );
    assert_bad_input(
        &run(&["stability-map", "--out", "x"]),
        "--out needs --shard K/N",
    );
    assert_bad_input(
        &run(&[
            "frontier", "--map", "--shard", "1/2", "--out", "x", "--json",
        ]),
        "belong to slipcert merge",
    );
}

/// The documented script: Slurm array tasks (SLURM_ARRAY_TASK_ID set as Slurm sets it), its
/// merge step, and GNU parallel when it is installed (else it must say so and exit 2).
#[test]
fn the_example_script_runs_slurm_arrays_and_gnu_parallel() {
    let dir = tmp("shard-script");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/sharded_sweep.sh");
    let exe = env!("CARGO_BIN_EXE_slipcert");
    let mut full = STAB.to_vec();
    full.extend(["--json", "--quiet"]);
    let want = ok(&full);
    let sh = |args: &[&str], task: Option<usize>| {
        let mut c = Command::new("bash");
        c.arg(&script).args(args).env("SLIPCERT", exe);
        if let Some(k) = task {
            c.env("SLURM_ARRAY_TASK_ID", k.to_string())
                .env("SLURM_CPUS_PER_TASK", "1");
        }
        c.output().unwrap()
    };
    let slurm = dir.join("slurm");
    let s = slurm.to_str().unwrap();
    for k in 1..=3 {
        let mut a = vec!["slurm", "3", s, "--"];
        a.extend(STAB);
        let o = sh(&a, Some(k));
        assert_eq!(code(&o), 0, "{}", stderr(&o));
    }
    let o = sh(&["merge", s, "--json"], None);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert_eq!(o.stdout, want);
    // outside an array task the slurm mode refuses
    let mut a = vec!["slurm", "3", s, "--"];
    a.extend(STAB);
    assert_eq!(code(&sh(&a, None)), 1);
    let par = dir.join("parallel");
    let p = par.to_str().unwrap();
    let mut a = vec!["parallel", "3", p, "--"];
    a.extend(STAB);
    let o = sh(&a, None);
    let have = Command::new("parallel")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if have {
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        assert_eq!(std::fs::read(par.join("merged.json")).unwrap(), want);
    } else {
        assert_eq!(code(&o), 2);
        assert!(stderr(&o).contains("GNU parallel is not installed"));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
