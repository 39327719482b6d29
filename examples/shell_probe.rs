//! Continues a committed shell certificate's candidate (development): the fastest reproduction
//! of a frontier stall, and the bench of the options that might move it.
//!
//! `cargo run --release --example shell_probe -- FILE --target M [--gamma-b G] [--rho R]
//!  [--margin M] [--alpha-factors a,b,…] [--rays N] [--no-guards] [--step H] [--min-step H]
//!  [--max-solves N] [--bound-weight W] [--beta B] [--predictor X] [--cex-rounds N]
//!  [--points-per-ray N] [--margin-cap M] [--max-cex N] [--min-rho R] [--cex-shells K]
//!  [--cex-spread D] [--outer-guards a,b,…] [--outer-monotone] [--rays-from-minimum]
//!  [--lift BASIS] [--frontier-stage] [--out FILE] [--export-variants G:A,…]`
//!
//! FILE is a certificate file with one shell certificate; its `V`, α, γ_b, gains and box are
//! proven again by the verifier (with `--gamma-b G < γ_b` the same `V` on the thinner shell
//! `{1 ≤ V ≤ G}`, which the proof of the thicker one already covers) and continued in `M_σ`
//! towards `--target` with the continuation options given. With `--frontier-stage` (and
//! `--lift BASIS`) the continuation is the frontier's last class instead: `stage` with
//! `drift_options` of the options given (only `--max-solves`, `--max-cex` and `--predictor`
//! of the flags above then matter) and the frontier's predictor, from the file's `V`. Prints every step (SDP status,
//! verdict, times) and the result; `--out` exports the last proven candidate.

use slipcert::certificate::format::{CertificateFile, Claims};
use slipcert::certificate::shell::continuation::{continuation, prove, ContinuationOptions};
use slipcert::certificate::shell::{export, ShellExport};

use slipcert::certificate::basis::ShellCandidate;
use std::sync::OnceLock;
use std::time::Instant;

