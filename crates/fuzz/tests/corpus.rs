//! Every committed input of every fuzz target runs through it: the seed corpora
//! (`fuzz/corpus/TARGET/`, small valid files and their near misses) and the inputs that once
//! crashed a target (`fuzz/regressions/TARGET/`, each named after what it found). A target that
//! panics on one fails this test, naming the file.

use std::path::{Path, PathBuf};
use tlo2m_fuzz::TARGETS;

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz")
}

fn inputs(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Vec::new() };
    let mut files: Vec<PathBuf> =
        entries.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.is_file()).collect();
    files.sort();
    files
}

#[test]
fn every_target_has_a_seed_corpus_within_its_length() {
    for t in TARGETS {
        let seeds = inputs(&fuzz_dir().join("corpus").join(t.name));
        assert!(!seeds.is_empty(), "{}: no seed corpus in fuzz/corpus/{}", t.name, t.name);
        for s in seeds {
            let len = std::fs::metadata(&s).unwrap().len() as usize;
            assert!(len <= t.max_len, "{}: {len} bytes, over the target's {}", s.display(), t.max_len);
        }
    }
}

#[test]
fn committed_inputs_replay_without_a_panic() {
    let mut ran = 0;
    for t in TARGETS {
        for kind in ["corpus", "regressions"] {
            for input in inputs(&fuzz_dir().join(kind).join(t.name)) {
                let data = std::fs::read(&input).unwrap();
                let outcome = std::panic::catch_unwind(|| t.run(&data));
                assert!(outcome.is_ok(), "{}: target {} panicked", input.display(), t.name);
                ran += 1;
            }
        }
    }
    assert!(ran >= TARGETS.len());
}

#[test]
fn target_names_are_unique_folder_names() {
    for (i, t) in TARGETS.iter().enumerate() {
        assert!(
            t.name.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_'),
            "{}",
            t.name
        );
        assert!(TARGETS[..i].iter().all(|u| u.name != t.name), "{} twice", t.name);
        assert_eq!(tlo2m_fuzz::target(t.name).map(|u| u.name), Some(t.name));
    }
}
