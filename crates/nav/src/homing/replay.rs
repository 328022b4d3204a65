//! The blind agent of `reverse_replay` ([`ReverseReplay`]): it turns round and replays the
//! outbound actions backwards, never looking through its sensor.

use super::{Homer, HomingEvent, Localization, Sensor, StopReason};
use crate::error::Result;
use crate::memory::Memory;
use std::collections::VecDeque;
use tlo2m_core::{Action, Se2, TURN_STEP_RAD};

/// Growth of the replay's position σ per forward step, metres (the default actuation noise's σ
/// of a forward step's length).
const REPLAY_SIGMA_PER_STEP_M: f64 = 0.05;

/// `reverse_replay`: turn round (six 30° turns), replay the outbound actions backwards with the
/// turns swapped (forward steps the bumper stopped are left out: they did not move the agent),
/// then `Stop`. Blind: it never asks its sensor.
pub struct ReverseReplay {
    queue: VecDeque<Action>,
    pose: Se2,
    last: Option<Action>,
    steps: usize,
    /// Forward steps replayed, for the uncertainty of its dead reckoning.
    forwards: usize,
    events: Vec<HomingEvent>,
}

impl ReverseReplay {
    /// The replay of `memory`'s actions.
    pub fn new(memory: &Memory) -> Self {
        let half_turn = (std::f64::consts::PI / TURN_STEP_RAD).round() as usize;
        let mut queue: VecDeque<Action> = std::iter::repeat_n(Action::TurnLeft, half_turn).collect();
        // bumped[k] is the bumper of actions[k] (MemoryBuilder::moved records them together).
        for (k, &a) in memory.actions.iter().enumerate().rev() {
            let blocked = memory.bumped.get(k).copied().unwrap_or(false);
            match a {
                Action::MoveForward if !blocked => queue.push_back(Action::MoveForward),
                Action::TurnLeft => queue.push_back(Action::TurnRight),
                Action::TurnRight => queue.push_back(Action::TurnLeft),
                _ => {}
            }
        }
        queue.push_back(Action::Stop);
        Self { queue, pose: memory.end_pose, last: None, steps: 0, forwards: 0, events: Vec::new() }
    }
}

impl Homer for ReverseReplay {
    fn act_with(&mut self, _sensor: &mut dyn Sensor, bumped: bool) -> Result<Action> {
        if let Some(a) = self.last {
            let (fwd, dyaw) = a.nominal();
            self.pose = self.pose.advanced(if bumped { 0.0 } else { fwd }, dyaw);
            self.forwards += usize::from(fwd > 0.0 && !bumped);
        }
        let a = self.queue.pop_front().unwrap_or(Action::Stop);
        if a == Action::Stop {
            self.events.push(HomingEvent::Stop { step: self.steps, reason: StopReason::Replayed });
        }
        self.last = Some(a);
        self.steps += 1;
        Ok(a)
    }

    fn believed_pose(&self) -> Se2 {
        self.pose
    }

    fn events(&self) -> &[HomingEvent] {
        &self.events
    }

    /// Always uncertain: it never looks. σ grows by the noise model's σ of a forward step.
    fn localization(&self) -> Localization {
        Localization::Uncertain { sigma_m: REPLAY_SIGMA_PER_STEP_M * self.forwards as f64 }
    }
}
