//! The benchmark's table as text: one line per method, the columns of paper Table I and then
//! ours (success without a bump, success at other radii, final distances, actions, bumps per
//! run, false stops, runs given up, map size, agent compute).

use super::BenchReport;
use std::fmt::Write;

/// The table of a report, one line per method in the configuration's order, each ending in `\n`.
pub fn table(r: &BenchReport) -> String {
    let mut t = String::new();
    // Writing to a String cannot fail.
    let _ = writeln!(
        t,
        "{:<16} {:>5} {:>8} {:>7} {:>6} {:>6} {:>8} {:>7} {:>7} {:>8} {:>8} {:>7} {:>6} {:>6} {:>6} {:>9} {:>7}",
        "method",
        "eps",
        "success",
        "no_bump",
        "SPL",
        "len",
        "sparsity",
        "s@0.2m",
        "s@1.0m",
        "dist_avg",
        "dist_med",
        "actions",
        "bumps",
        "false",
        "gaveup",
        "map_bytes",
        "ms/step"
    );
    for m in &r.config.methods {
        let Some(s) = r.methods.get(m.name()) else { continue };
        let _ = writeln!(
            t,
            "{:<16} {:>5} {:>8.3} {:>7.3} {:>6.3} {:>6.1} {:>8.3} {:>7.3} {:>7.3} {:>8.2} {:>8.2} {:>7.1} {:>6.1} {:>6.3} {:>6.3} {:>9.0} {:>7.1}",
            m.name(),
            s.episodes,
            s.success,
            s.collision_free_success,
            s.spl,
            s.avg_path_length,
            s.sparsity,
            s.success_0_2m,
            s.success_1_0m,
            s.final_distance_m_mean,
            s.final_distance_m_median,
            s.homing_actions_mean,
            s.collisions_per_run,
            s.false_stop_rate,
            s.gave_up_rate,
            s.map_bytes_mean,
            s.ms_per_step
        );
    }
    t
}
