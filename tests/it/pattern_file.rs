//! The pattern TOML: a valid file loads and round-trips; each kind of mistake is an error
//! naming the file, line and column; a surface outside the prism is a warning.

use prismview::solid::pattern::file::{Coordinates, PatternError, PatternErrorKind, PatternSpec};
use prismview::solid::{PatternSolid, Surface};
use prismview::style::Rgb;

/// A ring of `n` points around (c, f3, f2) in ratio coordinates.
fn ring(n: usize, c: f64, f3: f64, f2: f64, r: f64) -> String {
    let pts: Vec<String> = (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            format!(
                "[{:.4}, {:.4}, {:.4}]",
                c + r * a.cos(),
                f3 + 0.5 * r * a.sin(),
                f2
            )
        })
        .collect();
    format!("  [{}],\n", pts.join(", "))
}

fn file(degree: &str, coordinates: &str, rings: &[String]) -> String {
    format!(
        "name = \"Example trend\"\nsource = \"made up for a test\"\ncolor = \"#3b82f6\"\ndensity = 1.5\n\
         degree = {degree}\ncoordinates = \"{coordinates}\"\nrings = [\n{}]\n",
        rings.concat()
    )
}

fn good_rings() -> Vec<String> {
    vec![
        "  [[0.55, 0.06, 0.30]],\n".to_string(),
        ring(6, 0.55, 0.06, 0.32, 0.05),
        ring(6, 0.56, 0.07, 0.40, 0.08),
        ring(6, 0.57, 0.08, 0.48, 0.06),
        "  [[0.58, 0.10, 0.55]],\n".to_string(),
    ]
}

fn invalid(text: &str) -> (PatternErrorKind, usize, usize, String) {
    match PatternSolid::from_toml_str("bad.toml", text) {
        Err(e @ PatternError::Invalid { .. }) => {
            let msg = e.to_string();
            assert!(msg.starts_with("bad.toml:"), "{msg}");
            let PatternError::Invalid {
                kind, line, column, ..
            } = e
            else {
                unreachable!()
            };
            (kind, line, column, msg)
        }
        Err(e) => panic!("unexpected {e}"),
        Ok(_) => panic!("accepted:\n{text}"),
    }
}

#[test]
fn a_valid_file_loads_and_round_trips() {
    let text = file("[3, 3]", "ratios", &good_rings());
    let (solid, meta, warnings) = PatternSolid::from_toml_str("ok.toml", &text).unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    assert_eq!(meta.name, "Example trend");
    assert_eq!(meta.color, Some(Rgb([0x3b, 0x82, 0xf6])));
    assert_eq!(meta.density, Some(1.5));
    let t = solid.tessellate(1e-3);
    assert_eq!(t.mesh.check().unwrap().euler_characteristic, 2);
    let spec = PatternSpec::from_toml_str("ok.toml", &text).unwrap();
    assert_eq!(spec.coordinates, Coordinates::Ratios);
    assert_eq!(spec.degree, [3, 3]);
    let again = PatternSpec::from_toml_str("again.toml", &spec.to_toml()).unwrap();
    assert_eq!(again, spec);
    // Integers are numbers too.
    let ints = text.replace("[[0.55, 0.06, 0.30]]", "[[1, 0, 0]]");
    assert!(PatternSolid::from_toml_str("ints.toml", &ints).is_ok());
}

#[test]
fn malformed_toml_names_the_line() {
    let mut text = file("[3, 3]", "ratios", &good_rings());
    text = text.replace("density = 1.5", "density = = 1.5");
    let (kind, line, _, msg) = invalid(&text);
    assert_eq!((kind, line), (PatternErrorKind::Syntax, 4), "{msg}");
    let (kind, line, _, _) =
        invalid(&file("[3, 3]", "ratios", &good_rings()).replace("density", "densty"));
    assert_eq!(
        (kind, line),
        (PatternErrorKind::Syntax, 4),
        "unknown keys are errors"
    );
    let (kind, ..) = invalid("name = \"x\"\n");
    assert_eq!(kind, PatternErrorKind::Syntax, "missing keys");
}

#[test]
fn ring_of_the_wrong_length_names_its_line() {
    let mut rings = good_rings();
    rings[2] = ring(5, 0.56, 0.07, 0.40, 0.08);
    let (kind, line, column, msg) = invalid(&file("[3, 3]", "ratios", &rings));
    assert_eq!(
        (kind, line, column),
        (PatternErrorKind::RingLength, 10, 3),
        "{msg}"
    );
    assert!(msg.contains("ring 2 has 5 points"), "{msg}");
}

#[test]
fn too_few_rings_or_points_for_the_degree() {
    let rings = good_rings();
    let (kind, line, ..) = invalid(&file("[3, 5]", "ratios", &rings));
    assert_eq!((kind, line), (PatternErrorKind::TooFewRings, 7));
    let few: Vec<String> = vec![
        rings[0].clone(),
        ring(3, 0.55, 0.06, 0.32, 0.05),
        ring(3, 0.56, 0.07, 0.40, 0.08),
        ring(3, 0.57, 0.08, 0.48, 0.06),
        rings[4].clone(),
    ];
    let (kind, line, _, msg) = invalid(&file("[3, 3]", "ratios", &few));
    assert_eq!((kind, line), (PatternErrorKind::TooFewPoints, 9), "{msg}");
    assert!(PatternSolid::from_toml_str("ok.toml", &file("[2, 3]", "ratios", &few)).is_ok());
    let mut pole = rings.clone();
    pole[4] = ring(6, 0.57, 0.08, 0.55, 0.02);
    let (kind, line, ..) = invalid(&file("[3, 3]", "ratios", &pole));
    assert_eq!((kind, line), (PatternErrorKind::PoleNotPoint, 12));
}

