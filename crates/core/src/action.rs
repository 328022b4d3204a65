//! The agent's discrete actions (paper §IV, docs/protocol.md, "Agent and actions").

use serde::{Deserialize, Serialize};

/// Nominal forward step, metres.
pub const FORWARD_STEP_M: f64 = 0.25;
/// Nominal turn, radians (30°).
pub const TURN_STEP_RAD: f64 = std::f64::consts::PI / 6.0;

/// A discrete action.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Action {
    /// Move 0.25 m forward (nominal).
    MoveForward,
    /// Turn 30° left (counter-clockwise seen from above).
    TurnLeft,
    /// Turn 30° right.
    TurnRight,
    /// End the episode.
    Stop,
}

impl Action {
    /// All actions.
    pub const ALL: [Action; 4] = [Action::MoveForward, Action::TurnLeft, Action::TurnRight, Action::Stop];

    /// Snake-case name (`move_forward`, `turn_left`, `turn_right`, `stop`).
    pub fn name(self) -> &'static str {
        match self {
            Action::MoveForward => "move_forward",
            Action::TurnLeft => "turn_left",
            Action::TurnRight => "turn_right",
            Action::Stop => "stop",
        }
    }

    /// Parses a name as written by [`Action::name`].
    pub fn from_name(s: &str) -> Option<Action> {
        Self::ALL.into_iter().find(|a| a.name() == s)
    }

    /// The nominal (noise-free) motion: (forward metres, yaw change radians).
    pub fn nominal(self) -> (f64, f64) {
        match self {
            Action::MoveForward => (FORWARD_STEP_M, 0.0),
            Action::TurnLeft => (0.0, TURN_STEP_RAD),
            Action::TurnRight => (0.0, -TURN_STEP_RAD),
            Action::Stop => (0.0, 0.0),
        }
    }
}

impl std::fmt::Display for Action {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for a in Action::ALL {
            assert_eq!(Action::from_name(a.name()), Some(a));
        }
        assert_eq!(Action::from_name("jump"), None);
        assert!(Action::TurnLeft.nominal().1 > 0.0);
    }
}
