//! Table 2 of the paper reproduced through the library (simulation and equilibrium analysis
//! together, so it lives here rather than next to either). The paper's values live in
//! `tests/data/table2.json` (with provenance) and in `Scenario::paper_table2`; the first test
//! keeps the two in agreement.

use slipcert::analysis::equilibrium::straight_line;
use slipcert::model::Gains;
use slipcert::sim::scenario::PaperRow;
use slipcert::sim::{simulate, Divergence, Sampling, Scenario, SimResult};

fn run(s: Scenario) -> SimResult {
    simulate(&s.config(), &Sampling::default()).unwrap()
}

fn rel(got: f64, want: f64) -> f64 {
    (got - want).abs() / want.abs()
}

#[test]
fn the_data_file_matches_the_built_in_table() {
    let text = include_str!("../data/table2.json");
    let v: serde_json::Value = serde_json::from_str(text).unwrap();
    let arr = |x: &serde_json::Value| -> [f64; 3] {
        let a = x.as_array().unwrap();
        [
            a[0].as_f64().unwrap(),
            a[1].as_f64().unwrap(),
            a[2].as_f64().unwrap(),
        ]
    };
    for s in Scenario::ALL {
        let row = &v["rows"][s.name()];
        let want = if row.get("spins_away").is_some() {
            PaperRow::SpinsAway
        } else if let Some(f) = row.get("final") {
            PaperRow::Final(arr(f))
        } else {
            PaperRow::Envelope {
                min: arr(&row["min"]),
                max: arr(&row["max"]),
            }
        };
        assert_eq!(s.paper_table2(), want, "row {s}");
    }
}

#[test]
fn rows_ii_and_v_match_the_paper_to_three_digits_and_are_the_equilibria() {
    for (s, v_ref, sigma) in [(Scenario::II, 0.6, 0.1), (Scenario::V, 0.3, 0.5)] {
        let r = run(s);
        assert!(r.diverged.is_none());
        let PaperRow::Final(paper) = s.paper_table2() else {
            unreachable!()
        };
        for (i, (&got, &want)) in r.final_error.iter().zip(&paper).enumerate() {
            let d = rel(got, want);
            assert!(
                d <= 0.005,
                "row {s} e{}: {got} vs paper {want} ({:.3}%)",
                i + 1,
                100.0 * d
            );
        }
        let q = straight_line(&Gains::PAPER, v_ref, sigma).unwrap();
        for i in 0..3 {
            assert!(
                (r.final_error[i] - q.e[i]).abs() <= 1e-9,
                "row {s} e{}: {} vs equilibrium {}",
                i + 1,
                r.final_error[i],
                q.e[i]
            );
        }
    }
}

#[test]
fn row_i_error_vanishes_below_1e_9() {
    let r = run(Scenario::I);
    assert!(r.diverged.is_none());
    assert!(
        r.final_error.iter().all(|x| x.abs() < 1e-9),
        "{:?}",
        r.final_error
    );
}

#[test]
fn row_iii_is_a_limit_cycle_inside_the_papers_envelope() {
    let r = run(Scenario::III);
    assert!(r.diverged.is_none());
    let w = r.window.unwrap();
    assert_eq!((w.t0, w.t1, w.count), (770.0, 800.0, 30_001));
    let PaperRow::Envelope { min, max } = Scenario::III.paper_table2() else {
        unreachable!()
    };
    assert!(
        rel(w.min[0], min[0]) <= 0.01,
        "e1 min {} vs {}",
        w.min[0],
        min[0]
    );
    assert!(
        rel(w.max[0], max[0]) <= 0.01,
        "e1 max {} vs {}",
        w.max[0],
        max[0]
    );
    for i in 1..3 {
        assert!(
            w.min[i] <= min[i] && max[i] <= w.max[i],
            "e{}: paper [{}, {}] not inside simulated [{}, {}]",
            i + 1,
            min[i],
            max[i],
            w.min[i],
            w.max[i]
        );
    }
    // A limit cycle, not a slowly settling transient: the amplitude over the first and the
    // last 10 s of the window agree.
    let a = simulate(
        &Scenario::III.config(),
        &Sampling {
            keep_window_samples: true,
            ..Sampling::default()
        },
    )
    .unwrap();
    let amp = |lo: f64, hi: f64| {
        let xs: Vec<f64> = a
            .window_samples
            .iter()
            .filter(|p| p.0 >= lo && p.0 <= hi)
            .map(|p| p.1[0])
            .collect();
        xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - xs.iter().cloned().fold(f64::INFINITY, f64::min)
    };
    let (a1, a2) = (amp(770.0, 780.0), amp(790.0, 800.0));
    assert!(
        a1 > 0.05 && (a1 - a2).abs() < 1e-3 * a1,
        "amplitudes {a1} {a2}"
    );
}

#[test]
fn row_iv_spins_away_by_the_heading_rule() {
    let r = run(Scenario::IV);
    let why = r.diverged.as_ref().expect("IV must diverge");
    assert!(matches!(why, Divergence::HeadingError { .. }), "{why}");
    assert!(why.to_string().contains("e3"), "{why}");
    assert!(
        r.final_error[2].abs() > 100.0,
        "e3(800) = {}",
        r.final_error[2]
    );
    assert_eq!(r.t_reached, 800.0);
}

#[test]
fn halving_the_tolerance_changes_sim_ii_by_less_than_1e_9() {
    let a = run(Scenario::II);
    let mut cfg = Scenario::II.config();
    cfg.options.rtol = 0.5e-12;
    cfg.options.atol = 0.5e-12;
    let b = simulate(&cfg, &Sampling::default()).unwrap();
    for i in 0..3 {
        assert!(
            (a.final_error[i] - b.final_error[i]).abs() < 1e-9,
            "e{}",
            i + 1
        );
    }
    assert!(b.stats.steps > a.stats.steps);
}
