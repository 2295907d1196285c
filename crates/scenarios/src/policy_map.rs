//! The policy map: a trained policy's action probabilities against its input.
//!
//! The evidence of whether a policy uses its input: P(increase), P(keep), P(decrease) of
//! the network against the pooled feature it sees (the mean stretch ε of the receiving
//! segment for the ENS network; the content's position relative to the wave over ΔL, and
//! its v_COM, for the omniscient baselines), over the range the sensors saw. A flat map is a
//! policy that ignores its input.
//!
//! With mean pooling the network depends on the 250 strains only through their mean, so
//! setting every sensor to ε gives the map exactly. For the two-input omniscient network,
//! each input is swept with the other held at the middle of its observed range.

pub use crate::control::features;
use crate::control::Perception;
use crate::output::plot::{multi_panel, Chart, Series, SeriesStyle};
use crate::output::{write_atomic, OutputError};
use peristalsis_core::table::Table;
use peristalsis_enteric_nn::{Network, NnError};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Points of each swept input.
pub const MAP_POINTS: usize = 101;

/// The range one (pooled) input took, in its own unit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct InputRange {
    /// Smallest value seen.
    pub min: f64,
    /// Largest value seen.
    pub max: f64,
}

/// The ranges of every pooled input of a perception, accumulated over observations.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct InputRanges {
    /// One per pooled input (see [`features`]); empty before the first observation.
    pub ranges: Vec<InputRange>,
}

impl InputRanges {
    /// Widens the ranges to include `observation` (raw sensor values of `perception`).
    pub fn add(&mut self, perception: Perception, observation: &[f64]) {
        self.add_features(&features(perception, observation));
    }

    /// Widens the ranges to include already pooled inputs ([`features`]).
    pub fn add_features(&mut self, f: &[f64]) {
        if self.ranges.is_empty() {
            self.ranges = f.iter().map(|&v| InputRange { min: v, max: v }).collect();
        }
        for (r, &v) in self.ranges.iter_mut().zip(f) {
            if v.is_finite() {
                r.min = r.min.min(v);
                r.max = r.max.max(v);
            }
        }
    }
}

/// Name and unit of each pooled input, as the CSV and the plot write them.
pub fn input_names(perception: Perception) -> &'static [(&'static str, &'static str)] {
    match perception {
        Perception::Stretch => &[("strain", "ε [-]")],
        Perception::Omniscient => &[("position_over_dl", "(x_COM − x_wave)/ΔL [-]")],
        Perception::OmniscientMotion => &[("position_over_dl", "(x_COM − x_wave)/ΔL [-]"), ("v_com", "v_COM [m/s]")],
    }
}

/// One row of the map.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MapRow {
    /// Index of the swept input (into [`input_names`]).
    pub input: usize,
    /// Its value.
    pub value: f64,
    /// P(increase), P(keep), P(decrease).
    pub probabilities: [f64; 3],
}

/// The map of `network` (with `sensors` inputs for stretch) over `ranges`
/// ([`MAP_POINTS`] per input; a degenerate range is widened by ±1 % of its magnitude, or
/// ±1e-6).
pub fn policy_map(network: &Network, perception: Perception, ranges: &InputRanges) -> Result<Vec<MapRow>, NnError> {
    let inputs = network.config().inputs;
    let mid: Vec<f64> = ranges.ranges.iter().map(|r| 0.5 * (r.min + r.max)).collect();
    let mut rows = Vec::new();
    for (k, r) in ranges.ranges.iter().enumerate() {
        let pad = if r.max > r.min { 0.0 } else { (0.01 * r.min.abs()).max(1e-6) };
        let (lo, hi) = (r.min - pad, r.max + pad);
        for j in 0..MAP_POINTS {
            let value = lo + (hi - lo) * j as f64 / (MAP_POINTS - 1) as f64;
            let obs = match perception {
                Perception::Stretch => vec![value; inputs],
                _ => {
                    let mut o = mid.clone();
                    o[k] = value;
                    o
                }
            };
            let p = network.probabilities(&obs)?;
            rows.push(MapRow { input: k, value, probabilities: [p[0], p[1], p[2]] });
        }
    }
    Ok(rows)
}

/// Where P(increase) − P(decrease) changes sign along input `input` (linear interpolation
/// between map points), in the order found.
pub fn crossings(rows: &[MapRow], input: usize) -> Vec<f64> {
    let pts: Vec<(f64, f64)> =
        rows.iter().filter(|r| r.input == input).map(|r| (r.value, r.probabilities[0] - r.probabilities[2])).collect();
    pts.windows(2).filter(|w| (w[0].1 > 0.0) != (w[1].1 > 0.0)).map(|w| w[0].0 + (w[1].0 - w[0].0) * w[0].1 / (w[0].1 - w[1].1)).collect()
}

/// Writes `policy_map.csv` (`input,value,p_increase,p_keep,p_decrease`) and
/// `policy_map.{png,svg}` (one panel per input) into `out`.
pub fn write_policy_map(network: &Network, perception: Perception, ranges: &InputRanges, out: &Path) -> Result<Vec<MapRow>, MapError> {
    let rows = policy_map(network, perception, ranges)?;
    let names = input_names(perception);
    let mut csv = Table::new(["input", "value", "p_increase", "p_keep", "p_decrease"]);
    for r in &rows {
        let [a, b, c] = r.probabilities;
        csv.push([names[r.input].0.to_string(), r.value.to_string(), a.to_string(), b.to_string(), c.to_string()]);
    }
    write_atomic(out.join("policy_map.csv"), csv.to_csv().as_bytes())?;
    let charts: Vec<Chart> = (0..ranges.ranges.len())
        .map(|k| {
            let series = ["P(increase)", "P(keep)", "P(decrease)"]
                .iter()
                .enumerate()
                .map(|(a, name)| Series {
                    name: (*name).into(),
                    points: rows.iter().filter(|r| r.input == k).map(|r| (r.value, r.probabilities[a])).collect(),
                    style: SeriesStyle::Line,
                })
                .collect();
            Chart {
                title: format!("policy map: {} ({:?})", names[k].0, perception),
                x_label: names[k].1.into(),
                y_label: "action probability".into(),
                series,
                ..Chart::default()
            }
            .with_y_range(0.0, 1.0)
        })
        .collect();
    multi_panel(out.join("policy_map"), &charts, charts.len().max(1))?;
    Ok(rows)
}

/// Why the map could not be written.
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    /// The network refused an input.
    #[error("policy map: {0}")]
    Network(#[from] NnError),
    /// Writing failed.
    #[error(transparent)]
    Output(#[from] OutputError),
}
