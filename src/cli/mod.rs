//! Command-line interface: the only module that knows clap, stdout and exit codes.
//!
//! Exit codes (as ripgrep): 0 = yes (certificate found, certificate valid, run finished),
//! 1 = the answer is no (no certificate exists, a claim fails, a bound was broken),
//! 2 = bad input or I/O error (one line on stderr naming the value and the rule).
//!
//! Standard output closed by its reader (`slipcert paper | head -1`) ends the run quietly
//! with exit code 0, as ripgrep does: the reader has what it wanted. Every `print!` and
//! `println!` of the command line goes through the two macros below, which decide by the
//! write's `io::ErrorKind`.

/// The command line's `print!`: std's, except that a write to a closed pipe
/// (`io::ErrorKind::BrokenPipe`) exits quietly (code 0) instead of panicking. Any other write
/// error panics as std's does. Defined before the `mod` lines, it shadows std's `print!` in
/// this file and in every module below it (textual scope), so no call site names it.
macro_rules! print {
    ($($arg:tt)*) => {
        match ::std::io::Write::write_fmt(&mut ::std::io::stdout(), format_args!($($arg)*)) {
            Ok(()) => {}
            Err(e) if e.kind() == ::std::io::ErrorKind::BrokenPipe => ::std::process::exit(0),
            Err(e) => panic!("failed printing to stdout: {e}"),
        }
    };
}

/// The command line's `println!`: the `print!` above with a newline (std's `println!`
/// shadowed the same way).
macro_rules! println {
    () => {
        print!("\n")
    };
    ($($arg:tt)*) => {
        print!("{}\n", format_args!($($arg)*))
    };
}

pub(crate) mod args;
mod certify;
mod equilibrium;
mod falsify;
mod falsify_box;
mod frontier;
mod io;
mod merge;
mod paper;
mod progress;
mod shard;
mod simulate;
mod stability_map;
mod tune;
mod verify;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// slipcert: computable robustness certificates for a differential-drive robot under lateral slip.
#[derive(Debug, Parser)]
#[command(name = "slipcert", version, about, long_about = None)]
pub struct Cli {
    /// The subcommand to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Search certificates for a box: Lemma 1 (common quadratic Lyapunov function), an
    /// invariant ellipsoid, or both (`--method`); proofs that none exists are checked too.
    Certify(certify::CertifyArgs),
    /// Re-check a certificate file exactly (rational arithmetic).
    Verify(verify::VerifyArgs),
    /// Largest M_σ with a certificate, by bisection (admissibility frontier).
    Frontier(frontier::FrontierArgs),
    /// Simulate the robot under lateral slip (one of the paper's scenarios or your own setup).
    Simulate(simulate::SimulateArgs),
    /// Try hard to break a certificate with adversarial slip (trusts the file: does not verify).
    Falsify(falsify::FalsifyArgs),
    /// Reproduce the paper: five simulations, Table 2 side by side, all figures, equilibria,
    /// certificates; writes report.html, report.json, table2.csv and the certificates too.
    Paper(paper::PaperArgs),
    /// Every equilibrium on a straight reference with constant slip (eigenvalues, kind, what the
    /// simulator does near it); --critical: the stability boundary along σ or v_ref.
    Equilibrium(equilibrium::EquilibriumArgs),
    /// Stability of the straight-line equilibrium over a (v_ref, σ) grid, the Hopf curve, the
    /// paper's operating points.
    StabilityMap(stability_map::StabilityMapArgs),
    /// Combine the shard files of a sharded sweep (stability-map, frontier --map) into exactly
    /// what the unsharded command prints.
    Merge(shard::MergeArgs),
    /// Search the gains (k1, k2, k3) for the best certified objective on a box (grid, then
    /// pattern search on log-gains); compares with the baseline gains and the paper's rule (17).
    Tune(tune::TuneArgs),
}

/// Parses the command line, runs the subcommand and maps the outcome to an exit code.
/// Errors (bad input, I/O) print one line `error: …` on stderr and exit 2.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            return match parse_error_line(&e) {
                None => {
                    let _ = e.print();
                    ExitCode::SUCCESS
                }
                Some(line) => {
                    eprintln!("{line}");
                    ExitCode::from(2)
                }
            };
        }
    };
    match run(&cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", one_line(&e));
            ExitCode::from(2)
        }
    }
}

/// What `main` prints for a failed parse: `None` for `--help`/`--version` (clap prints them,
/// exit 0), else the one line of the error (exit 2). Public so that the fuzz target of the
/// argument parser (fuzz/src/lib.rs) checks exactly what the binary prints.
pub fn parse_error_line(e: &clap::Error) -> Option<String> {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => None,
        _ => Some(clap_one_line(&e.to_string())),
    }
}

/// clap's message in one line: its lines joined (a missing argument is named on the second
/// line: "the following required arguments were not provided:" / "<FILE>"), without the usage
/// and "For more information" hints.
fn clap_one_line(msg: &str) -> String {
    let parts: Vec<&str> = msg
        .lines()
        .map(str::trim)
        .take_while(|l| !l.starts_with("Usage:"))
        .filter(|l| {
            !l.is_empty() && !l.starts_with("tip:") && !l.starts_with("For more information")
        })
        .collect();
    if parts.is_empty() {
        "error: invalid arguments".to_string()
    } else {
        parts.join(" ")
    }
}

/// Flattens an error chain into one line: `outer: inner: …`. A cause whose message the line
/// already ends with (an error that both shows its source and exposes it) is not repeated.
fn one_line(e: &anyhow::Error) -> String {
    let mut line = String::new();
    for c in e.chain() {
        let m = c.to_string();
        if line.is_empty() {
            line = m;
        } else if !line.ends_with(&m) {
            line.push_str(": ");
            line.push_str(&m);
        }
    }
    line.replace('\n', " ")
}

/// Dispatches a parsed command line. `Ok(code)` carries 0 or 1; `Err` is bad input / I/O (exit 2).
pub fn run(cli: &Cli) -> anyhow::Result<ExitCode> {
    match &cli.command {
        Command::Certify(a) => certify::run(a),
        Command::Verify(a) => verify::run(a),
        Command::Frontier(a) => frontier::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Paper(a) => paper::run(a),
        Command::Falsify(a) => falsify::run(a),
        Command::Equilibrium(a) => equilibrium::run(a),
        Command::StabilityMap(a) => stability_map::run(a),
        Command::Merge(a) => merge::run(a),
        Command::Tune(a) => tune::run(a),
    }
}

#[cfg(test)]
mod tests {
    use super::one_line;

    #[derive(Debug, thiserror::Error)]
    #[error("integration failed: {0}")]
    struct Shows(#[source] Inner);

    #[derive(Debug, thiserror::Error)]
    #[error("too many steps")]
    struct Inner;

    #[test]
    fn a_cause_the_message_already_shows_is_not_repeated() {
        let e = anyhow::Error::new(Shows(Inner)).context("equilibrium");
        assert_eq!(
            one_line(&e),
            "equilibrium: integration failed: too many steps"
        );
        let e = anyhow::Error::new(Inner)
            .context("simulate")
            .context("scenario II");
        assert_eq!(one_line(&e), "scenario II: simulate: too many steps");
    }
}
