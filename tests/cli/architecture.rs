//! The dependency rule of the library, checked on the source: imports run one way,
//!
//! ```text
//! model → exact, interval → embedding → lmi → certificate → analysis → (binary) cli
//! ```
//!
//! with `ode` (imports nothing of the crate), `sim` (model, ode) and `plot` (nothing) beside,
//! and no circle of files; inside `certificate/` the floors of [`certificate_floor`]. Test code
//! (`#[cfg(test)]` items, `tests.rs` and `proptests.rs` files) is exempt.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The modules each top-level module may import (besides itself).
fn allowed(module: &str) -> Option<&'static [&'static str]> {
    Some(match module {
        "model" | "ode" | "plot" => &[],
        "exact" => &["model"],
        "interval" => &["model", "exact"],
        "embedding" => &["model", "exact", "interval"],
        "lmi" => &["model", "exact", "interval", "embedding"],
        "certificate" => &["model", "exact", "interval", "embedding", "lmi"],
        "sim" => &["model", "ode"],
        "analysis" => &[
            "model",
            "exact",
            "interval",
            "embedding",
            "lmi",
            "certificate",
            "ode",
            "sim",
        ],
        _ => return None,
    })
}

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The library files (not the binary's `main.rs` and `cli/`, not test files), relative to `src/`.
fn library_files() -> Vec<PathBuf> {
    let mut all = Vec::new();
    rust_files(&src(), &mut all);
    let mut out: Vec<PathBuf> = all
        .into_iter()
        .map(|p| p.strip_prefix(src()).unwrap().to_path_buf())
        .filter(|p| {
            let s = p.to_string_lossy();
            !(s == "main.rs"
                || s.starts_with("cli/")
                || p.file_name()
                    .is_some_and(|n| n.to_string_lossy().ends_with("tests.rs"))
                || p.components().any(|c| c.as_os_str() == "tests"))
        })
        .collect();
    out.sort();
    out
}

/// The source with comment lines and `#[cfg(test)]` items (a `mod x;` line, or a braced
/// block) removed.
fn without_tests(text: &str) -> String {
    let mut out = String::new();
    let mut lines = text.lines().peekable();
    while let Some(line) = lines.next() {
        if line.trim_start().starts_with("//") {
            continue; // comments and doc links are no imports
        }
        if line.trim() != "#[cfg(test)]" {
            out.push_str(line);
            out.push('\n');
            continue;
        }
        // skip the item the attribute applies to
        let mut depth: i64 = 0;
        let mut opened = false;
        for item in lines.by_ref() {
            for ch in item.chars() {
                match ch {
                    '{' => {
                        depth += 1;
                        opened = true;
                    }
                    '}' => depth -= 1,
                    _ => {}
                }
            }
            if (opened && depth <= 0) || (!opened && item.trim_end().ends_with(';')) {
                break;
            }
        }
    }
    out
}

/// The module path (`["certificate", "lemma1"]`) a file defines.
fn module_of(file: &Path) -> Vec<String> {
    let mut parts: Vec<String> = file
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    let last = parts.pop().unwrap();
    let stem = last.trim_end_matches(".rs");
    if stem != "mod" && stem != "lib" {
        parts.push(stem.to_string());
    }
    parts
}

/// Every `crate::a::b…` and `super::…` path in the code, resolved to absolute module paths.
fn imported_paths(file: &Path, code: &str) -> Vec<Vec<String>> {
    let here = module_of(file);
    let mut out = Vec::new();
    let bytes: Vec<char> = code.chars().collect();
    let mut i = 0;
    while i < bytes.len() {
        let rest: String = bytes[i..bytes.len().min(i + 7)].iter().collect();
        let boundary = i == 0 || !(bytes[i - 1].is_alphanumeric() || bytes[i - 1] == '_');
        if boundary && (rest.starts_with("crate::") || rest.starts_with("super::")) {
            let mut j = i;
            let mut path = String::new();
            while j < bytes.len()
                && (bytes[j].is_alphanumeric() || bytes[j] == '_' || bytes[j] == ':')
            {
                path.push(bytes[j]);
                j += 1;
            }
            let segs: Vec<&str> = path.split("::").filter(|s| !s.is_empty()).collect();
            let mut abs: Vec<String> = Vec::new();
            let mut k = 0;
            if segs.first() == Some(&"crate") {
                k = 1;
            } else {
                // `super` climbs from this file's module (in a mod.rs: from its folder's module)
                abs = here.clone();
                while segs.get(k) == Some(&"super") {
                    abs.pop();
                    k += 1;
                }
            }
            abs.extend(segs[k..].iter().map(|s| s.to_string()));
            out.push(abs);
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

/// The library file a module path lands in (the longest prefix that is a file).
fn file_of(path: &[String], files: &BTreeSet<PathBuf>) -> Option<PathBuf> {
    for n in (1..=path.len()).rev() {
        let base: PathBuf = path[..n].iter().collect();
        for cand in [base.with_extension("rs"), base.join("mod.rs")] {
            if files.contains(&cand) {
                return Some(cand);
            }
        }
    }
    None
}

#[test]
fn library_imports_run_one_way_and_form_no_circle() {
    let files = library_files();
    let set: BTreeSet<PathBuf> = files.iter().cloned().collect();
    let mut wrong = Vec::new();
    let mut edges: BTreeMap<PathBuf, BTreeSet<PathBuf>> = BTreeMap::new();
    for f in &files {
        if f == Path::new("lib.rs") {
            continue;
        }
        let code = without_tests(&std::fs::read_to_string(src().join(f)).unwrap());
        let me = module_of(f);
        let top = me[0].clone();
        let Some(ok) = allowed(&top) else {
            wrong.push(format!(
                "{}: top-level module `{top}` has no place in the order",
                f.display()
            ));
            continue;
        };
        for p in imported_paths(f, &code) {
            let Some(target_top) = p.first() else {
                continue;
            };
            if *target_top != top && !ok.contains(&target_top.as_str()) {
                wrong.push(format!(
                    "{}: imports crate::{} (a `{top}` file may import only {ok:?})",
                    f.display(),
                    p.join("::")
                ));
            }
            if let Some(t) = file_of(&p, &set) {
                // a face (mod.rs) naming its own children is a re-export, not a dependency
                let face_of_child = f.file_name().is_some_and(|n| n == "mod.rs")
                    && t.starts_with(f.parent().unwrap());
                if t != *f && !face_of_child {
                    edges.entry(f.clone()).or_default().insert(t);
                }
            }
        }
    }
    // circles of files: depth-first search for a back edge
    fn visit(
        n: &PathBuf,
        edges: &BTreeMap<PathBuf, BTreeSet<PathBuf>>,
        state: &mut BTreeMap<PathBuf, u8>,
        stack: &mut Vec<PathBuf>,
        circles: &mut Vec<String>,
    ) {
        state.insert(n.clone(), 1);
        stack.push(n.clone());
        for m in edges.get(n).into_iter().flatten() {
            match state.get(m).copied().unwrap_or(0) {
                0 => visit(m, edges, state, stack, circles),
                1 => {
                    let from = stack.iter().position(|x| x == m).unwrap();
                    let names: Vec<String> = stack[from..]
                        .iter()
                        .map(|p| p.display().to_string())
                        .collect();
                    circles.push(format!("circle: {} -> {}", names.join(" -> "), m.display()));
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n.clone(), 2);
    }
    let mut state = BTreeMap::new();
    let mut circles = Vec::new();
    for f in &files {
        if state.get(f).copied().unwrap_or(0) == 0 {
            visit(f, &edges, &mut state, &mut Vec::new(), &mut circles);
        }
    }
    wrong.extend(circles);
    assert!(
        wrong.is_empty(),
        "the dependency rule is broken:\n{}",
        wrong.join("\n")
    );
}

/// The floors inside `certificate/`: what a certificate claims and how it is checked below,
/// the searches that produce certificates above. A file may import only its own submodule and
/// the submodules on lower floors — never the face (`certificate/mod.rs`) it stands under.
fn certificate_floor(sub: &str) -> Option<u8> {
    Some(match sub {
        // vocabulary: errors, the polynomial bases and candidates, the shared 1-d search
        "error" | "golden" | "basis" | "rays" => 1,
        // the file format; the rigorous branch-and-bound verifier of shell claims
        "format" | "bnb" => 2,
        // what a certificate promises; the exact re-check of every claim
        "guarantee" | "verify" => 3,
        // the searches on polytopic models, each exported through `verify`
        "lemma1" | "ellipsoid" => 4,
        // the search on the true dynamics (seeded by the E1 ellipsoid)
        "shell" => 5,
        _ => return None,
    })
}

/// The imports inside `certificate/` that break [`certificate_floor`]'s order.
fn certificate_layering_errors(file: &Path, code: &str) -> Vec<String> {
    let me = module_of(file);
    if me.first().map(String::as_str) != Some("certificate") || me.len() < 2 {
        return Vec::new(); // outside, or the face itself
    }
    let own = me[1].as_str();
    let Some(floor) = certificate_floor(own) else {
        return vec![format!(
            "{}: `certificate::{own}` has no floor",
            file.display()
        )];
    };
    let mut wrong = Vec::new();
    for p in imported_paths(file, code) {
        if p.first().map(String::as_str) != Some("certificate") {
            continue;
        }
        let Some(target) = p.get(1) else {
            continue;
        };
        if target == own {
            continue;
        }
        match certificate_floor(target) {
            Some(t) if t < floor => {}
            Some(t) => wrong.push(format!(
                "{}: imports crate::{} (floor {t}) from floor {floor}",
                file.display(),
                p.join("::")
            )),
            // `crate::certificate::X` with X a re-export of the face: the face stands above
            None => wrong.push(format!(
                "{}: imports crate::{} through the face `certificate/mod.rs`",
                file.display(),
                p.join("::")
            )),
        }
    }
    wrong
}

#[test]
fn imports_inside_certificate_run_down_from_the_searches_to_the_claims() {
    let mut wrong = Vec::new();
    for f in library_files() {
        let code = without_tests(&std::fs::read_to_string(src().join(&f)).unwrap());
        wrong.extend(certificate_layering_errors(&f, &code));
    }
    assert!(
        wrong.is_empty(),
        "imports inside certificate/ run back up:\n{}",
        wrong.join("\n")
    );
    // the checker sees a wrong import: the verifier may not import a search
    let bad = certificate_layering_errors(
        Path::new("certificate/verify/shell.rs"),
        "use crate::certificate::shell::continuation::X;\nuse super::super::bnb::Y;\n",
    );
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert!(
        bad[0].contains("certificate::shell::continuation"),
        "{bad:?}"
    );
    let face = certificate_layering_errors(
        Path::new("certificate/format.rs"),
        "use crate::certificate::Certificate;\n",
    );
    assert_eq!(face.len(), 1, "{face:?}");
}

#[test]
fn the_checker_sees_a_wrong_import() {
    // the checker itself must catch what it is for
    let code = "use crate::certificate::exact::Q;\nfn f() { crate::embedding::e1::x(); }\n";
    let paths = imported_paths(Path::new("embedding/e1.rs"), code);
    assert_eq!(paths[0], ["certificate", "exact", "Q"]);
    assert!(!allowed("embedding").unwrap().contains(&"certificate"));
    let stripped = without_tests(
        "use crate::a::B;\n#[cfg(test)]\nmod tests {\n    use crate::sim::X;\n}\nfn g() {}\n",
    );
    assert!(!stripped.contains("sim"));
    assert!(stripped.contains("fn g"));
    let stripped = without_tests(
        "/// see [`crate::cli::x`]\n#[cfg(test)]\nmod tests;\nuse crate::model::Gains;\n",
    );
    assert!(!stripped.contains("cli"));
    assert!(stripped.contains("model"));
    let sup = imported_paths(
        Path::new("certificate/ellipsoid/search.rs"),
        "use super::super::format::X;",
    );
    assert_eq!(sup[0], ["certificate", "format", "X"]);
}

/// The names of the `[dependencies]` of a Cargo.toml (not dev- or build-dependencies), with
/// `-` read as `_` as in paths.
fn dependency_names(toml: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut inside = false;
    for line in toml.lines().map(str::trim) {
        if line.starts_with('[') {
            inside = line == "[dependencies]";
        } else if inside {
            if let Some((name, _)) = line.split_once('=') {
                let name = name.trim();
                if !name.is_empty() && !name.starts_with('#') {
                    out.insert(name.replace('-', "_"));
                }
            }
        }
    }
    out
}

/// The crates `src/cli` and `main.rs` name (outside test code) that the fuzz manifest
/// `fuzz_toml` does not depend on, each with a file that names it.
fn missing_from_fuzz(fuzz_toml: &str) -> BTreeSet<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let main_deps = dependency_names(&std::fs::read_to_string(root.join("Cargo.toml")).unwrap());
    let fuzz_deps = dependency_names(fuzz_toml);
    let mut files = Vec::new();
    rust_files(&src().join("cli"), &mut files);
    files.push(src().join("main.rs"));
    let mut missing = BTreeSet::new();
    for f in &files {
        let code = without_tests(&std::fs::read_to_string(f).unwrap());
        for dep in main_deps.difference(&fuzz_deps) {
            let named = code.match_indices(&format!("{dep}::")).any(|(i, _)| {
                // a path that starts with the crate's name, not one that ends with it
                !code[..i]
                    .chars()
                    .next_back()
                    .is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':')
            });
            if named {
                missing.insert(format!("{dep} (named in {})", f.display()));
            }
        }
    }
    missing
}

/// `fuzz/` compiles `src/cli` into its harness by path (fuzz/src/lib.rs), so every crate the
/// binary's code names must be a dependency of the fuzz crate too — else the documented fuzz
/// run does not build (it did not: `rayon` and `serde` were missing after src/cli began to use
/// them, and nothing in `cargo test` builds the nightly-only fuzz workspace).
#[test]
fn the_fuzz_crate_depends_on_every_crate_the_cli_names() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let fuzz_toml = std::fs::read_to_string(root.join("fuzz/Cargo.toml")).unwrap();
    let missing = missing_from_fuzz(&fuzz_toml);
    assert!(
        missing.is_empty(),
        "fuzz/Cargo.toml lacks what src/cli uses: {missing:?}"
    );
    // the check sees a dependency taken away (src/cli names rayon in several files)
    let without: String = fuzz_toml
        .lines()
        .filter(|l| !l.trim_start().starts_with("rayon"))
        .map(|l| format!("{l}\n"))
        .collect();
    let missing = missing_from_fuzz(&without);
    assert!(
        !missing.is_empty() && missing.iter().all(|m| m.starts_with("rayon ")),
        "{missing:?}"
    );
}
