//! The functions the fuzz targets call. The main crate's stable test `tests/fuzz_corpus.rs`
//! includes this file and feeds every file of `fuzz/corpus/<target>/` through the same
//! functions, so the corpus runs in `cargo test` without nightly.

use slipcert::certificate::format::{CertificateFile, MAX_FILE_BYTES};
use slipcert::certificate::verify::verify;

/// The binary's command line, compiled in here so the target exercises its real clap parser,
/// the one-line error text `main` prints and the value rules of `cli::args`.
#[allow(dead_code, unused_imports)]
#[path = "../../src/cli/mod.rs"]
mod cli;

/// Longest argument list [`cli_args`] builds (more arguments only repeat the parser's work).
pub const MAX_ARGS: usize = 64;

/// Bytes → what `slipcert verify FILE` does with a file of these bytes: refuse more than
/// `MAX_FILE_BYTES` and non-UTF-8 (exit 2), read it as a certificate or a set
/// (`CertificateFile::from_json`: malformed, duplicate keys, unknown schema → exit 2), then the
/// exact check of every certificate. Returns whether every certificate was valid (`None`: the
/// file was refused as bad input). Must never panic, whatever the bytes.
pub fn parse_and_verify(data: &[u8]) -> Option<bool> {
    if data.len() as u64 > MAX_FILE_BYTES {
        return None;
    }
    let text = std::str::from_utf8(data).ok()?;
    let file = CertificateFile::from_json(text).ok()?;
    let mut valid = true;
    for cert in &file.certificates {
        let _ = cert.method();
        let _ = cert.informational_keys();
        match verify(cert) {
            Ok(r) => valid &= r.is_valid(),
            Err(_) => return None,
        }
    }
    Some(valid)
}

/// Bytes → argument list (one argument per line, a final newline ignored, at most [`MAX_ARGS`], bytes kept as they are,
/// so non-UTF-8 arguments reach clap as they would from a shell) → the binary's parser. A parse
/// error must give exactly one nonempty line (what `main` prints before exit 2). Every argument
/// is also fed to the value rules of `cli::args` (trials, seed, positive numbers, model values
/// and their message formatting). Returns whether the command line parsed. The commands
/// themselves are not run (that is the work, not the validation).
pub fn cli_args(data: &[u8]) -> bool {
    use clap::Parser;
    use std::ffi::OsString;
    use std::os::unix::ffi::OsStringExt;
    // a final newline ends the last argument rather than starting an empty one
    let data = data.strip_suffix(b"\n").unwrap_or(data);
    let args: Vec<OsString> = data
        .split(|&b| b == b'\n')
        .take(MAX_ARGS)
        .map(|a| OsString::from_vec(a.to_vec()))
        .collect();
    for a in args.iter().filter_map(|a| a.to_str()) {
        let _ = cli::args::parse_trials(a);
        let _ = cli::args::parse_seed(a);
        let _ = cli::args::parse_positive(a);
        if let Ok(x) = a.trim().parse::<f64>() {
            if let Err(e) = cli::args::model_value("value", x) {
                let msg = e.to_string();
                assert!(!msg.is_empty() && !msg.contains('\n'), "{msg:?}");
            }
            let _ = cli::args::short(x);
        }
    }
    let argv = std::iter::once(OsString::from("slipcert")).chain(args);
    match cli::Cli::try_parse_from(argv) {
        Ok(_) => true,
        Err(e) => {
            if let Some(line) = cli::parse_error_line(&e) {
                assert!(
                    !line.trim().is_empty() && !line.contains('\n'),
                    "not one line: {line:?}"
                );
            }
            false
        }
    }
}
