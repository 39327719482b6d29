//! `slipcert verify FILE`: the exact re-check of a certificate.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::certificate::verify_certificate;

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
    let cert = super::certify::read_certificate(&args.file)?;
    let report = verify_certificate(&cert).map_err(|e| anyhow::anyhow!("{}: {e}", args.file.display()))?;
    if args.json {
        let checks: Vec<_> = report
            .checks
            .iter()
            .map(|c| serde_json::json!({"claim": c.claim, "passed": c.passed, "detail": c.detail}))
            .collect();
        let v = serde_json::json!({"file": args.file.display().to_string(), "valid": report.is_valid(), "checks": checks});
        println!("{v}");
    } else {
        for c in &report.checks {
            println!("{} {}: {}", if c.passed { "ok  " } else { "FAIL" }, c.claim, c.detail);
        }
        let failed = report.failures().count();
        if failed == 0 {
            println!("{}: valid ({} claims checked exactly)", args.file.display(), report.checks.len());
        } else {
            println!("{}: INVALID ({failed} of {} claims fail)", args.file.display(), report.checks.len());
        }
    }
    Ok(if report.is_valid() { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
