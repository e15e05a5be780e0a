//! The fuzz targets, one function per parser: each takes any bytes, must not panic, must not
//! take long, and must not allocate by a count that the input declares before the data is
//! there; whatever it accepts must keep the reader's guarantees. The libFuzzer binaries in
//! `fuzz_targets/` call these, and so do the short stable runs of `tests/it/fuzz_parsers.rs`
//! (this file is included there), so both test the same thing.

use prismview::composition::{read_samples_from_reader, ReadOptions, PRISM};
use prismview::io::{obj, ply};
use prismview::scene::Camera;
use prismview::solid::{PatternSolid, Surface};

/// Whether `s` holds a character that must not reach a terminal.
fn unsafe_text(s: &str) -> bool {
    s.chars()
        .any(|c| prismview::text::safe_char(c, false) != Some(c))
}

/// The sample reader (CSV, any encoding): every row it keeps lies in the prism and its text
/// is safe.
pub fn sample_csv(data: &[u8]) {
    for strict in [false, true] {
        let opts = ReadOptions {
            strict,
            ..ReadOptions::default()
        };
        if let Ok(table) = read_samples_from_reader("fuzz.csv", data, &opts) {
            check_table(&table);
        }
    }
}

fn check_table(table: &prismview::composition::SampleTable) {
    for row in &table.rows {
        assert!(PRISM.contains(row.prism, 1e-9), "{row:?}");
        assert_eq!(row.text.len(), table.text_headers.len());
        assert!(!row.text.iter().any(|t| unsafe_text(t)), "{row:?}");
    }
    assert!(!table.text_headers.iter().any(|t| unsafe_text(t)));
}

/// The spreadsheet path (.xlsx, .xls, .ods by their bytes), first sheet.
pub fn spreadsheet(data: &[u8]) {
    if let Ok(table) =
        prismview::composition::read_workbook("fuzz.xlsx", data, &ReadOptions::default())
    {
        check_table(&table);
    }
}

/// Pattern TOML: a pattern it accepts tessellates to a closed, outward mesh.
pub fn pattern_toml(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok((solid, _, _)) = PatternSolid::from_toml_str("fuzz.toml", text) {
        let diagonal = solid.bounds().diagonal();
        let t = solid.tessellate(0.05 * diagonal);
        assert!(t.mesh.check().is_ok(), "{:?}", t.mesh.check());
    }
}

/// PLY scenes, ASCII and binary of either byte order: every face names a vertex of its mesh.
pub fn ply(data: &[u8]) {
    if let Ok(meshes) = ply::read_ply_bytes("fuzz.ply", data) {
        check_meshes(&meshes);
    }
}

/// OBJ text.
pub fn obj(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    if let Ok(meshes) = obj::read_obj_str("fuzz.obj", &text) {
        check_meshes(&meshes);
    }
}

fn check_meshes(meshes: &[prismview::io::NamedMesh]) {
    for (_, _, mesh) in meshes {
        let n = mesh.positions.len();
        assert!(mesh.triangles.iter().flatten().all(|&i| (i as usize) < n));
        assert!(mesh.positions.iter().all(|p| p.is_finite()));
    }
}

/// The camera JSON: a camera it accepts is one the projection can use.
pub fn camera_json(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(camera) = Camera::from_json_str("fuzz.json", text) {
        assert!(camera.validate().is_ok());
    }
}

/// A fuzz target: any bytes in, a panic when a guarantee fails.
pub type Target = fn(&[u8]);

/// Every target by name, for the runners.
pub const TARGETS: [(&str, Target); 6] = [
    ("sample_csv", sample_csv),
    ("spreadsheet", spreadsheet),
    ("pattern_toml", pattern_toml),
    ("ply", ply),
    ("obj", obj),
    ("camera_json", camera_json),
];
