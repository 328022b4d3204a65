//! One cap on the memory that an input or a flag may ask for: [`MAX_BYTES`] (2 GiB). Every size
//! computed from a file or a flag (an image's side, a grid's cells, an archive entry's inflated
//! length, a map file's node maps) is checked here before anything is allocated, in checked
//! arithmetic, and a size past the cap is an error that names what asked for it. A file itself
//! is read only up to the same cap (`tlo2m_sequence::read_input`).

use std::fmt;

/// The most bytes one input or flag may ask for (2 GiB).
pub const MAX_BYTES: u64 = 2 << 30;

/// A size past [`MAX_BYTES`]: what asked for it, and how much (`None`: past `u64` itself).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OverBudget {
    /// What asked (e.g. `"the map image (8192 × 8192 px)"`).
    pub what: String,
    /// The bytes it asked for.
    pub bytes: Option<u64>,
}

impl fmt::Display for OverBudget {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let gib = |b: u64| b as f64 / (1u64 << 30) as f64;
        match self.bytes {
            Some(b) => write!(f, "{} would need {:.1} GiB", self.what, gib(b))?,
            None => write!(f, "{} would need more bytes than a 64-bit count holds", self.what)?,
        }
        write!(f, ", more than the {:.0} GiB one input may ask for", gib(MAX_BYTES))
    }
}

impl std::error::Error for OverBudget {}

/// The product of `factors` (e.g. width, height, bytes per pixel) when it is at most
/// [`MAX_BYTES`]; otherwise an error naming `what` (called only then).
///
/// ```
/// use tlo2m_core::budget;
/// assert_eq!(budget::bytes(|| "an image".into(), &[640, 480, 3]), Ok(921_600));
/// let e = budget::bytes(|| "a 1e6 × 1e6 grid".into(), &[1_000_000, 1_000_000, 4]).unwrap_err();
/// assert!(e.to_string().starts_with("a 1e6 × 1e6 grid would need 3725.3 GiB"));
/// ```
pub fn bytes(what: impl FnOnce() -> String, factors: &[u64]) -> Result<u64, OverBudget> {
    within(factors.iter().try_fold(1u64, |acc, &f| acc.checked_mul(f)), what)
}

/// [`bytes`] for sizes held as `usize`.
pub fn bytes_usize(what: impl FnOnce() -> String, factors: &[usize]) -> Result<usize, OverBudget> {
    within(factors.iter().try_fold(1u64, |acc, &f| acc.checked_mul(f as u64)), what).map(|b| b as usize)
}

fn within(product: Option<u64>, what: impl FnOnce() -> String) -> Result<u64, OverBudget> {
    match product {
        Some(b) if b <= MAX_BYTES => Ok(b),
        bytes => Err(OverBudget { what: what(), bytes }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_within_the_cap_pass_and_the_rest_name_what_asked() {
        assert_eq!(bytes(|| "x".into(), &[]), Ok(1));
        assert_eq!(bytes(|| "x".into(), &[MAX_BYTES]), Ok(MAX_BYTES));
        let e = bytes(|| "one byte more".into(), &[MAX_BYTES + 1]).unwrap_err();
        assert_eq!(e.bytes, Some(MAX_BYTES + 1));
        assert!(e.to_string().contains("one byte more") && e.to_string().contains("2 GiB"), "{e}");
        let e = bytes(|| "overflow".into(), &[u64::MAX, 2]).unwrap_err();
        assert_eq!(e.bytes, None);
        assert!(e.to_string().contains("64-bit"), "{e}");
        assert_eq!(bytes_usize(|| "x".into(), &[2, 3, 4]), Ok(24));
        assert!(bytes_usize(|| "x".into(), &[usize::MAX, usize::MAX]).is_err());
        let called = std::cell::Cell::new(false);
        let _ = bytes(
            || {
                called.set(true);
                String::new()
            },
            &[1, 2],
        );
        assert!(!called.get(), "the name is made only for an error");
    }
}
