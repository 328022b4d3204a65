//! Inputs that are several files: a bundle is the files' bytes joined by [`SEPARATOR`], in the
//! order a target names them; a bundle of fewer parts leaves the last files unwritten (a missing
//! file is one of the inputs worth trying). [`Scratch`] writes them into a fresh folder.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// What separates the files of a bundle (a line no format of ours gives a meaning to).
pub const SEPARATOR: &[u8] = b"\n----8<----\n";

/// The parts of a bundle, at most `n`: the last part holds the rest, separators included.
pub fn split(data: &[u8], n: usize) -> Vec<&[u8]> {
    let mut parts = Vec::with_capacity(n);
    let mut rest = data;
    while parts.len() + 1 < n {
        match rest.windows(SEPARATOR.len()).position(|w| w == SEPARATOR) {
            Some(at) => {
                parts.push(&rest[..at]);
                rest = &rest[at + SEPARATOR.len()..];
            }
            None => break,
        }
    }
    if n > 0 {
        parts.push(rest);
    }
    parts
}

/// A bundle of `parts` ([`split`]'s inverse for parts without the separator).
pub fn join(parts: &[&[u8]]) -> Vec<u8> {
    parts.join(SEPARATOR)
}

/// A fresh, empty folder for one input's files, removed when dropped. It lies under the
/// system's temporary folder (`TMPDIR`; `scripts/fuzz.sh` points it at memory).
pub struct Scratch {
    dir: PathBuf,
}

static NEXT: AtomicU64 = AtomicU64::new(0);

impl Scratch {
    /// A new folder for target `name`; a folder that cannot be made is the host's fault, not
    /// the input's, and panics.
    pub fn new(name: &str) -> Self {
        let k = NEXT.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("tlo2m-fuzz-{name}-{}-{k}", std::process::id()));
        std::fs::remove_dir_all(&dir).ok();
        #[allow(clippy::expect_used)] // the host, not the input
        std::fs::create_dir_all(&dir).expect("a scratch folder");
        Self { dir }
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Writes `bytes` as `name` (a path relative to the folder, parents created); returns its
    /// path.
    pub fn write(&self, name: &str, bytes: &[u8]) -> PathBuf {
        let path = self.dir.join(name);
        if let Some(parent) = path.parent() {
            #[allow(clippy::expect_used)] // the host, not the input
            std::fs::create_dir_all(parent).expect("a scratch sub-folder");
        }
        #[allow(clippy::expect_used)] // the host, not the input
        std::fs::write(&path, bytes).expect("a scratch file");
        path
    }

    /// Writes the parts of a bundle under `names`, in order, as far as there are parts.
    pub fn write_bundle(&self, data: &[u8], names: &[&str]) {
        for (name, part) in names.iter().zip(split(data, names.len())) {
            self.write(name, part);
        }
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        std::fs::remove_dir_all(&self.dir).ok();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_inverts_join_and_keeps_the_rest_in_the_last_part() {
        let parts: [&[u8]; 3] = [b"a", b"", b"c\nd"];
        assert_eq!(split(&join(&parts), 3), parts);
        assert_eq!(split(&join(&parts), 2), [&b"a"[..], &join(&parts[1..])[..]]);
        assert_eq!(split(b"only", 4), [&b"only"[..]]);
        assert!(split(b"x", 0).is_empty());
    }

    #[test]
    fn scratch_folders_are_fresh_and_go_away() {
        let dir = {
            let s = Scratch::new("test");
            s.write_bundle(&join(&[b"1", b"2"]), &["a.txt", "sub/b.txt", "c.txt"]);
            assert_eq!(std::fs::read(s.dir().join("sub/b.txt")).unwrap(), b"2");
            assert!(!s.dir().join("c.txt").exists());
            s.dir().to_path_buf()
        };
        assert!(!dir.exists());
    }
}
