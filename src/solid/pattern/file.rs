//! The pattern file (DESIGN.md §3): TOML with a name, a source, an optional colour and density,
//! the degree `[around, along]`, the kind of coordinates, and the control rings along the
//! pattern (the first and last are poles, one point each).
//!
//! Every error names the file, line and column (from toml's spans). The surface is checked,
//! not the control net (which lies outside its surface by design, [`super::check`]): a
//! surface that passes through itself is an error, named at the control point nearest the
//! crossing; a surface that leaves the prism is a warning, saying by how much, named at the
//! control point nearest its farthest point outside.

use std::fmt;
use std::ops::Range;
use std::path::Path;

use glam::DVec3;
use serde::Deserialize;
use toml::Spanned;

use super::{check, PatternGeometryError, PatternSolid};
use crate::composition::{Ratios, PRISM};
use crate::style::Rgb;

/// Default degree `[around, along]`.
pub const DEFAULT_DEGREE: [usize; 2] = [3, 3];
/// How far outside the prism (prism units) a surface may reach before it is warned about:
/// rounding, not geometry.
const OUTSIDE_TOLERANCE: f64 = 1e-9;

/// How control points are given.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Coordinates {
    /// `[cr_num, fe3_num, fe2_num]`, mapped by [`Ratios::to_prism`].
    Ratios,
    /// Prism `[x, y, z]`.
    Prism,
}

impl Coordinates {
    pub fn as_str(self) -> &'static str {
        match self {
            Coordinates::Ratios => "ratios",
            Coordinates::Prism => "prism",
        }
    }

    fn to_prism(self, p: [f64; 3]) -> DVec3 {
        match self {
            Coordinates::Prism => DVec3::from_array(p),
            Coordinates::Ratios => Ratios {
                cr_num: p[0],
                fe3_num: p[1],
                fe2_num: p[2],
            }
            .to_prism(),
        }
    }
}

/// The content of a pattern file.
#[derive(Debug, Clone, PartialEq)]
pub struct PatternSpec {
    pub name: String,
    pub source: String,
    pub color: Option<Rgb>,
    pub density: Option<f64>,
    /// `[around, along]`, each 1..=5.
    pub degree: [usize; 2],
    pub coordinates: Coordinates,
    /// Rings along the pattern; the first and last are poles (one point each).
    pub rings: Vec<Vec<[f64; 3]>>,
}

/// The style and provenance of a pattern, for the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct PatternMeta {
    pub name: String,
    pub source: String,
    pub color: Option<Rgb>,
    pub density: Option<f64>,
}

/// What is wrong with a pattern file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PatternErrorKind {
    /// Not UTF-8 TOML, a wrong type, a missing or unknown key.
    Syntax,
    Degree,
    Coordinates,
    /// A point that is not three numbers.
    PointArity,
    NonFinite,
    RingLength,
    PoleNotPoint,
    TooFewRings,
    TooFewPoints,
    Color,
    Density,
    /// A control point so large that the net's volume is not a finite double.
    TooLarge,
    /// The rings enclose no volume.
    NoVolume,
    /// The surface passes through itself (rings that fold back along the pattern).
    SelfCrossing,
}

/// Why a pattern file cannot be loaded.
///
/// Each message names its cause once: `Read` keeps the I/O error as its
/// [`source`](std::error::Error::source) and does not repeat it in its own message (anyhow's
/// `{:#}` prints the chain).
#[derive(Debug, thiserror::Error)]
pub enum PatternError {
    #[error("{file}: cannot read the pattern file")]
    Read {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}:{line}:{column}: {message}")]
    Invalid {
        file: String,
        line: usize,
        column: usize,
        kind: PatternErrorKind,
        message: String,
    },
}

impl PatternError {
    /// The kind of an `Invalid` error.
    pub fn kind(&self) -> Option<PatternErrorKind> {
        match self {
            PatternError::Invalid { kind, .. } => Some(*kind),
            PatternError::Read { .. } => None,
        }
    }
}

/// A problem that does not stop the pattern from loading.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    pub file: String,
    pub line: usize,
    pub column: usize,
    pub message: String,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: {}",
            self.file, self.line, self.column, self.message
        )
    }
}

type SpannedPoint = Spanned<Vec<Spanned<f64>>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPattern {
    name: Option<String>,
    source: Option<String>,
    color: Option<Spanned<String>>,
    density: Option<Spanned<f64>>,
    degree: Option<Spanned<Vec<Spanned<i64>>>>,
    coordinates: Spanned<String>,
    rings: Spanned<Vec<Spanned<Vec<SpannedPoint>>>>,
}

/// Line and column (1-based, columns in characters) of a byte offset.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[start..].chars().count() + 1)
}

struct Located<'a> {
    file: &'a str,
    text: &'a str,
}

impl Located<'_> {
    fn error(&self, span: Range<usize>, kind: PatternErrorKind, message: String) -> PatternError {
        let (line, column) = line_column(self.text, span.start);
        PatternError::Invalid {
            file: self.file.to_string(),
            line,
            column,
            kind,
            message,
        }
    }
}

