//! `slipcert verify FILE`: the exact re-check of a certificate.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use slipcert::certificate::verify::verify;

/// Arguments of `slipcert verify`.
#[derive(Debug, Clone, Args)]
pub struct VerifyArgs {
    /// The certificate file (JSON).
    pub file: PathBuf,
    /// Print one JSON object with every check instead of the summary.
    #[arg(long)]
    pub json: bool,
}

/// Exit 0 when every claim holds exactly, 1 when one fails, `Err` (exit 2) when the file is
/// unreadable, malformed or of another schema.
pub fn run(args: &VerifyArgs) -> anyhow::Result<ExitCode> {
    let file = super::certify::read_certificates(&args.file)?;
    let mut reports = Vec::new();
    for (i, cert) in file.certificates.iter().enumerate() {
        let r = verify(cert).map_err(|e| {
            if file.certificates.len() == 1 {
                anyhow::anyhow!("{}: {e}", args.file.display())
            } else {
                anyhow::anyhow!("{}: certificates[{i}]: {e}", args.file.display())
            }
        })?;
        reports.push((cert.method(), cert.embedding, r, cert.informational_keys()));
    }
    let valid = reports.iter().all(|(_, _, r, _)| r.is_valid());
    if args.json {
        let list: Vec<_> = reports
            .iter()
            .map(|(m, e, r, info)| {
                let checks: Vec<_> = r
                    .checks
                    .iter()
                    .map(|c| serde_json::json!({"claim": c.claim, "passed": c.passed, "detail": c.detail}))
                    .collect();
                serde_json::json!({"method": m, "embedding": e, "valid": r.is_valid(), "checks": checks, "informational": info})
            })
            .collect();
        let v = serde_json::json!({"file": args.file.display().to_string(), "valid": valid, "certificates": list});
        println!("{v}");
    } else {
        let (mut total, mut failed) = (0, 0);
        for (m, e, r, info) in &reports {
            if reports.len() > 1 {
                println!("— {m} certificate ({e})");
            }
            for c in &r.checks {
                println!(
                    "{} {}: {}",
                    if c.passed { "ok  " } else { "FAIL" },
                    c.claim,
                    c.detail
                );
            }
            println!(
                "info informational, not claims (not checked): {}",
                info.join(", ")
            );
            total += r.checks.len();
            failed += r.failures().count();
        }
        if failed == 0 {
            println!(
                "{}: valid ({total} claims checked exactly)",
                args.file.display()
            );
        } else {
            println!(
                "{}: INVALID ({failed} of {total} claims fail)",
                args.file.display()
            );
        }
    }
    Ok(if valid {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
