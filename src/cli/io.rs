//! File output that never leaves a half-written file behind, and never replaces what is not a
//! regular file.
//!
//! * A path that does not exist, or names a regular file, is written atomically: into a
//!   temporary file in the same folder, then renamed over the path.
//! * A symbolic link is followed: its target is written by the same rules, and the link stays.
//! * An existing device, FIFO or socket is written through (opened for writing, never created,
//!   truncated or renamed over): `--out /dev/stdout` works and `--out /dev/full` fails with the
//!   device's error instead of being replaced by a regular file.
//! * A folder is refused.

use std::io::Write;
use std::path::Path;

use anyhow::{bail, Context};

/// Writes `bytes` to `path` by the rules of the module docs. On any failure nothing at `path` has
/// changed (for a device or FIFO: nothing beyond what the device accepted) and no temporary file
/// is left.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let fail = || format!("cannot write {}", path.display());
    let is_link = std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink());
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => bail!("cannot write {}: it is a folder", path.display()),
        Ok(m) if !m.is_file() => {
            // device, FIFO, socket (also behind a link such as /dev/stdout): write through
            let mut f = std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .with_context(fail)?;
            f.write_all(bytes)
                .and_then(|_| f.flush())
                .with_context(fail)
        }
        Ok(_) if is_link => {
            let real = std::fs::canonicalize(path).with_context(fail)?;
            replace_regular(&real, bytes).with_context(fail)
        }
        Err(_) if is_link => bail!(
            "cannot write {}: it is a symbolic link to a missing file",
            path.display()
        ),
        _ => replace_regular(path, bytes).with_context(fail),
    }
}

/// Temporary file in the same folder, then `rename` over `path`; the temporary file is removed on
/// failure.
fn replace_regular(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file path"))?;
    let tmp = dir.join(format!(
        ".{}.tmp.{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Reads the text file at `path`, at most `max_bytes` of it (a larger file, or an endless
/// device such as `/dev/zero`, is refused without reading past the limit), and requires UTF-8.
pub fn read_text_limited(path: &Path, max_bytes: u64) -> anyhow::Result<String> {
    use std::io::Read;
    let fail = || format!("cannot read {}", path.display());
    if std::fs::metadata(path).is_ok_and(|m| m.is_dir()) {
        bail!("cannot read {}: it is a folder", path.display());
    }
    let f = std::fs::File::open(path).with_context(fail)?;
    let mut bytes = Vec::new();
    f.take(max_bytes + 1)
        .read_to_end(&mut bytes)
        .with_context(fail)?;
    if bytes.len() as u64 > max_bytes {
        bail!(
            "{}: larger than {max_bytes} bytes, the limit for this file",
            path.display()
        );
    }
    String::from_utf8(bytes).map_err(|e| {
        anyhow::anyhow!(
            "{}: not UTF-8 text (invalid byte at offset {})",
            path.display(),
            e.utf8_error().valid_up_to()
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_and_replaces() {
        let dir = std::env::temp_dir().join(format!("slipcert-io-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        let leftovers: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
        assert_eq!(leftovers.len(), 1);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn unwritable_folder_is_an_error_naming_the_path() {
        let p = Path::new("/nonexistent-slipcert-dir/x.json");
        let e = write_atomic(p, b"x").unwrap_err();
        assert!(e.to_string().contains("/nonexistent-slipcert-dir/x.json"));
    }

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("slipcert-io-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_symlink_is_written_through_and_stays_a_link() {
        let dir = scratch("link");
        let target = dir.join("real.json");
        std::fs::write(&target, b"old").unwrap();
        let link = dir.join("link.json");
        std::os::unix::fs::symlink("real.json", &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_fifo_is_written_through_not_replaced() {
        use std::os::unix::fs::FileTypeExt;
        let dir = scratch("fifo");
        let fifo = dir.join("pipe");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if !made.is_ok_and(|s| s.success()) {
            return; // no mkfifo on this machine: nothing to test
        }
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read(fifo).unwrap())
        };
        write_atomic(&fifo, b"through").unwrap();
        assert_eq!(reader.join().unwrap(), b"through");
        assert!(std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn reading_is_bounded_and_needs_utf8() {
        let dir = scratch("read");
        let p = dir.join("x.json");
        std::fs::write(&p, b"0123456789").unwrap();
        assert_eq!(read_text_limited(&p, 10).unwrap(), "0123456789");
        let e = read_text_limited(&p, 9).unwrap_err().to_string();
        assert!(e.contains("larger than 9 bytes"), "{e}");
        std::fs::write(&p, b"ab\xffcd").unwrap();
        let e = read_text_limited(&p, 10).unwrap_err().to_string();
        assert!(e.contains("not UTF-8") && e.contains("offset 2"), "{e}");
        // an endless device is cut at the limit, not read to the end
        let e = read_text_limited(Path::new("/dev/zero"), 1000)
            .unwrap_err()
            .to_string();
        assert!(e.contains("larger than 1000 bytes"), "{e}");
        assert!(read_text_limited(&dir, 10)
            .unwrap_err()
            .to_string()
            .contains("folder"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_folder_is_refused() {
        let dir = scratch("dir");
        let e = write_atomic(&dir, b"x").unwrap_err();
        assert!(e.to_string().contains("it is a folder"), "{e}");
        assert!(dir.is_dir());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
