//! `slipcert frontier --map` through the real binary: CSV/JSON/SVG agree, the same bytes at
//! any thread count, the frontier certificates re-verify, bad input is one line.

use std::process::Command;

use crate::common::{assert_bad_input, code, run, stderr, stdout, tmp};

const SMALL: [&str; 14] = [
    "frontier",
    "--map",
    "--quiet",
    "--nmv",
    "3",
    "--nms",
    "4",
    "--max",
    "0.4",
    "--tol",
    "0.05",
    "--also",
    "ellipsoid-e0",
    "--json",
];

#[test]
fn map_csv_json_svg_agree_and_do_not_depend_on_the_thread_count() {
    let dir = tmp("frontier-map");
    let (csv, svg) = (dir.join("m.csv"), dir.join("m.svg"));
    let mut args: Vec<&str> = SMALL.to_vec();
    args.extend([
        "--target",
        "0.5",
        "--csv",
        csv.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    let o = run(&args);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let kinds = v["kinds"].as_array().unwrap();
    let names: Vec<&str> = kinds.iter().map(|k| k["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["lemma1_e0", "ellipsoid_e0", "target_e0"]);
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "m_v,m_sigma_lemma1_e0,m_sigma_ellipsoid_e0,m_sigma_target_e0"
    );
    assert_eq!(lines.len(), 4);
    for (i, line) in lines[1..].iter().enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f.len(), 4);
        for (k, cell) in f[1..].iter().enumerate() {
            let want = &kinds[k]["columns"][i]["m_sigma"];
            if want.is_null() {
                assert!(cell.is_empty(), "empty where none: {line}");
            } else {
                assert_eq!(cell.parse::<f64>().unwrap(), want.as_f64().unwrap());
            }
        }
        // δ = M_v·M_σ per M_v
        let c = &kinds[0]["columns"][i];
        if let (Some(s), Some(d)) = (c["m_sigma"].as_f64(), c["delta"].as_f64()) {
            assert_eq!(d, c["m_v"].as_f64().unwrap() * s);
        }
    }
    for k in kinds {
        assert_eq!(k["validity"], "local");
        assert!(
            k["non_monotone"].as_array().unwrap().is_empty(),
            "{}",
            k["name"]
        );
    }
    let doc = std::fs::read_to_string(&svg).unwrap();
    for want in [
        "lemma1_e0 (local)",
        "ellipsoid_e0 (local)",
        "\nII\n",
        "\nIII\n",
        "\nIV\n",
        "M_v (m/s)",
    ] {
        assert!(doc.contains(want), "SVG lacks {want:?}");
    }
    // one thread, the same bytes
    let one = Command::new(env!("CARGO_BIN_EXE_slipcert"))
        .args(&args)
        .env("RAYON_NUM_THREADS", "1")
        .output()
        .unwrap();
    assert_eq!(one.stdout, o.stdout);
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), text);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_table_states_the_monotonicity_check_and_bad_input_is_refused() {
    let mut args: Vec<&str> = SMALL[..13].to_vec();
    args.retain(|a| *a != "ellipsoid-e0" && *a != "--also");
    let o = run(&args);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("lemma1_e0 (local)"), "{text}");
    assert!(text.contains("lemma1_e0: monotone on all"), "{text}");
    assert_bad_input(
        &run(&["frontier", "--map", "--nms", "0"]),
        "--nms 0 violates the rule nms >= 1",
    );
    assert_bad_input(
        &run(&["frontier", "--map", "--also", "shell-e0"]),
        "is not a kind",
    );
    assert_bad_input(
        &run(&["frontier", "--map", "--target", "-1"]),
        "target = -1 violates the rule target > 0 and finite",
    );
    assert_bad_input(
        &run(&["frontier", "--map", "--mv-range", "0.05,1"]),
        "violates the rule 0 < mu <= m_v",
    );
    assert_bad_input(
        &run(&[
            "frontier",
            "--map",
            "--method",
            "lemma1",
            "--embedding",
            "e1",
        ]),
        "frontier --map with Lemma 1 on e1 needs --domain",
    );
}
