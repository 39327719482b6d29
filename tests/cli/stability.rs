//! `slipcert equilibrium` and `slipcert stability-map` through the real binary: the paper's
//! Table 2 equilibria and oscillation, the spin-away, the critical points and the map.

use crate::common::{assert_bad_input, code, run, stderr, stdout, tmp};

fn json(args: &[&str]) -> serde_json::Value {
    let o = run(args);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let text = stdout(&o);
    assert_eq!(
        text.trim_end().lines().count(),
        1,
        "one JSON object: {text}"
    );
    serde_json::from_str(&text).expect("valid JSON")
}

fn arr3(v: &serde_json::Value) -> [f64; 3] {
    std::array::from_fn(|i| v[i].as_f64().unwrap())
}

fn forward(v: &serde_json::Value) -> &serde_json::Value {
    let eqs = v["equilibria"].as_array().unwrap();
    assert_eq!(eqs.len(), 2, "forward and backward on (-pi, pi]");
    eqs.iter().find(|q| q["forward"] == true).unwrap()
}

#[test]
fn sim_ii_and_v_equilibria_are_table_2_to_three_digits_and_settle() {
    for (v, s, want) in [
        ("0.6", "0.1", [-2.98e-3, -6.04e-3, 9.97e-2]),
        ("0.3", "0.5", [-3.16e-2, -5.62e-2, 4.63e-1]),
    ] {
        let out = json(&[
            "equilibrium",
            "--vref",
            v,
            "--sigma",
            s,
            "--json",
            "--step",
            "1e-2",
        ]);
        let q = forward(&out);
        // three significant digits (row V is printed truncated: −0.031672 → −3.16e−2)
        for (got, want) in arr3(&q["e"]).iter().zip(want) {
            assert!((got - want).abs() <= 0.005 * want.abs(), "{got} vs {want}");
        }
        assert_eq!(q["stable"], true);
        assert_eq!(q["kind"], "stable_focus");
        let ev = q["eigenvalues"].as_array().unwrap();
        assert_eq!(ev.len(), 3);
        assert!(ev.iter().all(|z| z[0].as_f64().unwrap() < 0.0));
        assert_eq!(out["simulation"]["behaviour"]["kind"], "settles");
    }
}

#[test]
fn sigma_half_is_unstable_with_the_limit_cycle_of_row_iii_and_sigma_one_spins_away() {
    let out = json(&["equilibrium", "--vref", "0.6", "--sigma", "0.5", "--json"]);
    let q = forward(&out);
    assert_eq!(
        (q["stable"].as_bool(), q["kind"].as_str()),
        (Some(false), Some("unstable_focus"))
    );
    let b = &out["simulation"]["behaviour"];
    assert_eq!(b["kind"], "limit_cycle", "{b}");
    let (mn, mx) = (arr3(&b["min"]), arr3(&b["max"]));
    // Table 2 row III: e1 ∈ [−8.84e−2, 1.04e−3]
    assert!(
        (mn[0] + 8.84e-2).abs() <= 0.02 * 8.84e-2,
        "e1 min {}",
        mn[0]
    );
    assert!(
        (mx[0] - 1.04e-3).abs() <= 0.02 * 1.04e-3,
        "e1 max {}",
        mx[0]
    );
    assert!(b["period"].as_f64().unwrap() > 2.0);
    let o = run(&["equilibrium", "--vref", "0.6", "--sigma", "1"]);
    assert_eq!(code(&o), 0);
    let text = stdout(&o);
    assert!(
        text.contains("unstable focus") && text.contains("spins away"),
        "{text}"
    );
    let stable = stdout(&run(&[
        "equilibrium",
        "--vref",
        "0.6",
        "--sigma",
        "0.1",
        "--no-simulate",
    ]));
    assert!(
        stable.contains("stable focus") && !stable.contains("simulation"),
        "{stable}"
    );
}

#[test]
fn critical_points_to_six_digits_confirmed_on_either_side() {
    for (args, line) in [
        (
            ["--critical", "sigma", "--vref", "0.6"],
            "critical sigma at v_ref = 0.6: 0.423397 (Hopf point",
        ),
        (
            ["--critical", "vref", "--sigma", "0.5"],
            "critical v_ref at sigma = 0.5: 0.492466 (Hopf point",
        ),
    ] {
        let mut a = vec!["equilibrium", "--step", "1e-2"];
        a.extend(args);
        let o = run(&a);
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        let text = stdout(&o);
        assert!(text.contains(line), "{text}");
        assert!(
            text.contains("the simulation confirms the boundary"),
            "{text}"
        );
        a.push("--json");
        let v = json(&a);
        let c = &v["critical"];
        assert_eq!(c["hopf"], true);
        assert_eq!(c["crossing_eigenvalues"].as_array().unwrap().len(), 2);
        let k = &v["confirmation"];
        assert_eq!(k["confirmed"], true);
        assert_eq!(k["below"]["stable"], true);
        assert_eq!(k["above"]["stable"], false);
        let below = k["below"]["simulated"]["behaviour"]["kind"]
            .as_str()
            .unwrap();
        let above = k["above"]["simulated"]["behaviour"]["kind"]
            .as_str()
            .unwrap();
        assert!(["settles", "approaches"].contains(&below), "{below}");
        assert!(["limit_cycle", "departs"].contains(&above), "{above}");
    }
    // no boundary in the range: exit 1, critical null
    let o = run(&[
        "equilibrium",
        "--critical",
        "sigma",
        "--vref",
        "0.6",
        "--range",
        "0,0.2",
        "--json",
    ]);
    assert_eq!(code(&o), 1);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!(v["critical"].is_null() && v["confirmation"].is_null());
}

