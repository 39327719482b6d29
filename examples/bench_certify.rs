//! Timing of the certificate pipelines.
//!
//! Lemma 1 for the box μ = 0.1, M_v = 0.6, M_ω = 0.7, M_σ = 0.1: the whole search
//! (`certify`: the one-shot SDP of the largest ρ, back-off, exact self-check; and the fallback
//! existence SDP + κ search alone), `verify` alone, and the whole `slipcert certify` process. Then the invariant
//! ellipsoid on E0 (straight box of simulation II) and on E1 (straight box v_ref = 0.6,
//! M_σ = 0.05: domain iteration and α searches included, plus export and exact check).
//! Run: `cargo run --release --example bench_certify`.

use std::time::Instant;

use slipcert::certificate::lemma1::{best_rho, RhoSearch};
use slipcert::{
    certify, certify_ellipsoid, verify, EllipsoidConfig, EllipsoidOutcome, Embedding, Gains,
    Lemma1Config, Lemma1Outcome, ParamBox,
};

fn stats(mut v: Vec<f64>) -> (f64, f64) {
    v.sort_by(f64::total_cmp);
    (v[0], v[v.len() / 2])
}

fn time<T>(n: usize, mut f: impl FnMut() -> T) -> (f64, f64) {
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        let t = Instant::now();
        std::hint::black_box(f());
        out.push(t.elapsed().as_secs_f64() * 1e3);
    }
    stats(out)
}

fn main() {
    let gains = Gains::PAPER;
    let pbox = ParamBox::new(0.1, 0.6, 0.7, 0.1).unwrap();
    let cfg = Lemma1Config {
        record_time: false,
        ..Lemma1Config::default()
    };
    let (min, med) = time(50, || certify(&gains, &pbox, &cfg).unwrap());
    let cert = match certify(&gains, &pbox, &cfg).unwrap() {
        Lemma1Outcome::Certified(c) => c,
        other => panic!("{other:?}"),
    };
    println!(
        "whole search (certify: the one-shot SDP of the largest rho + back-off + exact self-check, {} SDP solves): min {min:.2} ms, median {med:.2} ms (at most {:.3} ms per solve)",
        cert.solver.solves,
        min / f64::from(cert.solver.solves)
    );
    let verts = slipcert::embedding::VertexModel::E0
        .build(&gains, &pbox)
        .unwrap()
        .vertices;
    let (fmin, fmed) = time(50, || best_rho(&verts, cfg.kappa_steps).unwrap());
    let fsolves = match best_rho(&verts, cfg.kappa_steps).unwrap() {
        RhoSearch::Found { solves, .. } => solves,
        other => panic!("{other:?}"),
    };
    println!(
        "  the fallback it replaces when that SDP gives no certificate (existence SDP + golden-section kappa search, {fsolves} solves, no export): min {fmin:.2} ms, median {fmed:.2} ms"
    );
    let (min, med) = time(50, || verify(&cert).unwrap());
    println!(
        "verify (exact, {} claims): min {min:.2} ms, median {med:.2} ms",
        verify(&cert).unwrap().checks.len()
    );

    for (name, emb, ms) in [("E0", Embedding::E0, 0.1), ("E1", Embedding::E1, 0.05)] {
        let b = ParamBox::new(0.6, 0.6, 0.0, ms).unwrap();
        let ec = EllipsoidConfig {
            embedding: emb,
            record_time: false,
            ..EllipsoidConfig::default()
        };
        let (min, med) = time(10, || certify_ellipsoid(&gains, &b, &ec).unwrap());
        let solves = match certify_ellipsoid(&gains, &b, &ec).unwrap() {
            EllipsoidOutcome::Certified(c) => c.solver.solves,
            other => panic!("{other:?}"),
        };
        println!(
            "{name} ellipsoid certificate, straight box v_ref = 0.6, M_sigma = {ms} ({solves} SDP solves incl. alpha searches, export, exact check): min {min:.1} ms, median {med:.1} ms"
        );
    }

    let exe = std::env::current_exe().unwrap();
    let bin = exe.parent().unwrap().parent().unwrap().join("slipcert");
    if bin.exists() {
        let args = [
            "certify", "--mu", "0.1", "--mv", "0.6", "--momega", "0.7", "--msigma", "0.1",
        ];
        let (min, med) = time(30, || {
            std::process::Command::new(&bin)
                .args(args)
                .output()
                .unwrap()
        });
        println!("whole `slipcert certify` process: min {min:.1} ms, median {med:.1} ms");
    } else {
        println!("(build the binary with `cargo build --release` to time the whole process)");
    }
}
