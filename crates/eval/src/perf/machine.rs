//! The host a timing ran on: the CPU's family, model and last-level cache, which one model name
//! ("AMD EPYC" on a cloud host) does not tell apart.

use serde::Serialize;

/// The host a report was timed on.
#[derive(Clone, Debug, Serialize)]
pub struct Machine {
    /// `model name` of /proc/cpuinfo.
    pub cpu: String,
    /// `cpu family` and `model` of /proc/cpuinfo: one model name ("AMD EPYC" on a cloud host)
    /// covers several generations whose speeds differ by up to 2× on these kernels.
    pub cpu_family: Option<u32>,
    /// `model` of /proc/cpuinfo (see `cpu_family`).
    pub cpu_model_number: Option<u32>,
    /// The largest cache level's size as sysfs gives it (e.g. "32768K"); the big homes' trees
    /// fit in some and not in others.
    pub last_level_cache: Option<String>,
    /// Logical cores the process may use.
    pub logical_cores: usize,
    /// Threads of rayon's pool.
    pub rayon_threads: usize,
}

/// The value of the first `key : value` line of /proc/cpuinfo whose key is `key`.
fn cpuinfo_field(key: &str) -> Option<String> {
    let info = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    info.lines().find_map(|l| {
        let (k, v) = l.split_once(':')?;
        (k.trim() == key).then(|| v.trim().to_string())
    })
}

/// Size of CPU 0's highest-level cache, from sysfs.
fn last_level_cache() -> Option<String> {
    let dir = std::path::Path::new("/sys/devices/system/cpu/cpu0/cache");
    let mut best: Option<(u32, String)> = None;
    for entry in std::fs::read_dir(dir).ok()?.flatten() {
        let read = |f: &str| std::fs::read_to_string(entry.path().join(f)).ok().map(|s| s.trim().to_string());
        if let (Some(level), Some(size)) = (read("level").and_then(|l| l.parse().ok()), read("size"))
            && best.as_ref().is_none_or(|(b, _)| level > *b)
        {
            best = Some((level, size));
        }
    }
    best.map(|(_, size)| size)
}

/// The host, with `threads` rayon threads.
pub fn machine(threads: usize) -> Machine {
    Machine {
        cpu: cpuinfo_field("model name").unwrap_or_else(|| "unknown".into()),
        cpu_family: cpuinfo_field("cpu family").and_then(|v| v.parse().ok()),
        cpu_model_number: cpuinfo_field("model").and_then(|v| v.parse().ok()),
        last_level_cache: last_level_cache(),
        logical_cores: std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
        rayon_threads: threads,
    }
}
