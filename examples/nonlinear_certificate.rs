//! Certify Simulation II's box on the **true** (nonlinear) dynamics from the library: the
//! straight 0.6 m/s line with |σ| ≤ 0.1, the search `certify --nonlinear` runs
//! ([`NonlinearPlan::certify`]), the best certificate written as JSON, read back and re-proven
//! exactly by `verify` (branch and bound over the shell, exact rational checks).
//!
//! Run: `cargo run --release --example nonlinear_certificate [-- OUT.json]` (about 10 s; the
//! default file is `nonlinear-certificate.json` in the working directory). `cargo test` runs it
//! too (its test below; `test = true` in Cargo.toml).

use slipcert::{
    certify_nonlinear, verify, BranchStatus, CertificateFile, Event, Gains, NonlinearPlan, ParamBox,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "nonlinear-certificate.json".into());
    if !certify_ii(&out)? {
        std::process::exit(1);
    }
    Ok(())
}

/// Certifies II's box, writes the best certificate to `out`, re-verifies the file; whether
/// it was valid.
fn certify_ii(out: &str) -> Result<bool, Box<dyn std::error::Error>> {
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
        return Ok(false);
    };
    let file = CertificateFile {
        certificates: vec![cert.clone()],
    };
    std::fs::write(out, file.to_json())?;
    // what a reader of the file does: parse it and re-prove every claim
    let back = CertificateFile::from_json(&std::fs::read_to_string(out)?)?;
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
    Ok(report.is_valid())
}

#[cfg(test)]
mod tests {
    /// The example's whole run: II's box certified on the true dynamics (the quartic, the
    /// bound `certify --nonlinear` states for this box), the file written and valid.
    #[test]
    fn certifies_iis_box_and_its_file_verifies() {
        let dir = std::env::temp_dir().join(format!("slipcert-example-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join("ii.json");
        assert!(super::certify_ii(out.to_str().unwrap()).unwrap());
        let f =
            slipcert::CertificateFile::from_json(&std::fs::read_to_string(&out).unwrap()).unwrap();
        let c = f.certificates[0].shell_claims().unwrap();
        assert_eq!(c.basis, slipcert::Basis::Quartic);
        assert!(c.radius < 0.5, "{}", c.radius);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
