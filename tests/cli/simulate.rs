//! `slipcert simulate` driven through the real binary.

use crate::common::{assert_bad_input, code, listing, run, stdout, tmp};

fn json(args: &[&str]) -> serde_json::Value {
    let o = run(args);
    assert_eq!(code(&o), 0, "{}", crate::common::stderr(&o));
    let text = stdout(&o);
    assert_eq!(
        text.trim_end().lines().count(),
        1,
        "exactly one JSON object: {text}"
    );
    serde_json::from_str(&text).expect("valid JSON")
}

fn arr3(v: &serde_json::Value) -> [f64; 3] {
    let a = v.as_array().unwrap();
    [
        a[0].as_f64().unwrap(),
        a[1].as_f64().unwrap(),
        a[2].as_f64().unwrap(),
    ]
}

#[test]
fn scenario_ii_json_matches_table2() {
    let v = json(&["simulate", "--scenario", "II", "--json"]);
    let e = arr3(&v["final_error"]);
    for (got, want) in e.iter().zip([-2.98e-3, -6.04e-3, 9.97e-2]) {
        assert!((got - want).abs() <= 0.005 * want.abs(), "{got} vs {want}");
    }
    assert_eq!(v["t_end"], 800.0);
    assert_eq!(v["window"]["t0"], 770.0);
    assert_eq!(v["window"]["t1"], 800.0);
    let (mn, mx) = (arr3(&v["window"]["min"]), arr3(&v["window"]["max"]));
    for i in 0..3 {
        assert!(
            mn[i] <= e[i] && e[i] <= mx[i] && mx[i] - mn[i] < 1e-9,
            "settled: component {i}"
        );
    }
    assert!(v["max_norm_in_window"].as_f64().unwrap() > 0.0996);
    assert!(v["steps"].as_u64().unwrap() > 100);
    assert!(v["rhs_evaluations"].as_u64().unwrap() > v["steps"].as_u64().unwrap());
    assert!(v["diverged"].is_null());
}

#[test]
fn scenario_iv_reports_divergence_and_exits_0() {
    let v = json(&["simulate", "--scenario", "IV", "--json"]);
    let why = v["diverged"].as_str().expect("diverged reason");
    assert!(why.contains("e3"), "{why}");
    assert!(arr3(&v["final_error"])[2].abs() > 100.0);
}

#[test]
fn human_summary_names_the_sinc_convention() {
    let o = run(&["simulate", "--scenario", "I", "--t-end", "60"]);
    assert_eq!(code(&o), 0);
    let s = stdout(&o);
    assert!(s.contains("sinc normalized: sin(pi x)/(pi x)"), "{s}");
    assert!(s.contains("window [30, 60]"), "{s}");
    let o = run(&[
        "simulate",
        "--scenario",
        "I",
        "--slip",
        "sinc:unnormalized",
        "--t-end",
        "60",
    ]);
    assert!(stdout(&o).contains("sinc unnormalized: sin(x)/x"));
}

