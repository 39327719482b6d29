fn main() -> std::process::ExitCode {
    slipcert::cli::main()
}
