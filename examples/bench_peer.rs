//! The tool's side of `bench/run` (not a test): the same work items as the Python peers in
//! `bench/`, timed in-process, one JSON line each (medians are taken by the driver).
//!
//! - `kappa`: the E0 Lemma 1 search stages 1–2 (existence SDP + golden-section κ search,
//!   [`slipcert::certificate::lemma1::best_rho`]) on the box μ = 0.1, M_v = 0.6, M_ω = 0.7,
//!   M_σ = 0.1 — the work `bench/lemma1_kappa.py` does — and the whole `certify` (with
//!   back-off, export and the exact self-check) for reference.
//! - `alpha`: the E0 ellipsoid α search ([`slipcert::certificate::ellipsoid::search`]) on the
//!   straight box v_ref = 0.6, M_σ = 0.1 (`bench/ellipsoid_alpha.py`), and the whole
//!   `certify_ellipsoid`.
//! - `sim`: each of the paper's five simulations to t = 800 s (`bench/simulate.py`), with the
//!   window sampled only at its ends (the peer computes no window statistics).
//!
//! Run: `cargo run --release --example bench_peer [N]` (N runs per item, default 15).

use std::time::Instant;

use slipcert::certificate::ellipsoid::{search, EllipsoidSearch, Objective};
use slipcert::certificate::format::Claims;
use slipcert::certificate::lemma1::{best_rho, RhoSearch};
use slipcert::embedding::VertexModel;
use slipcert::sim::{simulate, Sampling, Scenario};
use slipcert::{
    certify, certify_ellipsoid, EllipsoidConfig, EllipsoidOutcome, Gains, Lemma1Config,
    Lemma1Outcome, ParamBox,
};

fn times<T>(n: usize, mut f: impl FnMut() -> T) -> (Vec<f64>, T) {
    let mut out = Vec::with_capacity(n);
    let mut last = None;
    for _ in 0..n {
        let t = Instant::now();
        let r = std::hint::black_box(f());
        out.push(t.elapsed().as_secs_f64());
        last = Some(r);
    }
    (out, last.expect("n >= 1"))
}

fn list(v: &[f64]) -> String {
    let s: Vec<String> = v.iter().map(|x| format!("{x:e}")).collect();
    format!("[{}]", s.join(","))
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(15)
        .max(1);
    let gains = Gains::PAPER;

    let pbox = ParamBox::new(0.1, 0.6, 0.7, 0.1).expect("valid box");
    let verts = VertexModel::E0
        .build(&gains, &pbox)
        .expect("E0 builds")
        .vertices;
    let cfg = Lemma1Config {
        record_time: false,
        ..Lemma1Config::default()
    };
    let (t, r) = times(n, || {
        best_rho(&verts, cfg.kappa_steps).expect("solver runs")
    });
    let (rho, solves) = match r {
        RhoSearch::Found { rho, solves, .. } => (rho, solves),
        other => panic!("kappa search: {other:?}"),
    };
    let (tc, c) = times(n, || certify(&gains, &pbox, &cfg).expect("valid input"));
    let certified = match c {
        Lemma1Outcome::Certified(c) => match c.claims {
            Claims::Lemma1(l) => l.rho,
            other => panic!("certify: {other:?}"),
        },
        other => panic!("certify: {other:?}"),
    };
    println!(
        "{{\"item\":\"kappa\",\"rho\":{rho:e},\"certified_rho\":{certified:e},\"solves\":{solves},\"times\":{},\"certify_times\":{}}}",
        list(&t),
        list(&tc)
    );

    let sbox = ParamBox::new(0.6, 0.6, 0.0, 0.1).expect("valid box");
    let verts = VertexModel::E0
        .build(&gains, &sbox)
        .expect("E0 builds")
        .vertices;
    let w_bar = slipcert::exact::w_bar_up(sbox.m_v(), sbox.m_sigma());
    let ecfg = EllipsoidConfig {
        record_time: false,
        ..EllipsoidConfig::default()
    };
    let (t, r) = times(n, || {
        search(&verts, w_bar, Objective::Norm, ecfg.alpha_steps).expect("solver runs")
    });
    let (bound, solves) = match r {
        EllipsoidSearch::Found(s) => (s.bound, s.solves),
        other => panic!("alpha search: {other:?}"),
    };
    let (tc, c) = times(n, || {
        certify_ellipsoid(&gains, &sbox, &ecfg).expect("valid input")
    });
    let radius = match c {
        EllipsoidOutcome::Certified(c) => match c.claims {
            Claims::Ellipsoid(e) => e.radius,
            other => panic!("certify_ellipsoid: {other:?}"),
        },
        other => panic!("certify_ellipsoid: {other:?}"),
    };
    println!(
        "{{\"item\":\"alpha\",\"bound\":{bound:e},\"certified_radius\":{radius:e},\"solves\":{solves},\"times\":{},\"certify_times\":{}}}",
        list(&t),
        list(&tc)
    );

    let sampling = Sampling {
        window_step: 30.0,
        ..Sampling::default()
    };
    for s in Scenario::ALL {
        let cfg = s.config();
        let (t, r) = times(n, || {
            simulate(&cfg, &sampling).expect("paper scenario is valid")
        });
        let e = r.final_error;
        println!(
            "{{\"item\":\"sim\",\"scenario\":\"{}\",\"e800\":[{:e},{:e},{:e}],\"rhs\":{},\"times\":{}}}",
            s.name(),
            e[0],
            e[1],
            e[2],
            r.stats.rhs_evaluations,
            list(&t)
        );
    }
}