#[test]
fn explicit_setup_csv_and_svg() {
    let d = tmp("sim-csv");
    let csv = d.join("run.csv");
    let svg = d.join("run.svg");
    let o = run(&[
        "simulate",
        "--reference",
        "const:0.3,0.1",
        "--slip",
        "sin:0.1,0.05",
        "--k2",
        "10",
        "--x0",
        "0.1,-0.2,0.3",
        "--t-end",
        "20",
        "--csv-step",
        "0.5",
        "--csv",
        csv.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", crate::common::stderr(&o));
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "t,x_ref,y_ref,theta_ref,x,y,theta,e1,e2,e3,v_ref,omega_ref,sigma,v_x,omega"
    );
    assert_eq!(lines.len(), 1 + 41);
    let first: Vec<f64> = lines[1].split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(&first[..7], &[0.0, 0.0, 0.0, 0.0, 0.1, -0.2, 0.3]);
    assert_eq!((first[10], first[11], first[12]), (0.3, 0.1, 0.0));
    let last: Vec<f64> = lines[41].split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(last[0], 20.0);
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    assert!(svg_text.starts_with("<svg") && svg_text.contains("x, y path"));
    assert_eq!(listing(&d), vec!["run.csv", "run.svg"]);
}

#[test]
fn reference_file() {
    let d = tmp("sim-ref");
    let f = d.join("ref.csv");
    std::fs::write(&f, "t,v_ref,omega_ref\n0,0.3,0\n10,0.5,0.2\n20,0.5,0\n").unwrap();
    let spec = format!("file:{}", f.display());
    let v = json(&[
        "simulate",
        "--reference",
        &spec,
        "--slip",
        "const:0.05",
        "--t-end",
        "30",
        "--json",
    ]);
    assert!(v["reference"].as_str().unwrap().contains("3 knots"));
    assert_eq!(v["segments"], 3);
}

#[test]
fn bad_inputs_exit_2_with_one_line() {
    assert_bad_input(
        &run(&["simulate", "--scenario", "VI"]),
        "unknown scenario \"VI\"",
    );
    assert_bad_input(
        &run(&["simulate", "--t-end", "0"]),
        "t_end = 0 violates the rule t_end > 0",
    );
    assert_bad_input(
        &run(&["simulate", "--t-end", "nan"]),
        "t_end = NaN is not a finite number",
    );
    assert_bad_input(
        &run(&["simulate", "--t-end", "-5"]),
        "t_end = -5 violates the rule t_end > 0",
    );
    assert_bad_input(
        &run(&["simulate", "--slip", "const:inf"]),
        "sigma = inf is not a finite number",
    );
    assert_bad_input(&run(&["simulate", "--slip", "wobble"]), "--slip \"wobble\"");
    assert_bad_input(
        &run(&["simulate", "--k2", "-1"]),
        "k2 = -1 violates the rule k2 > 0",
    );
    assert_bad_input(&run(&["simulate", "--x0", "1,2"]), "--x0");
    assert_bad_input(
        &run(&["simulate", "--window", "790,810"]),
        "window t1 = 810",
    );
    assert_bad_input(
        &run(&["simulate", "--rtol", "0"]),
        "rtol = 0 violates the rule rtol > 0",
    );
    assert_bad_input(
        &run(&["simulate", "--csv-step", "0", "--csv", "/tmp/x.csv"]),
        "output step = 0",
    );
    assert_bad_input(
        &run(&["simulate", "--reference", "file:/nonexistent/ref.csv"]),
        "cannot read reference file",
    );
}

#[test]
fn malformed_csv_reference_names_the_line() {
    let d = tmp("sim-badcsv");
    for (name, text, needle) in [
        ("fields.csv", "0,0.3,0\n1,0.3\n", "line 2: 2 fields"),
        (
            "unsorted.csv",
            "0,0.3,0\n5,0.3,0\n4,0.3,0\n",
            "line 3: t = 4 is not after",
        ),
        (
            "nan.csv",
            "0,0.3,0\n1,nan,0\n",
            "line 2: v_ref = NaN is not a finite number",
        ),
        (
            "neg.csv",
            "0,0.3,0\n1,-0.3,0\n",
            "line 2: v_ref = -0.3 violates the rule v_ref > 0",
        ),
        (
            "text.csv",
            "0,0.3,0\n1,fast,0\n",
            "line 2: v_ref = \"fast\" is not a number",
        ),
    ] {
        let f = d.join(name);
        std::fs::write(&f, text).unwrap();
        assert_bad_input(
            &run(&["simulate", "--reference", &format!("file:{}", f.display())]),
            needle,
        );
    }
}

#[test]
fn unwritable_output_leaves_nothing_behind() {
    let d = tmp("sim-unwritable");
    let missing = d.join("no-such-folder").join("out.csv");
    let o = run(&[
        "simulate",
        "--scenario",
        "V",
        "--t-end",
        "10",
        "--csv",
        missing.to_str().unwrap(),
    ]);
    assert_bad_input(&o, "cannot write");
    assert!(listing(&d).is_empty(), "{:?}", listing(&d));
    // A folder where a file should go: the write fails and no temporary file remains.
    std::fs::create_dir(d.join("taken.csv")).unwrap();
    let o = run(&[
        "simulate",
        "--scenario",
        "V",
        "--t-end",
        "10",
        "--csv",
        d.join("taken.csv").to_str().unwrap(),
    ]);
    assert_bad_input(&o, "cannot write");
    assert_eq!(listing(&d), vec!["taken.csv"]);
}

#[test]
fn svg_dir_writes_four_figures() {
    let d = tmp("sim-svgdir");
    let out = d.join("figs");
    let o = run(&[
        "simulate",
        "--scenario",
        "III",
        "--t-end",
        "100",
        "--svg-dir",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", crate::common::stderr(&o));
    assert_eq!(
        listing(&out),
        vec!["error.svg", "theta.svg", "window.svg", "xy.svg"]
    );
    let w = std::fs::read_to_string(out.join("window.svg")).unwrap();
    assert!(
        w.contains("Simulation III: e(t) in the steady-state window") && w.contains("e3 (rad)")
    );
}
