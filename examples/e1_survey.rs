//! Survey: does a common quadratic Lyapunov function exist on the E1 vertices of the
//! straight-line boxes, and how large is Lemma 1's admissible `δ = sup_d ρ(d)·d`?
//!
//! For each box (gains k1 = 1, k2 = 22, k3 = 0.8), each factorization and each ball radius
//! `d`, the E1 vertices are built on the box `|e_i| ≤ d` (which contains the ball) and
//! the first two stages of the Lemma 1 search ([`best_rho`]: the existence SDP, then the
//! golden-section κ search for the largest `ρ = (c3/c4)·sqrt(c1/c2)`) run on its vertices
//! (f64 estimates: not backed off, not verified).
//!
//! `sup_d ρ(d)·d` is taken over a log-spaced grid of radii and compared with `δ = M_v M_σ`:
//! Lemma 1 on E1 can certify the box (with β close to 1) only if `δ < sup_d ρ(d)·d`.
//!
//! Run: `cargo run --release --example e1_survey`.

use nalgebra::Matrix3;
use slipcert::certificate::lemma1::{best_rho, RhoSearch};
use slipcert::embedding::e0_vertices;
use slipcert::embedding::e1::{e1_intervals, e1_vertices, E1Domain, Factorization};
use slipcert::model::{Gains, ParamBox};

/// Existence of a CQLF and the best ρ found.
enum Answer {
    Rho(f64),
    NoCqlf,
    Inconclusive(&'static str),
}

fn survey(verts: &[Matrix3<f64>]) -> Answer {
    match best_rho(verts, 24) {
        Ok(RhoSearch::Found { rho, .. }) => Answer::Rho(rho),
        Ok(RhoSearch::NoCqlf { .. }) => Answer::NoCqlf,
        Ok(RhoSearch::Trouble(_)) => Answer::Inconclusive("solver"),
        Ok(_) => Answer::Inconclusive("unknown outcome"),
        Err(_) => Answer::Inconclusive("setup"),
    }
}

fn fmt(a: &Answer, d: f64) -> String {
    match a {
        Answer::Rho(r) => format!("{:.2e} ({:.2e})", r, r * d),
        Answer::NoCqlf => "no CQLF".to_string(),
        Answer::Inconclusive(why) => format!("? {why}"),
    }
}

fn main() {
    let gains = Gains::new(1.0, 22.0, 0.8).expect("valid gains");
    let boxes = [
        ParamBox::new(0.6, 0.6, 0.0, 0.05).expect("box"),
        ParamBox::new(0.6, 0.6, 0.0, 0.1).expect("box"),
        ParamBox::new(0.3, 0.3, 0.0, 0.5).expect("box"),
    ];
    let radii = [0.02, 0.05, 0.1, 0.2, 0.3, 0.5];
    // log-spaced radii from 0.005 up to 3.1 (the heading extent must stay below π)
    let grid: Vec<f64> = (0..=32)
        .map(|k| 0.005 * (620f64).powf(k as f64 / 32.0))
        .collect();
    type DomainOf = fn(f64) -> E1Domain;
    let kinds: [(&str, DomainOf); 1] = [("box", E1Domain::ball)];
    for b in &boxes {
        let e0 = survey(&e0_vertices(&gains, b));
        println!(
            "\n=== mu = M_v = {}, M_omega = {}, M_sigma = {}: delta = {:.3}; E0 rho = {} ===",
            b.m_v(),
            b.m_omega(),
            b.m_sigma(),
            b.delta(),
            match e0 {
                Answer::Rho(r) => format!("{r:.3e}"),
                _ => "none".into(),
            }
        );
        print!("{:<14} {:<5}", "factorization", "dom");
        for d in radii {
            print!(" | d={d:<17}");
        }
        println!(" | sup_d rho*d (at d), largest grid d with a CQLF, verdict");
        for fac in Factorization::ALL {
            for (kname, dom) in kinds {
                print!("{:<14} {:<5}", fac.name(), kname);
                for d in radii {
                    let ans = match e1_intervals(&gains, b, &dom(d), fac) {
                        Ok(iv) => survey(&e1_vertices(&gains, &iv, fac)),
                        Err(_) => Answer::Inconclusive("domain"),
                    };
                    print!(" | {:<19}", fmt(&ans, d));
                }
                let mut sup = (0.0f64, 0.0f64);
                let mut largest = 0.0f64;
                for &d in &grid {
                    if let Ok(iv) = e1_intervals(&gains, b, &dom(d), fac) {
                        if let Answer::Rho(r) = survey(&e1_vertices(&gains, &iv, fac)) {
                            largest = largest.max(d);
                            if r * d > sup.0 {
                                sup = (r * d, d);
                            }
                        }
                    }
                }
                println!(
                    " | {:.3e} (d={:.3}) CQLF up to d={:.3}  {}",
                    sup.0,
                    sup.1,
                    largest,
                    if sup.0 > b.delta() {
                        "delta < sup: certifiable"
                    } else {
                        "delta >= sup: not by Lemma 1"
                    }
                );
            }
        }
    }
    println!("\nentries: rho(d) (rho(d)*d); rho are f64 estimates of the best Lemma 1 rho (not certified).");
    println!(
        "bound: 0 lies in every domain, so the E1 hull contains the E0 vertices and rho(d) <= rho_E0;\n\
         with d < pi this gives sup_d rho(d)*d < pi*rho_E0 for every factorization."
    );
}
