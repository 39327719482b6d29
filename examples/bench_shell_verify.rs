//! Timing of the shell verifier (`certificate::shell::bnb`).
//!
//! Candidates made without the search: the E0 invariant ellipsoid of least `|e2|` extent on the
//! straight box `μ = M_v = 0.6`, `M_ω = 0`, `M_σ = 0.02`, scaled by `1/1.1`, `α` halved,
//! `γ_b = 1.2`; the same `V` written in the 10 × 10 quartic basis (plus `10⁻³ Σ m²` over the six
//! quadratic monomials `m`); and the E0 ellipsoid of the `M_σ = 0.05` box, which the
//! verifier refutes (a counterexample) — the quadratic breaks on the true dynamics there.
//! For each: verdict, cells, certified margin, sampled max of ψ, time of the shell proof and
//! of the sublevel bounds. Run: `cargo run --release --example bench_shell_verify`
//! (`RAYON_NUM_THREADS=1` for the single-core figure).

use slipcert::certificate::ellipsoid::{search, EllipsoidSearch, Objective};
use slipcert::certificate::shell::bnb::{sublevel_bounds, verify_shell, BnbOptions};
use slipcert::certificate::shell::{Basis, ShellCandidate};
use slipcert::embedding::e0_vertices;
use slipcert::model::{Gains, ParamBox};
use std::time::Instant;

fn e0_candidate(m_sigma: f64) -> ShellCandidate {
    let gains = Gains::PAPER;
    let pbox = ParamBox::new(0.6, 0.6, 0.0, m_sigma).expect("valid box");
    let verts = e0_vertices(&gains, &pbox);
    let EllipsoidSearch::Found(sol) =
        search(&verts, pbox.delta(), Objective::component(1), 24).expect("solver")
    else {
        panic!("no E0 ellipsoid")
    };
    let mut p = vec![0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            p[i * 3 + j] = 0.5 * (sol.p[(i, j)] + sol.p[(j, i)]) / 1.1;
        }
    }
    ShellCandidate {
        basis: Basis::Quadratic,
        p,
        alpha: 0.5 * sol.alpha,
        gamma_b: 1.2,
        gains,
        pbox,
    }
}

fn quartic(c: &ShellCandidate) -> ShellCandidate {
    let n = 10;
    let mut p = vec![0.0; n * n];
    for i in 0..3 {
        for j in 0..3 {
            p[(i + 1) * n + (j + 1)] = c.p[i * 3 + j];
        }
    }
    for k in 4..n {
        p[k * n + k] = 1e-3;
    }
    ShellCandidate {
        basis: Basis::Quartic,
        p,
        ..c.clone()
    }
}

fn run(name: &str, c: &ShellCandidate) {
    let opts = BnbOptions::default();
    let t = Instant::now();
    let rep = verify_shell(c, &opts).expect("valid candidate");
    let t_shell = t.elapsed().as_secs_f64();
    print!(
        "{name:<28} {:<14} cells {:>8} (face {:>5})  margin {:>11.3e}  sampled max {:>11.3e}  shell {:>7.3} s",
        rep.verdict.name(),
        rep.cells,
        rep.region_cells,
        rep.margin,
        rep.sampled_max,
        t_shell
    );
    if let Some(r) = rep.region {
        let t = Instant::now();
        let b = sublevel_bounds(
            c.basis,
            &c.p,
            &r,
            1.0,
            opts.bound_tolerance,
            opts.bound_max_cells,
        );
        println!(
            "  bounds {:>7.3} s ({} cells): radius {:.5}, |e_i| ≤ {:.5?}",
            t.elapsed().as_secs_f64(),
            b.cells,
            b.radius,
            b.component_bounds
        );
    } else {
        println!();
    }
}

fn main() {
    println!("threads: {}", rayon::current_num_threads());
    let q02 = e0_candidate(0.02);
    run("quadratic, Mσ = 0.02", &q02);
    run("quartic 10×10, Mσ = 0.02", &quartic(&q02));
    let q05 = e0_candidate(0.05);
    run("quadratic, Mσ = 0.05", &q05);
    run("quartic 10×10, Mσ = 0.05", &quartic(&q05));
}
