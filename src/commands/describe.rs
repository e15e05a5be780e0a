//! `prismview describe`: each solid's volume, area, mean chord and pieces inside the prism,
//! and for sample solids how well they hug their samples ([`crate::analysis::describe`]), as
//! JSON (`{"solids": [ {…}, … ]}`) or as a short text per solid.

use std::fmt::Write as _;
use std::io::Write as _;
use std::sync::Arc;

use anyhow::Context;
use serde::Serialize;

use super::classify::printable;
use crate::analysis::describe::{describe, SolidDescription};
use crate::composition::prism::FE3;
use crate::scene::Scene;
use crate::solid::samples::SampleSolid;

/// The plain options of `prismview describe`.
#[derive(Debug, Clone, Default)]
pub struct DescribeArgs {
    /// JSON instead of text. Default: text.
    pub json: bool,
}

/// The JSON document `describe --json` prints.
#[derive(Serialize)]
struct Report<'a> {
    solids: &'a [SolidDescription],
}

/// Describes every solid of `scene` (`sample_solids` as for [`describe`]) on stdout.
pub fn run(
    args: &DescribeArgs,
    scene: &Scene,
    sample_solids: &[(usize, Arc<SampleSolid>)],
) -> anyhow::Result<()> {
    let solids = describe(scene, sample_solids);
    let text = if args.json {
        serde_json::to_string_pretty(&Report { solids: &solids })? + "\n"
    } else {
        as_text(&solids, scene.clip.is_some())
    };
    std::io::stdout()
        .lock()
        .write_all(text.as_bytes())
        .context("cannot write to stdout")
}

/// Volume of the spinel prism: the base triangle's area (½ · 1 · √3⁄2) times its height 1.
const PRISM_VOLUME: f64 = 0.5 * FE3.y;

/// The figures as a few lines per solid, in words.
pub fn as_text(solids: &[SolidDescription], clipped: bool) -> String {
    let mut t = String::new();
    if solids.is_empty() {
        t.push_str("The scene has no solid.\n");
    }
    let within = if clipped {
        "inside the prism"
    } else {
        "whole (--no-clip)"
    };
    for d in solids {
        let kind = match d.kind {
            "samples" => "sample solid",
            other => other,
        };
        let _ = writeln!(t, "{} ({kind}), {within}:", printable(&d.name));
        let row = |t: &mut String, label: &str, value: String| {
            let _ = writeln!(t, "  {label:<18}{value}");
        };
        row(
            &mut t,
            "volume",
            format!(
                "{} prism units³, {:.2} % of the prism",
                plus_minus(d.volume, d.volume_error),
                100.0 * d.volume / PRISM_VOLUME
            ),
        );
        row(
            &mut t,
            "surface area",
            format!("{} prism units²", plus_minus(d.area, d.area_error)),
        );
        row(
            &mut t,
            "mean chord",
            format!(
                "{} prism units (4·volume/area)",
                plus_minus(d.mean_chord, d.mean_chord_error)
            ),
        );
        let pieces = match &d.samples_per_component {
            Some(counts) => format!(
                "{}, holding {} samples",
                d.components,
                counts
                    .iter()
                    .map(usize::to_string)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            None => d.components.to_string(),
        };
        row(&mut t, "pieces", pieces);
        if let Some(dropped) = d.dropped_pieces {
            row(
                &mut t,
                "dropped",
                format!("{dropped} pieces holding no sample within the reach"),
            );
        }
        if let Some(reach) = d.reach {
            row(&mut t, "reach", format!("{reach:.4} prism units"));
        }
        if let (Some(far), Some(error)) = (d.far_share, d.far_share_error) {
            row(
                &mut t,
                "far from samples",
                format!(
                    "{} % of the volume is farther than the reach from every sample",
                    percent(far, error)
                ),
            );
        }
        row(
            &mut t,
            "cut by the prism",
            format!(
                "{} % of the whole solid's volume lies outside the prism",
                percent(d.clipped_share, d.clipped_share_error)
            ),
        );
        if let Some(inside) = d.inside {
            row(
                &mut t,
                "samples inside",
                format!("{:.1} % of the set's samples", 100.0 * inside),
            );
        }
    }
    t
}

/// `value ± error` with the value to the error's first significant digit (at least 3
/// significant digits, at most 6).
fn plus_minus(value: f64, error: f64) -> String {
    let digits = |x: f64| {
        if x > 0.0 && x.is_finite() {
            (-x.log10().floor()) as i64
        } else {
            0
        }
    };
    let from_value = digits(value) + 2;
    let from_error = digits(error);
    let decimals = from_error.max(from_value).min(from_value + 3).clamp(0, 12) as usize;
    format!("{value:.decimals$} ± {error:.decimals$}")
}

/// A share and its error as percentages, as [`plus_minus`] shows them.
fn percent(share: f64, error: f64) -> String {
    plus_minus(100.0 * share, 100.0 * error)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_show_to_their_error() {
        assert_eq!(plus_minus(0.012346, 0.00002), "0.01235 ± 0.00002");
        assert_eq!(plus_minus(0.5, 0.1), "0.500 ± 0.100");
        assert_eq!(plus_minus(0.5, 0.0), "0.500 ± 0.000");
        assert_eq!(plus_minus(0.0, 0.0), "0.00 ± 0.00");
        assert_eq!(percent(0.0123, 0.001), "1.23 ± 0.10");
        assert_eq!(percent(0.00597, 0.00003), "0.597 ± 0.003");
    }
}
