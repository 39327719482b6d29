//! `slipcert tune` through the real binary: on a 2×2×2 grid (refinement off) the best point is
//! the one `certify` finds best by brute force over the same eight gains; the best certificate
//! verifies and is the one in --json; the baseline is `certify`'s; bad ranges are one line.

use crate::common::{assert_bad_input, code, run, stderr, stdout, tmp};

const BOX: [&str; 2] = ["--msigma", "0.1"];

fn certified_radius(k: [&str; 3]) -> Option<f64> {
    let mut args = vec!["certify", "--method", "ellipsoid", "--json"];
    args.extend(BOX);
    args.extend(["--k1", k[0], "--k2", k[1], "--k3", k[2]]);
    let o = run(&args);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).ok()?;
    v["radius"].as_f64()
}

#[test]
fn tune_finds_the_brute_force_best_of_a_small_grid_and_its_certificate_verifies() {
    let dir = tmp("tune");
    let (out, svg) = (dir.join("best.json"), dir.join("heat.svg"));
    let (r1, r2, r3) = (["0.5", "2"], ["11", "44"], ["0.4", "1.6"]);
    let o = run(&[
        "tune",
        BOX[0],
        BOX[1],
        "--k1-range",
        "0.5,2",
        "--k2-range",
        "11,44",
        "--k3-range",
        "0.4,1.6",
        "--grid",
        "2",
        "--refine",
        "0",
        "--quiet",
        "--json",
        "--out",
        out.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    // brute force, through `certify`: the smallest radius over the eight grid gains
    let mut brute: Option<([f64; 3], f64)> = None;
    let mut values = Vec::new();
    for a in r1 {
        for b in r2 {
            for c in r3 {
                if let Some(r) = certified_radius([a, b, c]) {
                    values.push(r);
                    let g = [a, b, c].map(|s| s.parse::<f64>().unwrap());
                    if brute.is_none_or(|(_, best)| r < best) {
                        brute = Some((g, r));
                    }
                }
            }
        }
    }
    let (g, r) = brute.expect("some grid point certified");
    assert!(
        values.iter().any(|&x| x > r),
        "the grid has worse points too"
    );
    let best = &v["best"];
    let gains: Vec<f64> = best["gains"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(gains, g);
    assert_eq!(best["objective"].as_f64().unwrap(), r);
    assert_eq!(best["certificate"]["radius"].as_f64().unwrap(), r);
    // the file is the JSON's certificate, and verify passes on it
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(file, best["certificate"]);
    let o = run(&["verify", out.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", stdout(&o));
    // the baseline is the paper's gains, with certify's radius
    assert_eq!(v["baseline"]["gains"], serde_json::json!([1.0, 22.0, 0.8]));
    assert_eq!(
        v["baseline"]["objective"].as_f64(),
        certified_radius(["1", "22", "0.8"])
    );
    assert_eq!(v["top"][0]["gains"], best["gains"]);
    let doc = std::fs::read_to_string(&svg).unwrap();
    assert!(
        doc.starts_with("<svg") && doc.contains("k2"),
        "{}",
        &doc[..80]
    );
}

#[test]
fn tune_refuses_bad_ranges_in_one_line() {
    for (flag, value, needle) in [
        ("--k2-range", "0,5", "--k2-range"),
        ("--k1-range", "3,1", "lo <= hi"),
        ("--k3-range", "-1,2", "--k3-range"),
        ("--grid", "0", "--grid"),
        ("--grid", "2,2", "--grid"),
        ("--min-step", "0", "min_step"),
    ] {
        let o = run(&["tune", "--quiet", "--msigma", "0.1", flag, value]);
        assert_bad_input(&o, needle);
    }
}

/// `frontier --nonlinear`'s largest proven M_σ on the straight 0.6 m/s line with the walk
/// settings of the test below.
fn shell_frontier(k2: &str) -> Option<f64> {
    let o = run(&[
        "frontier",
        "--nonlinear",
        "--vref",
        "0.6",
        "--max",
        "0.1",
        "--lift",
        "none",
        "--budget",
        "12",
        "--quiet",
        "--json",
        "--k2",
        k2,
    ]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).ok()?;
    v["frontier"]["proven"]["m_sigma"].as_f64()
}

#[test]
fn tune_nonlinear_finds_the_brute_force_best_of_two_gains_and_its_certificate_verifies() {
    let dir = tmp("tune_shell");
    let out = dir.join("best.json");
    let o = run(&[
        "tune",
        "--nonlinear",
        "--vref",
        "0.6",
        "--max",
        "0.1",
        "--budget",
        "12",
        "--k1-range",
        "1",
        "--k2-range",
        "22,88",
        "--k3-range",
        "0.8",
        "--grid",
        "2",
        "--refine",
        "0",
        "--quiet",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["method"], "shell");
    assert_eq!(v["validity"], "nonlinear");
    // brute force through `frontier --nonlinear` (the same walk) at the two grid gains
    let (a, b) = (shell_frontier("22"), shell_frontier("88"));
    let (g2, m) = match (a, b) {
        (Some(x), Some(y)) if y > x => (88.0, y),
        (Some(x), _) => (22.0, x),
        (None, Some(y)) => (88.0, y),
        (None, None) => panic!("neither grid point proven"),
    };
    let best = &v["best"];
    assert_eq!(best["gains"], serde_json::json!([1.0, g2, 0.8]));
    assert_eq!(best["objective"].as_f64(), Some(m));
    assert_eq!(best["certificate"]["box"]["m_sigma"].as_f64(), Some(m));
    assert_eq!(v["baseline"]["objective"].as_f64(), a);
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(file, best["certificate"]);
    let o = run(&["verify", out.to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", stdout(&o));
}

#[test]
fn tune_nonlinear_refuses_bad_settings_in_one_line() {
    for (args, needle) in [
        (vec!["--objective", "min-bound"], "--objective min-bound"),
        (vec!["--budget", "0"], "--budget 0"),
        (vec!["--max", "0"], "--max 0"),
        (vec!["--vref", "-1"], "--vref"),
    ] {
        let mut a = vec!["tune", "--quiet", "--nonlinear"];
        a.extend(args);
        let o = run(&a);
        assert_bad_input(&o, needle);
    }
    // --lift and --budget belong to --nonlinear
    let o = run(&["tune", "--quiet", "--lift", "quartic"]);
    assert_eq!(code(&o), 2);
}
