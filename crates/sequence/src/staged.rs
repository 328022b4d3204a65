//! A recording written beside the one it replaces and swapped in only when it is complete, so
//! that a failure half-way (a full disk, a scene that cannot be rendered, an interrupt) leaves
//! the old recording whole.

use crate::error::{Result, SequenceError};
use std::path::{Path, PathBuf};

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> SequenceError + '_ {
    move |source| SequenceError::Io { path: path.to_path_buf(), source }
}

/// A sibling of `dir` named `.NAME.TAG-PID`.
fn sibling(dir: &Path, tag: &str) -> PathBuf {
    let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    let parent = dir.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    parent.join(format!(".{name}.{tag}-{}", std::process::id()))
}

/// Runs `make` on a fresh folder beside `dir` and, when it succeeds, puts that folder in `dir`'s
/// place. An old `dir` is replaced whole, except that what the new folder lacks and `keep` says
/// is the user's (not a file of the recording: `keep(path relative to dir)`) is moved over, so
/// notes a user left in a recording survive a re-recording. When `make` fails, its folder is
/// removed and `dir` is as it was. Between the two renames of the swap the old folder sits beside
/// `dir` as `.NAME.old-PID`, so even a crash there loses nothing.
pub fn replace_folder_when_done<T, E: From<SequenceError>>(
    dir: &Path,
    keep: impl Fn(&Path) -> bool,
    make: impl FnOnce(&Path) -> std::result::Result<T, E>,
) -> std::result::Result<T, E> {
    let staging = sibling(dir, "partial");
    if staging.exists() {
        std::fs::remove_dir_all(&staging).map_err(io(&staging))?;
    }
    std::fs::create_dir_all(&staging).map_err(io(&staging))?;
    let made = match make(&staging) {
        Ok(v) => v,
        Err(e) => {
            // Best effort: the error that matters is `make`'s.
            let _ = std::fs::remove_dir_all(&staging);
            return Err(e);
        }
    };
    swap_in(dir, &staging, &keep).map_err(E::from)?;
    Ok(made)
}

fn swap_in(dir: &Path, staging: &Path, keep: &dyn Fn(&Path) -> bool) -> Result<()> {
    if dir.exists() {
        carry_over(dir, staging, Path::new(""), keep)?;
        let old = sibling(dir, "old");
        std::fs::rename(dir, &old).map_err(io(dir))?;
        std::fs::rename(staging, dir).map_err(io(dir))?;
        std::fs::remove_dir_all(&old).map_err(io(&old))?;
    } else {
        std::fs::rename(staging, dir).map_err(io(dir))?;
    }
    Ok(())
}

/// Moves the entries under `old/rel` that `new/rel` lacks and `keep` accepts into `new/rel`,
/// descending into folders both have.
fn carry_over(old: &Path, new: &Path, rel: &Path, keep: &dyn Fn(&Path) -> bool) -> Result<()> {
    let from = old.join(rel);
    for entry in std::fs::read_dir(&from).map_err(io(&from))? {
        let entry = entry.map_err(io(&from))?;
        let rel = rel.join(entry.file_name());
        let (src, dst) = (old.join(&rel), new.join(&rel));
        if dst.is_dir() && src.is_dir() {
            carry_over(old, new, &rel, keep)?;
        } else if !dst.exists() && keep(&rel) {
            std::fs::rename(&src, &dst).map_err(io(&src))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_rewrite_leaves_the_old_folder_and_a_good_one_replaces_it() {
        let base = std::env::temp_dir().join(format!("tlo2m-staged-{}", std::process::id()));
        let dir = base.join("rec");
        std::fs::create_dir_all(dir.join("rgb")).unwrap();
        std::fs::write(dir.join("rgb").join("000007.png"), b"old frame").unwrap();
        std::fs::write(dir.join("rgb").join("notes.txt"), b"mine").unwrap();
        std::fs::write(dir.join("sequence.json"), b"old").unwrap();
        let users = |p: &Path| p.extension().is_none_or(|e| e != "png") && p != Path::new("sequence.json");
        // A failure: nothing changes, nothing is left beside.
        let e = replace_folder_when_done(&dir, users, |d| {
            std::fs::write(d.join("sequence.json"), b"half").unwrap();
            Err::<(), SequenceError>(SequenceError::Format { path: d.to_path_buf(), message: "boom".into() })
        });
        assert!(e.is_err());
        assert_eq!(std::fs::read(dir.join("sequence.json")).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(&base).unwrap().count(), 1, "no staging folder left");
        // A success: the new folder, with the user's notes carried over and the old frame gone.
        replace_folder_when_done(&dir, users, |d| {
            std::fs::create_dir_all(d.join("rgb")).unwrap();
            std::fs::write(d.join("rgb").join("000000.png"), b"new frame").unwrap();
            std::fs::write(d.join("sequence.json"), b"new").unwrap();
            Ok::<(), SequenceError>(())
        })
        .unwrap();
        assert_eq!(std::fs::read(dir.join("sequence.json")).unwrap(), b"new");
        assert_eq!(std::fs::read(dir.join("rgb").join("notes.txt")).unwrap(), b"mine");
        assert!(!dir.join("rgb").join("000007.png").exists());
        assert_eq!(std::fs::read_dir(&base).unwrap().count(), 1, "no old folder left");
        // A folder that was not there.
        let fresh = base.join("fresh");
        replace_folder_when_done(&fresh, users, |d| std::fs::write(d.join("a"), b"1").map_err(io(d)))
            .unwrap();
        assert!(fresh.join("a").is_file());
        std::fs::remove_dir_all(&base).unwrap();
    }
}
