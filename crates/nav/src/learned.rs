//! φ and ψ of `tlo2m-learn` as Algorithm 1's [`PlaceJudge`].

use crate::error::{NavError, Result};
use crate::memory::{ModelsIdentity, PlaceJudge};
use tlo2m_learn::{Phi, Psi};
use tlo2m_sequence::Observation;

/// φ's probability at and above which a place counts as structurally unique (`φ(I) = 1`).
pub const DEFAULT_PHI_THRESHOLD: f32 = 0.5;

/// The learned networks, either of which may be absent (the rule that needs it then never
/// fires: a missing φ answers "not unique", a missing ψ "alike").
pub struct LearnedJudge {
    phi: Option<Phi>,
    psi: Option<Psi>,
    phi_threshold: f32,
    identity: ModelsIdentity,
}

/// FNV-1a of a file's bytes: enough to tell two weight files apart in a map file's header.
fn fingerprint(bytes: &[u8]) -> String {
    let h =
        bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3));
    format!("fnv1a64:{h:016x}")
}

impl LearnedJudge {
    /// Loads the networks from weight bytes; `names` label them in the memory's identity.
    pub fn from_bytes(
        phi: Option<(&str, Vec<u8>)>,
        psi: Option<(&str, Vec<u8>)>,
        phi_threshold: f32,
    ) -> Result<Self> {
        let err = |what: &str, name: &str, e: tlo2m_learn::LearnError| {
            NavError::Config(format!("{what} weights {name}: {e}"))
        };
        let mut identity = ModelsIdentity::default();
        let phi = match phi {
            Some((name, bytes)) => {
                identity.phi = Some(format!("{name} {}", fingerprint(&bytes)));
                Some(Phi::from_bytes(bytes).map_err(|e| err("φ", name, e))?)
            }
            None => None,
        };
        let psi = match psi {
            Some((name, bytes)) => {
                identity.psi = Some(format!("{name} {}", fingerprint(&bytes)));
                Some(Psi::from_bytes(bytes).map_err(|e| err("ψ", name, e))?)
            }
            None => None,
        };
        Ok(Self { phi, psi, phi_threshold, identity })
    }

    /// The shipped networks (compiled into the binary; `tlo2m-learn`'s `Phi::shipped`).
    pub fn shipped(phi_threshold: f32) -> Result<Self> {
        let phi = Phi::shipped().map_err(|e| NavError::Config(format!("shipped φ: {e}")))?;
        let psi = Psi::shipped().map_err(|e| NavError::Config(format!("shipped ψ: {e}")))?;
        let name = |source: &std::path::Path, notes: &str| {
            format!("{} {}", source.display(), fingerprint(notes.as_bytes()))
        };
        let identity = ModelsIdentity {
            phi: Some(name(phi.source(), phi.notes())),
            psi: Some(name(psi.source(), psi.notes())),
        };
        Ok(Self { phi: Some(phi), psi: Some(psi), phi_threshold, identity })
    }

    /// Loads the networks from weight files.
    pub fn load(
        phi: Option<&std::path::Path>,
        psi: Option<&std::path::Path>,
        phi_threshold: f32,
    ) -> Result<Self> {
        let read = |p: &std::path::Path| {
            tlo2m_sequence::read_input(p)
                .map(|b| (p.display().to_string(), b))
                .map_err(|source| NavError::Io { path: p.to_path_buf(), source })
        };
        let phi = phi.map(read).transpose()?;
        let psi = psi.map(read).transpose()?;
        Self::from_bytes(
            phi.as_ref().map(|(n, b)| (n.as_str(), b.clone())),
            psi.as_ref().map(|(n, b)| (n.as_str(), b.clone())),
            phi_threshold,
        )
    }
}

impl PlaceJudge for LearnedJudge {
    fn localizable(&mut self, obs: &Observation) -> Result<bool> {
        match &self.phi {
            Some(phi) => Ok(phi.localizability(obs).map_err(NavError::mapping)? >= self.phi_threshold),
            None => Ok(false),
        }
    }

    fn embed(&mut self, obs: &Observation) -> Result<Vec<f32>> {
        match &self.psi {
            Some(psi) => Ok(psi.embed(obs).map_err(NavError::mapping)?.0),
            None => Ok(Vec::new()),
        }
    }

    fn similarity(&self, a: &[f32], b: &[f32]) -> f32 {
        if a.is_empty() || b.is_empty() || a.len() != b.len() {
            return 1.0;
        }
        // S = (cos + 1) / 2 of unit embeddings, as `Psi::similarity`.
        let dot: f32 = a.iter().zip(b).map(|(x, y)| x * y).sum();
        (dot.clamp(-1.0, 1.0) + 1.0) / 2.0
    }

    fn identity(&self) -> ModelsIdentity {
        self.identity.clone()
    }
}
