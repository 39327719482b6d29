//! Runs the counterexample-guided shell search (issue 8) on the paper's boxes with the dense
//! sampled check (falsification only: "passed" here is not "certified"; the rigorous verifier
//! re-measures) and prints one row per case.
//!
//! `cargo run --release --example shell_search [basis ...] [--points N] [--margin F]
//!  [--alpha A] [--case NAME]`

use slipcert::analysis::equilibrium::straight_line;
use slipcert::certificate::shell::search::{
    search, AlphaChoice, SampledCheck, SearchOptions, SearchOutcome,
};
use slipcert::certificate::shell::Basis;
use slipcert::model::{Gains, ParamBox};

/// A case: name, box, and the straight-line steady state `(v, σ)` to compare with (if any).
type Case = (&'static str, ParamBox, Option<(f64, f64)>);

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut bases = Vec::new();
    let mut opts = SearchOptions::default();
    let mut points = 100_000;
    let mut only: Option<String> = None;
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "--points" => {
                points = args[i + 1].parse().expect("--points N");
                i += 1;
            }
            "--margin" => {
                opts.margin = args[i + 1].parse().expect("--margin F");
                i += 1;
            }
            "--alpha" => {
                opts.alpha = AlphaChoice::Fixed(args[i + 1].parse().expect("--alpha A"));
                i += 1;
            }
            "--trace" => opts.trace = true,
            "--iters" => {
                opts.max_iters = args[i + 1].parse().expect("--iters N");
                i += 1;
            }
            "--samples" => {
                opts.samples_per_iter = args[i + 1].parse().expect("--samples N");
                i += 1;
            }
            "--reg" => {
                opts.regularization = args[i + 1].parse().expect("--reg F");
                i += 1;
            }
            "--case" => {
                only = Some(args[i + 1].clone());
                i += 1;
            }
            s => bases.push(Basis::parse(s).unwrap_or_else(|| panic!("unknown basis {s}"))),
        }
        i += 1;
    }
    if bases.is_empty() {
        bases = vec![Basis::Quartic];
    }
    let gains = Gains::PAPER;
    let pi = std::f64::consts::PI;
    let cases: Vec<Case> = vec![
        (
            "II",
            ParamBox::new(0.6, 0.6, 0.0, 0.1).unwrap(),
            Some((0.6, 0.1)),
        ),
        (
            "V",
            ParamBox::new(0.3, 0.3, 0.0, 0.5).unwrap(),
            Some((0.3, 0.5)),
        ),
        (
            "line0.6@0.2",
            ParamBox::new(0.6, 0.6, 0.0, 0.2).unwrap(),
            Some((0.6, 0.2)),
        ),
        (
            "(18)@0.05",
            ParamBox::new(0.1, 0.1 + 0.3 * pi, 0.7, 0.05).unwrap(),
            None,
        ),
        (
            "IV",
            ParamBox::new(0.6, 0.6, 0.0, 1.0).unwrap(),
            Some((0.6, 1.0)),
        ),
    ];
    println!(
        "{:<12} {:<9} {:>7} {:>5} {:>7} {:>22} {:>20} {:>5} {:>6} {:>5} {:>7} {:>7}",
        "case",
        "basis",
        "alpha",
        "g_b",
        "bound",
        "component bounds",
        "steady state (s>0)",
        "vars",
        "rows",
        "iters",
        "solves",
        "time_s"
    );
    for (name, pbox, eq) in &cases {
        if only.as_deref().is_some_and(|o| o != *name) {
            continue;
        }
        for &basis in &bases {
            let mut check = SampledCheck {
                points,
                ..SampledCheck::default()
            };
            let out = search(&gains, pbox, basis, &opts, &mut check).expect("search");
            let ss = eq.map(|(v, s)| straight_line(&gains, v, s).expect("equilibrium").e);
            match out {
                SearchOutcome::Found(f) => {
                    if opts.trace {
                        let n = basis.dim();
                        for r in 0..n {
                            let row: Vec<String> = (0..n)
                                .map(|c| format!("{:9.3}", f.candidate.p[r * n + c]))
                                .collect();
                            eprintln!("P[{r}] {}", row.join(" "));
                        }
                    }
                    let c = f.component_bounds;
                    let inside = ss.map_or("-".to_string(), |e| {
                        let ok = (0..3).all(|k| e[k].abs() <= c[k]);
                        format!(
                            "({:.4},{:.4},{:.3}){}",
                            e[0],
                            e[1],
                            e[2],
                            if ok { "" } else { "!" }
                        )
                    });
                    println!(
                        "{:<12} {:<9} {:>7.4} {:>5.2} {:>7.4} {:>22} {:>20} {:>5} {:>6} {:>5} {:>7} {:>7.1}",
                        name,
                        basis.name(),
                        f.candidate.alpha,
                        f.candidate.gamma_b,
                        f.bound,
                        format!("({:.3},{:.3},{:.3})", c[0], c[1], c[2]),
                        inside,
                        f.stats.sdp_vars,
                        f.stats.sdp_rows_max,
                        f.stats.iterations,
                        f.stats.sdp_solves,
                        f.stats.wall_time_s
                    );
                }
                SearchOutcome::NoneFound { reason, stats } => println!(
                    "{:<12} {:<9} none found after {} solves, {:.1} s: {}",
                    name,
                    basis.name(),
                    stats.sdp_solves,
                    stats.wall_time_s,
                    reason
                ),
            }
        }
    }
}
