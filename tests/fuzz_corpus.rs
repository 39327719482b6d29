//! The fuzz corpora on stable: every file of `fuzz/corpus/<target>/` goes through the very
//! function its cargo-fuzz target calls (`fuzz/src/lib.rs`, included here), which must not
//! panic and must answer in bounded time. The targets themselves need nightly (`fuzz/`).

use std::path::Path;
use std::time::{Duration, Instant};

#[allow(dead_code)]
#[path = "../fuzz/src/lib.rs"]
mod harness;

/// Per file. `verify` answers every hostile file in well under 1 s in release; the bound is
/// loose for debug builds and a loaded machine — a stall (the 15 s E1 certificate of issue 10)
/// still fails it.
const BOUND: Duration = Duration::from_secs(5);

fn corpus(target: &str) -> Vec<(String, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/corpus")
        .join(target);
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("directory entry").path())
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&p).expect("corpus file"))
        })
        .collect()
}

fn timed<T>(name: &str, f: impl FnOnce() -> T) -> T {
    let t = Instant::now();
    let r = f();
    assert!(
        t.elapsed() < BOUND,
        "{name}: {:?} (bound {BOUND:?})",
        t.elapsed()
    );
    r
}

#[test]
fn parse_verify_corpus_never_panics_and_answers_in_bounded_time() {
    let files = corpus("parse_verify");
    assert!(files.len() >= 30, "{} files", files.len());
    let mut valid = 0;
    for (name, bytes) in &files {
        let r = timed(name, || harness::parse_and_verify(bytes));
        // the committed certificates are seeds that must verify: a harness that refused
        // everything (or a verifier that did) would be caught here
        if !name.starts_with("bad-") {
            assert_eq!(r, Some(true), "{name}");
        }
        valid += usize::from(r == Some(true));
    }
    // among the hostile files some are refused (exit 2) and some are false claims (exit 1)
    let refused = files
        .iter()
        .filter(|(n, b)| n.starts_with("bad-") && harness::parse_and_verify(b).is_none())
        .count();
    assert!(refused >= 5 && valid < files.len(), "refused {refused}");
}

#[test]
fn cli_args_corpus_never_panics_and_answers_in_bounded_time() {
    let files = corpus("cli_args");
    assert!(files.len() >= 20, "{} files", files.len());
    let mut parsed = 0;
    for (name, bytes) in &files {
        parsed += usize::from(timed(name, || harness::cli_args(bytes)));
    }
    // both outcomes occur: seeds that parse (then fail in the command's own limits) and seeds
    // clap refuses with one line
    assert!(parsed >= 5 && parsed < files.len(), "parsed {parsed}");
    assert!(harness::cli_args(b"verify\nx.json"));
    assert!(!harness::cli_args(b"frontier\n--tol\n-1"));
}
