//! The `slipcert` command line: the binary owns the CLI; the library knows nothing of it.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