/// The start candidate (for the progress lines' counterexample report).
static START: OnceLock<ShellCandidate> = OnceLock::new();

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let file = args.first().expect("FILE").clone();
    let mut opts = ContinuationOptions {
        progress: Some(|s| {
            eprintln!(
                "  M_σ {:.5} α {:.4} ρ {:.3} {} {:?} cells {} bound {:.4} sdp {:.1} s ({} rows, {} rounds) total {:.1} s",
                s.m_sigma, s.alpha, s.rho, s.sdp, s.verdict, s.cells, s.bound, s.sdp_s, s.sdp_rows,
                s.sdp_rounds, s.time_s
            );
            if let (Some(c), false) = (START.get(), s.counterexamples.is_empty()) {
                // where the refutation is, in the start's V and in e
                let vs: Vec<f64> = s.counterexamples.iter().map(|e| c.v(e)).collect();
                let (lo, hi) = vs
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                        (a.min(v), b.max(v))
                    });
                let mut m = [0.0f64; 3];
                for e in &s.counterexamples {
                    for a in 0..3 {
                        m[a] = m[a].max(e[a].abs());
                    }
                }
                eprintln!(
                    "    {} counterexamples: V_start in [{lo:.3}, {hi:.3}], max |e_i| {:.3} {:.3} {:.3}; first {:?}",
                    vs.len(), m[0], m[1], m[2], s.counterexamples[0]
                );
            }
        }),
        ..ContinuationOptions::default()
    };
    let mut target = None;
    let mut gamma_b = None;
    let mut out = None;
    let mut lift_to = None;
    let mut frontier_stage = false;
    let mut export_variants: Vec<(f64, f64)> = Vec::new();
    let mut i = 1;
    while i < args.len() {
        let v = || args[i + 1].clone();
        match args[i].as_str() {
            "--target" => target = Some(v().parse::<f64>().unwrap()),
            "--gamma-b" => gamma_b = Some(v().parse::<f64>().unwrap()),
            "--rho" => opts.rho = v().parse().unwrap(),
            "--margin" => opts.margin = v().parse().unwrap(),
            "--rays" => opts.rays = v().parse().unwrap(),
            "--step" => opts.step = v().parse().unwrap(),
            "--min-step" => opts.min_step = v().parse().unwrap(),
            "--max-solves" => opts.max_solves = v().parse().unwrap(),
            "--bound-weight" => opts.bound_weight = v().parse().unwrap(),
            "--beta" => opts.beta = v().parse().unwrap(),
            "--cex-rounds" => opts.cex_rounds = v().parse().unwrap(),
            "--points-per-ray" => opts.points_per_ray = v().parse().unwrap(),
            "--margin-cap" => opts.margin_cap = v().parse().unwrap(),
            "--max-cex" => opts.bnb.max_counterexamples = v().parse().unwrap(),
            "--min-rho" => opts.min_rho = v().parse().unwrap(),
            "--cex-shells" => opts.cex_shells = v().parse().unwrap(),
            "--cex-spread" => opts.cex_spread = v().parse().unwrap(),
            "--outer-guards" => {
                opts.outer_guard_factors = v().split(',').map(|x| x.parse().unwrap()).collect()
            }
            "--rays-from-minimum" => {
                opts.rays_from_minimum = true;
                i -= 1;
            }
            "--outer-monotone" => {
                opts.outer_monotone = true;
                i -= 1;
            }
            "--predictor" => opts.predictor = v().parse().unwrap(),
            "--alpha-factors" => {
                opts.alpha_factors = v().split(',').map(|x| x.parse().unwrap()).collect()
            }
            "--out" => out = Some(v()),
            "--export-variants" => {
                // g1:a1,g2:a2,…: γ_b and a factor of α
                export_variants = v()
                    .split(',')
                    .map(|x| {
                        let (g, a) = x.split_once(':').unwrap();
                        (g.parse().unwrap(), a.parse().unwrap())
                    })
                    .collect()
            }
            "--lift" => lift_to = Some(slipcert::certificate::basis::Basis::parse(&v()).unwrap()),
            "--frontier-stage" => {
                frontier_stage = true;
                i -= 1;
            }
            "--no-guards" => {
                opts.guards = false;
                i -= 1;
            }
            s => panic!("unknown argument {s}"),
        }
        i += 2;
    }
    let doc = CertificateFile::from_json(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let from = ShellCandidate::from_certificate(&doc.certificates[0]).expect("a shell certificate");
    let cand = ShellCandidate {
        gamma_b: gamma_b.unwrap_or(from.gamma_b),
        ..from
    };

    if frontier_stage {
        use slipcert::analysis::frontier::{drift_options, stage, LIFT_PREDICTOR};
        let basis = lift_to.expect("--frontier-stage needs --lift BASIS");
        let start = prove(&cand, &opts.bnb)
            .unwrap()
            .expect("the start is proven");
        let m0 = cand.pbox.m_sigma();
        let o = ContinuationOptions {
            predictor: LIFT_PREDICTOR,
            ..drift_options(&opts, m0)
        };
        let _ = START.set(cand.clone());
        let res = stage(&start, basis, target.expect("--target"), &o).unwrap();
        println!("{:?}", res.report);
        if let (Some(path), Some(b)) = (&out, &res.best) {
            match export(&b.candidate, &o.bnb).unwrap() {
                ShellExport::Certified(c) => {
                    let f = CertificateFile {
                        certificates: vec![*c],
                    };
                    std::fs::write(path, f.to_json()).unwrap();
                    println!("written {path}");
                }
                other => println!("export: {other:?}"),
            }
        }
        return;
    }
    let cand = match lift_to {
        Some(b) => slipcert::certificate::shell::continuation::lift(&cand, b).unwrap(),
        None => cand,
    };
    let _ = START.set(cand.clone());
    let t0 = Instant::now();
    let start = prove(&cand, &opts.bnb)
        .unwrap()
        .expect("the start is proven");
    eprintln!(
        "start proven at M_σ = {} (γ_b {}) in {:.1} s",
        cand.pbox.m_sigma(),
        cand.gamma_b,
        t0.elapsed().as_secs_f64()
    );
    let res = continuation(&start, target.expect("--target"), &opts).unwrap();
    println!(
        "reached M_σ = {} ({}; {} SDPs, {:.1} s)",
        res.best.candidate.pbox.m_sigma(),
        res.reason,
        res.solves,
        res.time_s
    );
    if let Some(path) = out {
        // the proven V as found; when its proof is too long for `verify`'s cell budget, the
        // same V with the thinner shells and smaller rates of `--export-variants` (each a
        // weaker claim that the found proof already implies: V ≥ 1 on the shell, so a smaller
        // α only lowers ψ; a smaller γ_b only drops shell points), the first that exports
        let best = &res.best.candidate;
        let mut variants = vec![(best.gamma_b, best.alpha)];
        for &(g, a) in &export_variants {
            variants.push((g.min(best.gamma_b), best.alpha * a));
        }
        for (g, a) in variants {
            let c = ShellCandidate {
                gamma_b: g,
                alpha: a,
                ..best.clone()
            };
            match export(&c, &opts.bnb).unwrap() {
                ShellExport::Certified(mut c) => {
                    if let Claims::Shell(s) = &mut c.claims {
                        s.proof.time_s = None;
                    }
                    let f = CertificateFile {
                        certificates: vec![*c],
                    };
                    std::fs::write(&path, f.to_json()).unwrap();
                    println!("written {path} (γ_b {g}, α {a})");
                    return;
                }
                other => println!("export at γ_b {g}, α {a}: {other:?}"),
            }
        }
    }
}