#[test]
fn non_finite_numbers_are_errors() {
    for bad in ["nan", "inf", "-inf"] {
        let text = file("[3, 3]", "ratios", &good_rings())
            .replace("[[0.58, 0.10, 0.55]]", &format!("[[0.58, {bad}, 0.55]]"));
        let (kind, line, column, msg) = invalid(&text);
        assert_eq!(
            (kind, line, column),
            (PatternErrorKind::NonFinite, 12, 11),
            "{msg}"
        );
    }
    let text = file("[3, 3]", "ratios", &good_rings()).replace("density = 1.5", "density = nan");
    assert_eq!(invalid(&text).0, PatternErrorKind::Density);
}

#[test]
fn points_need_three_coordinates() {
    let text =
        file("[3, 3]", "ratios", &good_rings()).replace("[[0.55, 0.06, 0.30]]", "[[0.55, 0.06]]");
    let (kind, line, column, _) = invalid(&text);
    assert_eq!((kind, line, column), (PatternErrorKind::PointArity, 8, 4));
}

#[test]
fn unknown_coordinates_and_bad_degrees() {
    let (kind, line, column, msg) = invalid(&file("[3, 3]", "oxides", &good_rings()));
    assert_eq!(
        (kind, line, column),
        (PatternErrorKind::Coordinates, 6, 15),
        "{msg}"
    );
    for (deg, col) in [("[0, 3]", 11), ("[3, 6]", 14), ("[3, -1]", 14)] {
        let (kind, line, column, msg) = invalid(&file(deg, "ratios", &good_rings()));
        assert_eq!(
            (kind, line, column),
            (PatternErrorKind::Degree, 5, col),
            "{msg}"
        );
    }
    let (kind, .., msg) = invalid(&file("[3]", "ratios", &good_rings()));
    assert_eq!(kind, PatternErrorKind::Degree);
    assert!(msg.ends_with("not 1 number"), "{msg}");
    let (kind, ..) = invalid(&file("[3, 3]", "ratios", &good_rings()).replace("#3b82f6", "blue"));
    assert_eq!(kind, PatternErrorKind::Color);
}

#[test]
fn huge_control_points_are_too_large_not_flat() {
    let text = "name = \"big\"\ndegree = [2, 2]\ncoordinates = \"prism\"\nrings = [\n\
                [[0.5, 0.3, 0.1]],\n\
                [[0.4, 0.2, 0.5], [0.6, 0.2, 0.5], [1e300, 0.4, 0.5]],\n\
                [[0.4, 0.2, 0.6], [0.6, 0.2, 0.6], [0.5, 0.4, 0.6]],\n\
                [[0.5, 0.3, 0.9]],\n]\n";
    let (kind, line, column, msg) = invalid(text);
    assert_eq!(
        (kind, line, column),
        (PatternErrorKind::TooLarge, 6, 36),
        "{msg}"
    );
    assert!(msg.ends_with("point 2 of ring 1 is too large: a control net this size has no finite volume in double precision"), "{msg}");
}

#[test]
fn flat_rings_are_an_error() {
    let encloses_nothing = |degree: &str, rings: &[String]| {
        assert_eq!(
            invalid(&file(degree, "ratios", rings)).0,
            PatternErrorKind::NoVolume
        );
    };
    // Same Fe2# everywhere: a flat net encloses nothing.
    encloses_nothing(
        "[3, 3]",
        &[
            "  [[0.55, 0.06, 0.40]],\n".to_string(),
            ring(6, 0.55, 0.06, 0.40, 0.05),
            ring(6, 0.56, 0.07, 0.40, 0.08),
            ring(6, 0.57, 0.08, 0.40, 0.06),
            "  [[0.58, 0.10, 0.40]],\n".to_string(),
        ],
    );
    // Every point the same: a net of size 0, whose surface rounding gives a volume of ~1e-50.
    let pole = "  [[0.5, 0.1, 0.3]],\n".to_string();
    let point = ring(3, 0.5, 0.1, 0.3, 0.0);
    encloses_nothing("[2, 2]", &[pole.clone(), point.clone(), point, pole]);
}

#[test]
fn a_surface_outside_the_prism_warns() {
    let text = file("[3, 3]", "prism", &good_rings())
        .replace("[[0.58, 0.10, 0.55]]", "[[0.58, -0.01, 0.55]]");
    let (_, _, warnings) = PatternSolid::from_toml_str("w.toml", &text).unwrap();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    let w = &warnings[0];
    assert_eq!((w.line, w.column), (12, 4));
    assert!(
        w.message
            .contains("the surface leaves the prism by up to 0.01"),
        "{w}"
    );
    assert!(w.to_string().starts_with("w.toml:12:4: "));
}

#[test]
fn a_missing_file_is_named() {
    let e = PatternSolid::from_toml_file(std::path::Path::new("/nonexistent/p.toml"))
        .err()
        .unwrap();
    assert!(e.to_string().contains("/nonexistent/p.toml"));
}
