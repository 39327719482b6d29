//! Certify a box, write the certificate as JSON, read it back, verify it exactly, and attack
//! it with adversarial slip — using only the crate's public re-exports.
//!
//! Lemma 1 on the linearization E0 of the box μ = 0.1, M_v = 0.6, M_ω = 0.7, M_σ = 0.1
//! (docs/math.md §3), then an invariant attracting ellipsoid (docs/math.md §4) for the
//! straight box v_ref = 0.6, M_σ = 0.1 of the paper's simulation II.
//! Run: `cargo run --release --example certify_and_verify`.

use slipcert::{
    certify, certify_ellipsoid, falsify, verify, CertificateFile, EllipsoidConfig,
    EllipsoidOutcome, FalsifyConfig, Gains, Lemma1Config, Lemma1Outcome, ParamBox,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let gains = Gains::PAPER;

    // Lemma 1 on E0
    let pbox = ParamBox::new(0.1, 0.6, 0.7, 0.1)?;
    let cfg = Lemma1Config {
        record_time: false,
        ..Lemma1Config::default()
    };
    let lemma1 = match certify(&gains, &pbox, &cfg)? {
        Lemma1Outcome::Certified(c) => *c,
        Lemma1Outcome::NoCertificate(no) => {
            println!("no common quadratic Lyapunov function: {:?}", no.evidence);
            return Ok(());
        }
        other => {
            println!("Lemma 1: {other:?}");
            return Ok(());
        }
    };
    let g = lemma1.guarantee();
    println!(
        "Lemma 1 ({}): ultimate bound {:?} (None: δ is too large for Lemma 1's domain)",
        g.validity, g.norm_bound
    );

    // the invariant ellipsoid on the straight box of simulation II
    let straight = ParamBox::new(0.6, 0.6, 0.0, 0.1)?;
    let ecfg = EllipsoidConfig {
        record_time: false,
        ..EllipsoidConfig::default()
    };
    let ellipsoid = match certify_ellipsoid(&gains, &straight, &ecfg)? {
        EllipsoidOutcome::Certified(c) => *c,
        other => {
            println!("ellipsoid: {other:?}");
            return Ok(());
        }
    };
    let g = ellipsoid.guarantee();
    println!(
        "ellipsoid ({}): ‖e‖ ≤ {:.4}, |e_i| ≤ {:?}, α = {:?}",
        g.validity,
        g.norm_bound.unwrap_or(f64::NAN),
        g.component_bounds,
        g.alpha
    );

    // write both as one file, read it back, check every claim exactly
    let path = std::env::temp_dir().join("slipcert-example-certificates.json");
    let file = CertificateFile {
        certificates: vec![lemma1, ellipsoid.clone()],
    };
    std::fs::write(&path, file.to_json())?;
    let read = CertificateFile::from_json(&std::fs::read_to_string(&path)?)?;
    for cert in &read.certificates {
        let report = verify(cert)?;
        println!(
            "verify {}: {} ({} checks)",
            cert.method().name(),
            if report.is_valid() {
                "valid"
            } else {
                "INVALID"
            },
            report.checks.len()
        );
    }

    // try to break the ellipsoid's bounds with admissible slip (a short run)
    let fcfg = FalsifyConfig {
        trials: 16,
        t_end: 60.0,
        late_window: 20.0,
        ..FalsifyConfig::default()
    };
    let report = falsify(&gains, &g, &fcfg, &|| {})?;
    println!(
        "falsify ({} trials of {} s): {:?}; largest late ‖e‖ found {:?}",
        fcfg.trials,
        fcfg.t_end,
        report.verdict,
        report.found_norm.map(|f| f.value)
    );
    Ok(())
}
