//! Benchmark of the admissibility map (not a test): a 20 × 20 `(M_v, M_σ)` map on E0 for the
//! paper's gains, μ = 0.1, M_ω = 0.7, M_v ∈ [0.1, 0.1 + 0.3π], M_σ grid 0.05…1 refined to
//! 1e−3 — one kind per run (Lemma 1, then the invariant ellipsoid), on every core. Target:
//! ≤ 10 s on 2 cores.
//!
//! Run: `cargo run --release --example bench_frontier_map`.

use std::time::Instant;

use slipcert::analysis::map::{admissibility_map, Kind, KindMethod, MapConfig};
use slipcert::analysis::stability::Axis;
use slipcert::certificate::ellipsoid::EllipsoidConfig;
use slipcert::{Embedding, Gains, Lemma1Config, ParamBox};

fn main() {
    println!(
        "admissibility map 20 x 20 on E0, {} threads",
        rayon::current_num_threads()
    );
    for method in [KindMethod::Lemma1, KindMethod::Ellipsoid] {
        let cfg = MapConfig {
            mu: 0.1,
            m_omega: 0.7,
            m_v: Axis {
                lo: 0.1,
                hi: ParamBox::paper().m_v(),
                n: 20,
            },
            m_sigma: Axis {
                lo: 0.05,
                hi: 1.0,
                n: 20,
            },
            kinds: vec![Kind {
                method,
                embedding: Embedding::E0,
            }],
            lemma1: Lemma1Config {
                record_time: false,
                ..Lemma1Config::default()
            },
            ellipsoid: EllipsoidConfig {
                record_time: false,
                ..EllipsoidConfig::default()
            },
            rel_tol: Some(1e-3),
        };
        let t = Instant::now();
        let m = admissibility_map(&Gains::PAPER, &cfg, &|| {}).expect("valid map");
        let dt = t.elapsed().as_secs_f64();
        let k = &m.kinds[0];
        println!(
            "{}: {:.2} s, {} probes ({:.1} ms per probe per core), {} non-monotone points",
            k.name,
            dt,
            k.probes,
            dt * rayon::current_num_threads() as f64 / k.probes as f64 * 1e3,
            k.non_monotone.len()
        );
    }
}