impl PatternSpec {
    /// Parses and validates a pattern file's text (`file` names it in messages); its surface
    /// is checked by [`PatternSolid::from_toml_str`].
    pub fn from_toml_str(file: &str, text: &str) -> Result<PatternSpec, PatternError> {
        parse(file, text).map(|(spec, _)| spec)
    }

    /// Control rings in prism coordinates.
    pub fn prism_rings(&self) -> Vec<Vec<DVec3>> {
        self.rings
            .iter()
            .map(|r| r.iter().map(|&p| self.coordinates.to_prism(p)).collect())
            .collect()
    }

    pub fn meta(&self) -> PatternMeta {
        PatternMeta {
            name: self.name.clone(),
            source: self.source.clone(),
            color: self.color,
            density: self.density,
        }
    }

    /// The file text: one ring per line, numbers in shortest round-trip form, so reading it
    /// back gives the same spec bit for bit.
    pub fn to_toml(&self) -> String {
        let quote = |s: &str| toml::Value::String(s.to_string()).to_string();
        let mut out = format!(
            "name = {}\nsource = {}\n",
            quote(&self.name),
            quote(&self.source)
        );
        if let Some(Rgb([r, g, b])) = self.color {
            out += &format!("color = \"#{r:02x}{g:02x}{b:02x}\"\n");
        }
        if let Some(d) = self.density {
            out += &format!("density = {d:?}\n");
        }
        out += &format!(
            "degree = [{}, {}]          # [around, along]\ncoordinates = \"{}\"\nrings = [\n",
            self.degree[0],
            self.degree[1],
            self.coordinates.as_str()
        );
        for ring in &self.rings {
            let points: Vec<String> = ring
                .iter()
                .map(|p| format!("[{:?}, {:?}, {:?}]", p[0], p[1], p[2]))
                .collect();
            out += &format!("  [{}],\n", points.join(", "));
        }
        out += "]\n";
        out
    }
}

/// Where the rings are in the text, for geometry errors found after parsing.
struct RingSpans {
    /// Per ring, per point.
    points: Vec<Vec<Range<usize>>>,
    rings: Vec<Range<usize>>,
    /// The `rings` array.
    all: Range<usize>,
}

fn parse(file: &str, text: &str) -> Result<(PatternSpec, RingSpans), PatternError> {
    let at = Located { file, text };
    let raw: RawPattern = toml::from_str(text).map_err(|e| {
        let message = e.message().trim().to_string();
        at.error(e.span().unwrap_or(0..0), PatternErrorKind::Syntax, message)
    })?;
    let degree = match &raw.degree {
        None => DEFAULT_DEGREE,
        Some(d) => {
            if d.get_ref().len() != 2 {
                return Err(at.error(
                    d.span(),
                    PatternErrorKind::Degree,
                    match d.get_ref().len() {
                        1 => "degree must be [around, along], not 1 number".to_string(),
                        n => format!("degree must be [around, along], not {n} numbers"),
                    },
                ));
            }
            let mut out = [0; 2];
            for (o, k) in out.iter_mut().zip(d.get_ref()) {
                if !(1..=5).contains(k.get_ref()) {
                    return Err(at.error(
                        k.span(),
                        PatternErrorKind::Degree,
                        format!("degree {} is outside 1..=5", k.get_ref()),
                    ));
                }
                *o = *k.get_ref() as usize;
            }
            out
        }
    };
    let coordinates = match raw.coordinates.get_ref().as_str() {
        "ratios" => Coordinates::Ratios,
        "prism" => Coordinates::Prism,
        other => {
            return Err(at.error(
                raw.coordinates.span(),
                PatternErrorKind::Coordinates,
                format!("unknown coordinates {other:?}: expected \"ratios\" ([cr_num, fe3_num, fe2_num]) or \"prism\" ([x, y, z])"),
            ))
        }
    };
    let color = match &raw.color {
        None => None,
        Some(c) => Some(Rgb::parse_hex(c.get_ref()).ok_or_else(|| {
            at.error(
                c.span(),
                PatternErrorKind::Color,
                format!("colour {:?} is not #rrggbb", c.get_ref()),
            )
        })?),
    };
    if let Some(d) = &raw.density {
        let v = *d.get_ref();
        if !(v.is_finite() && v > 0.0) {
            return Err(at.error(
                d.span(),
                PatternErrorKind::Density,
                format!("density {v} must be a positive, finite number"),
            ));
        }
    }
    let mut rings = Vec::new();
    let mut spans = Vec::new();
    for ring in raw.rings.get_ref() {
        let mut points = Vec::new();
        let mut point_spans = Vec::new();
        for p in ring.get_ref() {
            let xs = p.get_ref();
            if xs.len() != 3 {
                return Err(at.error(
                    p.span(),
                    PatternErrorKind::PointArity,
                    format!("a control point has three coordinates, not {}", xs.len()),
                ));
            }
            if let Some(bad) = xs.iter().find(|x| !x.get_ref().is_finite()) {
                return Err(at.error(
                    bad.span(),
                    PatternErrorKind::NonFinite,
                    format!("coordinate {} is not a finite number", bad.get_ref()),
                ));
            }
            points.push([*xs[0].get_ref(), *xs[1].get_ref(), *xs[2].get_ref()]);
            point_spans.push(p.span());
        }
        rings.push(points);
        spans.push(point_spans);
    }
    let spec = PatternSpec {
        name: raw.name.unwrap_or_else(|| file.to_string()),
        source: raw.source.unwrap_or_default(),
        color,
        density: raw.density.map(|d| *d.get_ref()),
        degree,
        coordinates,
        rings,
    };
    let spans = RingSpans {
        points: spans,
        rings: raw.rings.get_ref().iter().map(|r| r.span()).collect(),
        all: raw.rings.span(),
    };
    Ok((spec, spans))
}

