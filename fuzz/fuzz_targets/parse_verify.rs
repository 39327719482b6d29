//! Bytes → certificate reader → exact verifier, as `slipcert verify` (fuzz/src/lib.rs).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = slipcert_fuzz::parse_and_verify(data);
});