#[test]
fn bad_equilibrium_input_is_one_line_exit_2() {
    assert_bad_input(
        &run(&["equilibrium", "--vref", "0", "--sigma", "1"]),
        "v_ref = 0 violates the rule v_ref > 0",
    );
    assert_bad_input(
        &run(&["equilibrium", "--vref", "0.6"]),
        "needs --vref and --sigma",
    );
    assert_bad_input(
        &run(&["equilibrium", "--critical", "vref", "--vref", "0.6"]),
        "--critical vref needs --sigma",
    );
    assert_bad_input(
        &run(&[
            "equilibrium",
            "--critical",
            "sigma",
            "--vref",
            "0.6",
            "--range",
            "1,0",
        ]),
        "is not LO,HI",
    );
    assert_bad_input(
        &run(&[
            "equilibrium",
            "--vref",
            "0.6",
            "--sigma",
            "0.1",
            "--k2",
            "-1",
        ]),
        "k2 = -1 violates the rule k2 > 0",
    );
    assert_bad_input(
        &run(&[
            "equilibrium",
            "--vref",
            "0.6",
            "--sigma",
            "0.1",
            "--window",
            "900",
        ]),
        "window = 900 violates the rule window < t_end",
    );
}

#[test]
fn stability_map_json_csv_svg_agree() {
    let dir = tmp("stability-map");
    let (csv, svg) = (dir.join("m.csv"), dir.join("m.svg"));
    let v = json(&[
        "stability-map",
        "--nv",
        "6",
        "--ns",
        "9",
        "--vref",
        "0.2,0.8",
        "--sigma",
        "0,1.2",
        "--step",
        "1e-2",
        "--json",
        "--quiet",
        "--csv",
        csv.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 54);
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "v_ref,sigma,e1,e2,e3,max_re,kind,stable,simulated,period"
    );
    assert_eq!(lines.len(), 55);
    for (line, p) in lines[1..].iter().zip(points) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f[0].parse::<f64>().unwrap(), p["v_ref"].as_f64().unwrap());
        assert_eq!(f[5].parse::<f64>().unwrap(), p["max_re"].as_f64().unwrap());
        assert_eq!(f[6], p["kind"].as_str().unwrap());
    }
    // one Hopf point per column, and the operating points where the paper says
    let b = v["boundary"].as_array().unwrap();
    assert_eq!(b.len(), 6);
    assert!(b.iter().all(|x| x["hopf"] == true));
    let ops: Vec<(&str, bool)> = v["operating_points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| (o["name"].as_str().unwrap(), o["stable"].as_bool().unwrap()))
        .collect();
    assert_eq!(
        ops,
        [
            ("I", true),
            ("II", true),
            ("III", false),
            ("IV", false),
            ("V", true)
        ]
    );
    let kinds: Vec<&str> = v["operating_points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| o["simulated"]["behaviour"]["kind"].as_str().unwrap())
        .collect();
    assert_eq!(
        kinds,
        ["settles", "settles", "limit_cycle", "spins_away", "settles"]
    );
    let doc = std::fs::read_to_string(&svg).unwrap();
    for want in [
        "\nIII\n",
        "\nIV\n",
        "Hopf curve",
        "unstable focus",
        "v_ref (m/s)",
    ] {
        assert!(doc.contains(want), "SVG lacks {want}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn stability_map_simulates_past_the_hopf_curve_and_refuses_bad_grids() {
    let v = json(&[
        "stability-map",
        "--nv",
        "2",
        "--ns",
        "3",
        "--vref",
        "0.6,0.7",
        "--sigma",
        "0.1,1",
        "--simulate",
        "--t-end",
        "300",
        "--window",
        "60",
        "--step",
        "1e-2",
        "--json",
    ]);
    let sims: Vec<Option<&str>> = v["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["simulated"]["behaviour"]["kind"].as_str())
        .collect();
    // σ = 0.1 stable (not simulated), 0.55 a limit cycle, 1 spins away
    assert_eq!(
        sims,
        [
            None,
            Some("limit_cycle"),
            Some("spins_away"),
            None,
            Some("limit_cycle"),
            Some("spins_away")
        ]
    );
    assert_bad_input(
        &run(&["stability-map", "--vref", "0,1"]),
        "v_ref axis = 0 violates the rule v_ref > 0",
    );
    assert_bad_input(
        &run(&["stability-map", "--nv", "3000", "--ns", "3000"]),
        "at most 4000000 grid points",
    );
    assert_bad_input(
        &run(&["stability-map", "--ns", "0"]),
        "at least one grid point",
    );
}
