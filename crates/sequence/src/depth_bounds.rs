//! The median depths, metres, a recording may have: the bounds that
//! [`DepthScaleCheck`](crate::DepthScaleCheck) accepts, in a module of their own so that both the
//! check and the error it returns
//! ([`SequenceError::ImplausibleDepth`](crate::SequenceError::ImplausibleDepth)) name them.

/// Smallest median depth, metres, of a recording the check accepts. A robot that walks rooms sees
/// walls and furniture one to a few metres away: the median range of `tlo2m record`'s panoramas
/// was 1.4–2.0 m over walks in `house:test/1`, `house:test/5`, `sh3d:Studio` and
/// `sh3d:4BedroomHouse` (every fourth frame), and 2.2 m over the pinhole views `tlo2m export-tum`
/// cut from a walk in `house:test/0` (measured 2026-12-21). For walks like these, depth read at a
/// tenth of its range or less falls below this; at a fifth (millimetres read as TUM's 5000 units
/// per metre), only where the true median exceeds 1.5 m.
pub const MIN_MEDIAN_DEPTH_M: f32 = 0.3;
/// Largest median depth, metres, the check accepts (the protocol's sensor returns at most 10 m).
/// For walks like those above, depth read at ten times its range or more lies above it; at five
/// times (TUM's 5000 units per metre read as 1000), where the true median exceeds 1.6 m: that
/// `house:test/0` export read so gives 11.1 m.
pub const MAX_MEDIAN_DEPTH_M: f32 = 8.0;
