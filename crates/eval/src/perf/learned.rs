//! The learned parts' kernels: φ and ψ inference per panorama and one eq. 1 pair score.

use super::kernel::{Kernel, median_min, time};
use super::{OrFail, PerfConfig};
use crate::EvalError;
use tlo2m_mapping::{FeatureMode, O2m, PanoramaView};
use tlo2m_sim::RenderConfig;

/// φ and ψ inference per panorama and one eq. 1 pair score, each on one thread.
pub(super) fn learned_kernels(a: &PerfConfig, frames: &[tlo2m_sim::Frame]) -> Result<Vec<Kernel>, EvalError> {
    let observations: Vec<tlo2m_sequence::Observation> = frames
        .iter()
        .map(|f| tlo2m_sequence::Observation {
            width: f.width,
            height: f.height,
            rgb: f.rgb.clone(),
            depth_m: f.depth_m.clone(),
            semantic: f.class_id.clone(),
        })
        .collect();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().or_fail()?;
    let mut out = Vec::new();
    if a.phi.exists() {
        let phi = tlo2m_learn::Phi::load(&a.phi).or_fail()?;
        let note = format!("φ on one 64 × 256 panorama ({})", a.phi.display());
        out.push(per_panorama(&pool, &observations, "phi_localizability", note, |o| phi.localizability(o))?);
    }
    if a.psi.exists() {
        let psi = tlo2m_learn::Psi::load(&a.psi).or_fail()?;
        let note = format!("ψ embedding of one 64 × 256 panorama ({})", a.psi.display());
        out.push(per_panorama(&pool, &observations, "psi_embed", note, |o| psi.embed(o))?);
    }
    // Eq. 1's pair score: 12 rotations, 64 × 64 cells of 10 cm, 16 cells of padding.
    let scoring = crate::dataset::ScoringConfig::default();
    let grid = tlo2m_core::LocalGrid::new(scoring.cells, scoring.cells, scoring.cell_m);
    let config = RenderConfig::default();
    let mut scorer = tlo2m_matching::BatchScorer::new(grid, &scoring.matcher()).or_fail()?;
    let mut spectra = Vec::new();
    let mut rotated = None;
    for f in frames {
        let view =
            PanoramaView::new(&f.depth_m, &f.class_id, config.camera, config.camera_height_m).or_fail()?;
        let feats = O2m::from_panorama(scoring.o2m(), &view).or_fail()?.matching_channels(FeatureMode::Full);
        spectra.push(scorer.spectrum(&feats.channel_slices(), &feats.weights).or_fail()?);
        if rotated.is_none() {
            rotated = Some(scorer.rotated(&feats.channel_slices(), &feats.weights).or_fail()?);
        }
    }
    if let Some(rotated) = rotated {
        let queries: Vec<_> = spectra.iter().collect();
        let mut scores = vec![0.0; queries.len()];
        let mut times = Vec::new();
        for _ in 0..5 {
            let (r, ms) = time(|| scorer.peak_scores(&rotated, &queries, &mut scores));
            r.or_fail()?;
            times.push(ms / queries.len() as f64);
        }
        let (m, min) = median_min(times);
        out.push(Kernel {
            name: "eq1_pair_score",
            median_ms: m,
            min_ms: min,
            runs: 5 * queries.len(),
            threads: 1,
            mean_ms: None,
            max_ms: None,
            note: "peak score of one pair for eq. 1: 12 rotations, 64 × 64 cells of 10 cm, padding 16".into(),
        });
    }
    Ok(out)
}

/// `f` on each observation on `pool`'s one thread, after one run to warm up.
fn per_panorama<T, E: Into<EvalError>>(
    pool: &rayon::ThreadPool,
    observations: &[tlo2m_sequence::Observation],
    name: &'static str,
    note: String,
    f: impl Fn(&tlo2m_sequence::Observation) -> Result<T, E> + Sync,
) -> Result<Kernel, EvalError> {
    let times: Result<Vec<f64>, EvalError> = pool.install(|| {
        let _ = f(&observations[0]).or_fail()?;
        Ok(observations.iter().map(|o| time(|| f(o)).1).collect())
    });
    let (median_ms, min_ms) = median_min(times?);
    Ok(Kernel {
        name,
        median_ms,
        min_ms,
        runs: observations.len(),
        threads: 1,
        mean_ms: None,
        max_ms: None,
        note,
    })
}
