//! Certify Simulation II's box on the **true** (nonlinear) dynamics from the library: the
//! straight 0.6 m/s line with |σ| ≤ 0.1, the search `certify --nonlinear` runs
//! ([`NonlinearPlan::certify`]), the best certificate written as JSON, read back and re-proven
//! exactly by `verify` (branch and bound over the shell, exact rational checks).
//!
//! Run: `cargo run --release --example nonlinear_certificate [-- OUT.json]` (about 10 s; the
//! default file is `nonlinear-certificate.json` in the working directory).

use slipcert::{
    certify_nonlinear, verify, BranchStatus, CertificateFile, Event, Gains, NonlinearPlan, ParamBox,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "nonlinear-certificate.json".into());
    let pbox = ParamBox::new(0.6, 0.6, 0.0, 0.1)?; // μ = M_v = 0.6, M_ω = 0, M_σ = 0.1
    let mut steps = 0;
    let outcome = certify_nonlinear(&Gains::PAPER, &pbox, &NonlinearPlan::certify(), |e| {
        if let Event::Step { .. } = e {
            steps += 1;
        }
    })?;
    for b in &outcome.branches {
        let status = match &b.status {
            BranchStatus::Certified(_) => "certified".to_string(),
            BranchStatus::SameAsWalk => "the quadratic's own V".to_string(),
            BranchStatus::NoSeed => "no seed from the quadratic".to_string(),
            BranchStatus::NoneFound { reached, stop, .. } => {
                format!("none found beyond M_σ = {reached} ({stop})")
            }
            other => format!("{other:?}"),
        };
        println!("{:<9} {status}", b.basis.name());
    }
    let Some(cert) = outcome.certificate() else {
        println!("no certificate (none found: not a proof that none exists)");
        std::process::exit(1);
    };
    let file = CertificateFile {
        certificates: vec![cert.clone()],
    };
    std::fs::write(&out, file.to_json())?;
    // what a reader of the file does: parse it and re-prove every claim
    let back = CertificateFile::from_json(&std::fs::read_to_string(&out)?)?;
    let report = verify(&back.certificates[0])?;
    let claims = back.certificates[0]
        .shell_claims()
        .expect("a shell certificate");
    println!(
        "best: {} basis, ultimately ‖e‖ ≤ {:.4}, |e_i| ≤ [{:.4}, {:.4}, {:.4}] on the true dynamics",
        claims.basis.name(),
        claims.radius,
        claims.component_bounds[0],
        claims.component_bounds[1],
        claims.component_bounds[2]
    );
    println!(
        "{} attempted steps, {} SDP solves, {:.1} s; written to {out}; verify: {}",
        steps,
        outcome.solves,
        outcome.time_s,
        if report.is_valid() {
            "valid"
        } else {
            "INVALID"
        }
    );
    if !report.is_valid() {
        std::process::exit(1);
    }
    Ok(())
}