/// How far outside the prism `p` lies (0 inside), in prism units of the base's barycentric
/// coordinates and of height.
fn outside_by(p: DVec3) -> f64 {
    if PRISM.contains(p, 0.0) {
        return 0.0;
    }
    // Bisect the tolerance that PRISM.contains needs.
    let (mut lo, mut hi) = (0.0, 1.0f64);
    while !PRISM.contains(p, hi) {
        hi *= 2.0;
        if hi > 1e12 {
            return hi;
        }
    }
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        if PRISM.contains(p, mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// The control point (ring, point) of `rings` nearest `p`.
fn nearest_control_point(rings: &[Vec<DVec3>], p: DVec3) -> (usize, usize) {
    let mut best = (f64::INFINITY, (0, 0));
    for (r, ring) in rings.iter().enumerate() {
        for (i, q) in ring.iter().enumerate() {
            let d = q.distance_squared(p);
            if d < best.0 {
                best = (d, (r, i));
            }
        }
    }
    best.1
}

impl PatternSolid {
    /// Reads a pattern from TOML text; `file` names it in messages.
    pub fn from_toml_str(
        file: &str,
        text: &str,
    ) -> Result<(PatternSolid, PatternMeta, Vec<Warning>), PatternError> {
        let (spec, spans) = parse(file, text)?;
        let at = Located { file, text };
        let rings = spec.prism_rings();
        let solid = PatternSolid::new(spec.degree, &rings).map_err(|e| {
            let (kind, span) = geometry_error_place(&e, &spans);
            at.error(span, kind, e.to_string())
        })?;
        if let Some(p) = check::self_crossing(&solid) {
            let (ring, point) = nearest_control_point(&rings, p);
            return Err(at.error(
                spans.points[ring][point].clone(),
                PatternErrorKind::SelfCrossing,
                format!(
                    "the surface passes through itself near ring {ring}, point {point} (as rings \
                     that fold back along the pattern make it); a solid must not"
                ),
            ));
        }
        let warnings = check::farthest_outside(&solid, outside_by, OUTSIDE_TOLERANCE)
            .map(|(d, p)| {
                let (ring, point) = nearest_control_point(&rings, p);
                let (line, column) = line_column(text, spans.points[ring][point].start);
                Warning {
                    file: file.to_string(),
                    line,
                    column,
                    message: format!(
                        "the surface leaves the prism by up to {d:.3} prism units, farthest near \
                         this control point (ring {ring}, point {point})"
                    ),
                }
            })
            .into_iter()
            .collect();
        Ok((solid, spec.meta(), warnings))
    }

    /// Reads a pattern file.
    pub fn from_toml_file(
        path: &Path,
    ) -> Result<(PatternSolid, PatternMeta, Vec<Warning>), PatternError> {
        let file = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| PatternError::Read {
            file: file.clone(),
            source,
        })?;
        let text = std::str::from_utf8(&bytes).map_err(|e| {
            let valid = std::str::from_utf8(&bytes[..e.valid_up_to()]).unwrap_or_default();
            let (line, column) = line_column(valid, valid.len());
            PatternError::Invalid {
                file: file.clone(),
                line,
                column,
                kind: PatternErrorKind::Syntax,
                message: "not UTF-8 text: a pattern file is UTF-8 TOML".to_string(),
            }
        })?;
        PatternSolid::from_toml_str(&file, text)
    }
}

/// The kind and the place of a geometry error.
fn geometry_error_place(
    e: &PatternGeometryError,
    spans: &RingSpans,
) -> (PatternErrorKind, Range<usize>) {
    let ring = |r: usize| spans.rings.get(r).unwrap_or(&spans.all).clone();
    let whole = spans.all.clone();
    use PatternErrorKind as K;
    use PatternGeometryError as G;
    match *e {
        G::Degree { .. } => (K::Degree, whole),
        G::TooFewRings { .. } => (K::TooFewRings, whole),
        G::PoleNotPoint { ring: r, .. } => (K::PoleNotPoint, ring(r)),
        G::RingLength { ring: r, .. } => (K::RingLength, ring(r)),
        G::TooFewPoints { ring: r, .. } => (K::TooFewPoints, ring(r)),
        G::NonFinite { ring: r, point } => (K::NonFinite, spans.points[r][point].clone()),
        G::TooLarge { ring: r, point } => (K::TooLarge, spans.points[r][point].clone()),
        G::NoVolume { .. } => (K::NoVolume, whole),
    }
}
