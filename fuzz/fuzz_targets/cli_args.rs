//! Bytes → argument list → the binary's argument parser and value rules (fuzz/src/lib.rs).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = slipcert_fuzz::cli_args(data);
});
