//! A point on the floor plane.

use serde::{Deserialize, Serialize};

/// A point on the floor plane, metres: `x` to the right, `z` backwards (the agent faces −Z at
/// yaw 0), in whichever frame its owner states (the world, a walk's first pose, a node's map).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FloorPoint {
    /// X, metres.
    pub x: f64,
    /// Z, metres.
    pub z: f64,
}

impl FloorPoint {
    /// The point (`x`, `z`).
    pub const fn new(x: f64, z: f64) -> Self {
        Self { x, z }
    }

    /// Euclidean distance to `other`, metres.
    pub fn distance(self, other: FloorPoint) -> f64 {
        (other.x - self.x).hypot(other.z - self.z)
    }
}

impl From<(f64, f64)> for FloorPoint {
    fn from((x, z): (f64, f64)) -> Self {
        Self { x, z }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_is_symmetric_and_euclidean() {
        let (a, b) = (FloorPoint::new(1.0, 2.0), FloorPoint::from((4.0, -2.0)));
        assert_eq!(a.distance(b), 5.0);
        assert_eq!(b.distance(a), 5.0);
    }
}
