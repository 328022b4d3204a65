//! Errors of reading and writing observations and sequences.

use std::path::PathBuf;

/// Errors of this crate; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum SequenceError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// An image could not be decoded, or has the wrong size or pixel type.
    #[error("{path}: {message}")]
    Image {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A sequence file is missing, malformed or inconsistent.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A line of a text file (a TUM `rgb.txt`, `depth.txt` or trajectory) is malformed or out of
    /// order, or names a file that is missing.
    #[error("{path}:{line}: {message}")]
    Line {
        /// The text file.
        path: PathBuf,
        /// The line, counted from 1.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The median depth of a recording's frames is not that of rooms seen by a robot (see
    /// [`crate::DepthScaleCheck`]): most likely its depth scale is wrong.
    #[error(
        "{path}: the median depth of its {frames} frames is {median} m, outside the \
         {min}–{max} m of rooms seen by a robot: is the depth scale right? {hint}",
        median = metres(*median_m),
        min = crate::depth_bounds::MIN_MEDIAN_DEPTH_M,
        max = crate::depth_bounds::MAX_MEDIAN_DEPTH_M
    )]
    ImplausibleDepth {
        /// The recording.
        path: PathBuf,
        /// The median valid depth, metres.
        median_m: f32,
        /// Frames checked.
        frames: usize,
        /// How the recording's depth scale was chosen (what to change).
        hint: String,
    },
    /// None of a recording's frames has a valid depth pixel.
    #[error("{path}: none of its {frames} frames has a valid depth pixel (all 0 or not finite)")]
    NoDepth {
        /// The recording.
        path: PathBuf,
        /// Frames checked.
        frames: usize,
    },
    /// A file listed at a line of a text file cannot be used (the source names the file).
    #[error("{list}:{line}: {source}")]
    Listed {
        /// The list (`rgb.txt`, `depth.txt`).
        list: PathBuf,
        /// The line of the list, counted from 1.
        line: usize,
        /// What is wrong with the listed file.
        #[source]
        source: Box<SequenceError>,
    },
}

/// A depth for a message: three decimals, or three significant digits in scientific notation
/// when that would print 0.000 or a long number.
fn metres(m: f32) -> String {
    if (0.01..1000.0).contains(&m) { format!("{m:.3}") } else { format!("{m:.2e}") }
}

/// Result alias of this crate.
pub type Result<T, E = SequenceError> = std::result::Result<T, E>;

/// How much of an offending line or field an error message quotes, characters.
pub const EXCERPT_CHARS: usize = 60;

/// `text` quoted for an error message (escapes shown as `{:?}` shows them), cut to
/// [`EXCERPT_CHARS`] characters with `…` after: a line of a damaged file can be megabytes long,
/// and an error is one line for people.
pub fn excerpt(text: &str) -> String {
    let mut chars = text.chars();
    let head: String = chars.by_ref().take(EXCERPT_CHARS).collect();
    let more = if chars.next().is_some() { "…" } else { "" };
    format!("{head:?}{more}")
}

/// How long a message from another library may run in one of ours, characters.
pub const MESSAGE_CHARS: usize = 300;

/// A message from another library (a decoder's error, which may quote the input) as one line of
/// at most [`MESSAGE_CHARS`] characters: control characters escaped, the rest cut with `…`.
pub fn one_line(message: impl std::fmt::Display) -> String {
    let text = message.to_string();
    let mut out = String::new();
    let mut chars = 0;
    for c in text.chars() {
        // Counted as shown: an escaped control character takes up to ten.
        let shown: Vec<char> = if c.is_control() { c.escape_debug().collect() } else { vec![c] };
        if chars + shown.len() > MESSAGE_CHARS {
            out.push('…');
            break;
        }
        chars += shown.len();
        out.extend(shown);
    }
    out
}

#[cfg(test)]
mod tests {
    #[test]
    fn foreign_messages_become_one_short_line() {
        assert_eq!(super::one_line("unknown variant `a\nb`"), "unknown variant `a\\nb`");
        assert_eq!(super::one_line("a\nb\tc"), "a\\nb\\tc");
        let long = super::one_line("y".repeat(1000));
        assert_eq!(long.chars().count(), super::MESSAGE_CHARS + 1);
        // Escapes count as shown (a fuzzed variant name of DEL characters once ran to 1192).
        let escaped = super::one_line("\u{7f}".repeat(1000));
        assert!(escaped.chars().count() <= super::MESSAGE_CHARS + 1, "{}", escaped.chars().count());
    }

    #[test]
    fn excerpts_are_short_and_quoted() {
        assert_eq!(super::excerpt("0.1 rgb/a.png"), "\"0.1 rgb/a.png\"");
        let long = "x\u{c}".repeat(500);
        let e = super::excerpt(&long);
        assert!(e.ends_with('…') && e.chars().count() < 200, "{e}");
    }
}
