//! Command-line interface (being written).

/// Runs the CLI; returns the process exit code.
pub fn main() -> std::process::ExitCode {
    std::process::ExitCode::SUCCESS
}
