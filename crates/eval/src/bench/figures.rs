//! The benchmark's figures (PNG): success against outbound length, the distribution of final
//! distances per method, and the Fig. 1-style map of one episode.

use super::{BenchReport, jobs, rerun_episode};
use crate::EvalError;
use crate::chart::{Chart, Series};
use crate::homing::EpisodeResult;
use std::path::Path;
use tlo2m_mapping::MapImage;
use tlo2m_nav::Method;

/// Success counts within this distance of the start, metres (docs/protocol.md, "Metrics per method").
const SUCCESS_RADIUS_M: f64 = 0.36;

/// Writes an image as a PNG.
pub(super) fn write_png(path: &Path, img: &MapImage) -> Result<(), EvalError> {
    tlo2m_sequence::write_png_rgb8(path, img.width, img.height, &img.rgb)?;
    Ok(())
}

/// Writes `success_vs_length.png`, `final_distance.png` and `map_episode.png` (the first
/// episode of the map-making method last in the table, run again for its memory) into `dir`.
pub fn write_figures(dir: &Path, report: &BenchReport) -> Result<(), EvalError> {
    let methods: Vec<&Method> = report.config.methods.iter().collect();
    let of = |m: &Method| -> Vec<&EpisodeResult> {
        report.episodes.iter().filter(|e| e.method == m.name()).collect()
    };
    // Success against outbound length, in bins of 10 actions.
    let lo = report.episodes.iter().map(|e| e.outbound_actions).min().unwrap_or(0) / 10 * 10;
    let hi = report.episodes.iter().map(|e| e.outbound_actions).max().unwrap_or(0) / 10 * 10 + 10;
    let series = methods
        .iter()
        .map(|m| {
            let eps = of(m);
            let points = (lo..hi)
                .step_by(10)
                .filter_map(|b| {
                    let bin: Vec<_> =
                        eps.iter().filter(|e| (b..b + 10).contains(&e.outbound_actions)).collect();
                    let s = bin.iter().filter(|e| e.success).count() as f64;
                    (!bin.is_empty()).then(|| (b as f64 + 5.0, s / bin.len() as f64))
                })
                .collect();
            Series { name: m.name().to_string(), points, markers: true }
        })
        .collect();
    let chart = Chart {
        title: "success against outbound length".into(),
        x_label: "outbound actions (bins of 10)".into(),
        y_label: "success (stop within 0.36 m)".into(),
        x: (lo as f64, hi as f64),
        y: (0.0, 1.0),
        series,
        x_marks: vec![],
        x_ticks: vec![],
    };
    write_png(&dir.join("success_vs_length.png"), &chart.draw())?;
    // Final distance: the fraction of episodes ending within d, for d up to 3 m.
    let series = methods
        .iter()
        .map(|m| {
            let mut d: Vec<f64> =
                of(m).iter().map(|e| if e.stopped { e.final_distance_m } else { f64::INFINITY }).collect();
            d.sort_by(f64::total_cmp);
            let n = d.len().max(1) as f64;
            let points = (0..=300)
                .map(|k| {
                    let x = k as f64 * 0.01;
                    (x, d.iter().filter(|&&v| v <= x).count() as f64 / n)
                })
                .collect();
            Series { name: m.name().to_string(), points, markers: false }
        })
        .collect();
    let chart = Chart {
        title: "final distance to the start".into(),
        x_label: "distance d, m (episodes without stop count as never)".into(),
        y_label: "fraction stopped within d".into(),
        x: (0.0, 3.0),
        y: (0.0, 1.0),
        series,
        x_marks: vec![(SUCCESS_RADIUS_M, "0.36 m".into())],
        x_ticks: vec![],
    };
    write_png(&dir.join("final_distance.png"), &chart.draw())?;
    // One episode's map.
    let Some(&m) = methods.iter().rev().find(|m| **m != &Method::ReverseReplay) else {
        return Ok(());
    };
    let Some(&(s, e)) = jobs(&report.config).first() else {
        return Ok(());
    };
    let (_, memory) = rerun_episode(&report.config, s, e, *m)?;
    if let Some(img) = memory.image(2)? {
        write_png(&dir.join("map_episode.png"), &img)?;
    }
    Ok(())
}
