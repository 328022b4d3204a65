//! `tlo2m map`: build a TLO2M from a recorded sequence, and draw one.

use crate::cmd::home::parse_method;
use anyhow::{Context, Result, bail};
use std::path::PathBuf;
use tlo2m_mapping::{MapImage, Overlay, o2m_image_with};
use tlo2m_nav::{Memory, MemoryBuilder, MemoryConfig};
use tlo2m_sequence::{SequenceReader, write_png_rgb8};

/// Map files.
#[derive(clap::Subcommand)]
pub enum Command {
    /// Build the memory of a recorded walk (Algorithm 1 over its frames, actions and bumper)
    /// and write it as a `.tlo2m` map file.
    ///
    /// Example: tlo2m map build --seq out/seq --method tlo2m --out out/seq.tlo2m
    Build {
        /// Sequence folder (as written by `tlo2m record`).
        #[arg(long)]
        seq: PathBuf,
        /// Method: o2m_dense, tlo2m_no_class, tlo2m, distance_only, phi_only, psi_only, reverse_replay.
        #[arg(long, default_value = "tlo2m")]
        method: String,
        /// `th_dist`: least dead-reckoned distance between nodes, metres.
        #[arg(long)]
        th_dist: Option<f64>,
        /// Output map file.
        #[arg(long)]
        out: PathBuf,
        /// Do not use the shipped φ and ψ: methods that ask for them select nodes by distance.
        #[arg(long)]
        no_models: bool,
        /// Integrate frames at their dead-reckoned poses (the paper) instead of registering
        /// each against the node being grown first.
        #[arg(long)]
        no_registration: bool,
    },
    /// Draw a map file like the paper's Fig. 1: the fused O2M of the path coloured by the most
    /// likely class, the nodes (cyan), the edges (blue) and the start (dark blue).
    ///
    /// Example: tlo2m map show out/seq.tlo2m --out out/seq-map.png
    Show {
        /// The map file.
        map: PathBuf,
        /// Output PNG.
        #[arg(long)]
        out: PathBuf,
        /// Pixels per map cell.
        #[arg(long, default_value_t = 2)]
        px_per_cell: usize,
    },
}

pub fn run(c: Command) -> Result<()> {
    match c {
        Command::Build { seq, method, th_dist, out, no_models, no_registration } => {
            let method = parse_method(&method)?;
            let reader = SequenceReader::open(&seq)?;
            if reader.is_empty() {
                bail!("{}: the sequence has no frames", seq.display());
            }
            let mut config = MemoryConfig::default();
            if let Some(t) = th_dist {
                if !(t.is_finite() && t >= 0.0) {
                    bail!("--th-dist {t}: expected a distance ≥ 0");
                }
                config.selection.th_dist_m = t;
            }
            config.registration.enabled = !no_registration;
            let mut judge = if no_models || method.rule() == tlo2m_nav::NodeRule::DistanceOnly {
                None
            } else {
                Some(tlo2m_nav::LearnedJudge::shipped(tlo2m_nav::DEFAULT_PHI_THRESHOLD)?)
            };
            let judge = judge.as_mut().map(|j| j as &mut dyn tlo2m_nav::PlaceJudge);
            let mut builder = MemoryBuilder::new(method, config, reader.info().camera, judge)?;
            let steps = reader.steps().to_vec();
            for (k, step) in steps.iter().enumerate() {
                let obs = reader.frame(k)?;
                builder.observe(&obs).with_context(|| format!("{}: frame {k}", seq.display()))?;
                // The bumper of action k is recorded with the frame it led to.
                builder.moved(step.action, steps.get(k + 1).is_some_and(|s| s.bumped));
            }
            let memory = builder.finish()?;
            memory.write_file(&out)?;
            let bytes = std::fs::metadata(&out).map(|m| m.len()).unwrap_or(0);
            println!(
                "{}: {} ({} rule), {} nodes for {} actions (sparsity {:.3}), {} of {} frames registered, {} bytes",
                out.display(),
                memory.method,
                serde_json::to_value(memory.config.selection.rule)?.as_str().unwrap_or("?"),
                memory.nodes.len(),
                memory.outbound_actions(),
                memory.nodes.len() as f64 / memory.outbound_actions().max(1) as f64,
                memory.registered,
                memory.assignments.len(),
                bytes
            );
        }
        Command::Show { map, out, px_per_cell } => {
            let memory = Memory::read_file(&map)?;
            let Some(img) = memory_image(&memory, px_per_cell)? else {
                bail!(
                    "{}: the memory has no nodes (method {}): nothing to draw",
                    map.display(),
                    memory.method
                );
            };
            write_png_rgb8(&out, img.width, img.height, &img.rgb)?;
            println!("{}: {} nodes, {} edges", out.display(), memory.nodes.len(), memory.edges.len());
        }
    }
    Ok(())
}

/// The paper's Fig. 1 for a memory: the fused O2M of the path coloured by the most likely class,
/// the nodes (cyan), the edges (blue) and the start (dark blue); `None` for a memory without nodes.
pub fn memory_image(memory: &Memory, px_per_cell: usize) -> Result<Option<MapImage>> {
    let Some((fused, walk_from_map)) = memory.path_map(2048)? else {
        return Ok(None);
    };
    let to_map = |p: tlo2m_core::Se2| {
        let q = walk_from_map.inverse().compose(&p);
        (q.x, q.z)
    };
    let (node, edge, start) = ([0, 200, 220], [40, 90, 230], [10, 20, 160]);
    let mut overlay = Overlay {
        origin_marker: false,
        legend: vec![("node".into(), node), ("edge".into(), edge), ("start".into(), start)],
        ..Overlay::default()
    };
    for e in &memory.edges {
        overlay.lines.push((to_map(memory.nodes[e.from].pose), to_map(memory.nodes[e.to].pose), edge));
    }
    for n in &memory.nodes {
        overlay.dots.push((to_map(n.pose), 0.12, node));
    }
    overlay.dots.push((to_map(memory.nodes[0].pose), 0.16, start));
    Ok(Some(o2m_image_with(&fused, px_per_cell, &overlay)))
}
