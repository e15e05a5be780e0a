//! The fuzz targets of `fuzz/targets.rs` on stable, a short run inside `cargo test`: random
//! bytes and mutations (a byte changed, the input cut, a stretch repeated) of a valid seed
//! per format, no input taking long, and the regressions kept as literals. The
//! long libFuzzer runs use the same targets (`fuzz/`, nightly).

use std::time::{Duration, Instant};

use proptest::prelude::*;

#[path = "../../fuzz/targets.rs"]
mod targets;

/// Valid inputs of every target, to mutate.
fn seeds(target: &str) -> Vec<Vec<u8>> {
    let demo = |f: &str| std::fs::read(format!("{}/data/{f}", env!("CARGO_MANIFEST_DIR"))).unwrap();
    match target {
        "sample_csv" => vec![
            demo("demo-samples.csv"),
            b"Cr#;Fe3#;Mg#\r\n0,5;0,1;0,5\r\n\"x\";1;2\n".to_vec(),
        ],
        "spreadsheet" => vec![xlsx()],
        "pattern_toml" => vec![demo("demo-pattern.toml")],
        "ply" => ply_seeds(),
        "obj" => vec![b"o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n".to_vec()],
        "camera_json" => vec![br#"{"eye":[2,2,1],"target":[0.5,0.3,0.5],"up":[0,0,1],"fov_y_deg":40,"width":64,"height":48,"projection":"perspective","ortho_height":1}"#.to_vec()],
        other => panic!("no seeds for {other}"),
    }
}

fn xlsx() -> Vec<u8> {
    let mut book = rust_xlsxwriter::Workbook::new();
    let sheet = book.add_worksheet();
    for (c, h) in ["Sample", "Cr#", "Fe3#", "Mg#"].iter().enumerate() {
        sheet.write_string(0, c as u16, *h).unwrap();
    }
    sheet.write_string(1, 0, "A").unwrap();
    for (c, v) in [0.5, 0.1, 0.5].iter().enumerate() {
        sheet.write_number(1, 1 + c as u16, *v).unwrap();
    }
    book.save_to_buffer().unwrap()
}

/// A tetrahedron as PLY in ASCII and both binary orders.
fn ply_seeds() -> Vec<Vec<u8>> {
    let header = |format: &str| {
        format!(
            "ply\nformat {format} 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
             property float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n"
        )
    };
    let vertices = [
        [0.0f32, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let faces = [[0i32, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]];
    let mut ascii = header("ascii");
    for v in vertices {
        ascii += &format!("{} {} {}\n", v[0], v[1], v[2]);
    }
    for f in faces {
        ascii += &format!("3 {} {} {}\n", f[0], f[1], f[2]);
    }
    let binary = |format: &str, big: bool| {
        let mut out = header(format).into_bytes();
        for v in vertices.iter().flatten() {
            out.extend(if big {
                v.to_be_bytes()
            } else {
                v.to_le_bytes()
            });
        }
        for f in faces {
            out.push(3);
            for i in f {
                out.extend(if big {
                    i.to_be_bytes()
                } else {
                    i.to_le_bytes()
                });
            }
        }
        out
    };
    vec![
        ascii.into_bytes(),
        binary("binary_little_endian", false),
        binary("binary_big_endian", true),
    ]
}

/// `seed` changed by one of three edits chosen by `kind`, at `at`.
fn mutate(seed: &[u8], kind: u8, at: usize, byte: u8) -> Vec<u8> {
    let mut out = seed.to_vec();
    if out.is_empty() {
        return vec![byte];
    }
    let i = at % out.len();
    match kind % 3 {
        0 => out[i] = byte,
        1 => out.truncate(i),
        _ => {
            let stretch = out[i..(i + 1 + byte as usize).min(out.len())].to_vec();
            out.splice(i..i, stretch);
        }
    }
    out
}

/// The longest an input may take here: libFuzzer's `-timeout=1` is the real bound; on this
/// shared machine a valid pattern (parsed, checked, tessellated) took 1.04 s once under a
/// load of 10, so the bound here catches hangs, not a slow second.
const SLOWEST: Duration = Duration::from_secs(5);

/// Runs `target` on `input`, which must end within [`SLOWEST`].
fn run(name: &str, target: fn(&[u8]), input: &[u8]) {
    let start = Instant::now();
    target(input);
    let took = start.elapsed();
    assert!(took < SLOWEST, "{name}: {took:?} on {input:?}");
}

proptest! {
    // 256 cases each in `cargo test`; FUZZ_CASES=N for a longer run.
    #![proptest_config(ProptestConfig::with_cases(
        std::env::var("FUZZ_CASES").ok().and_then(|n| n.parse().ok()).unwrap_or(256)
    ))]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..1500)) {
        for (name, target) in targets::TARGETS {
            run(name, target, &bytes);
        }
    }

    #[test]
    fn mutated_valid_inputs_never_panic(kind in any::<u8>(), at in any::<usize>(), byte in any::<u8>()) {
        for (name, target) in targets::TARGETS {
            for seed in seeds(name) {
                run(name, target, &mutate(&seed, kind, at, byte));
            }
        }
    }
}

/// The mutations start from inputs each parser accepts.
#[test]
fn the_seeds_are_valid_inputs() {
    use prismview::composition::{read_samples_from_reader, read_workbook, ReadOptions};
    use prismview::io::{obj, ply};
    let o = ReadOptions::default();
    let text = |s: &[u8]| String::from_utf8(s.to_vec()).unwrap();
    for s in seeds("sample_csv") {
        assert!(read_samples_from_reader("s.csv", &s[..], &o).is_ok());
    }
    for s in seeds("spreadsheet") {
        assert_eq!(read_workbook("s.xlsx", &s, &o).unwrap().rows.len(), 1);
    }
    for s in seeds("pattern_toml") {
        assert!(prismview::solid::PatternSolid::from_toml_str("p.toml", &text(&s)).is_ok());
    }
    for s in seeds("ply") {
        assert_eq!(
            ply::read_ply_bytes("s.ply", &s).unwrap()[0]
                .2
                .triangles
                .len(),
            4
        );
    }
    for s in seeds("obj") {
        assert_eq!(
            obj::read_obj_str("s.obj", &text(&s)).unwrap()[0]
                .2
                .triangles
                .len(),
            4
        );
    }
    for s in seeds("camera_json") {
        assert!(prismview::scene::Camera::from_json_str("c.json", &text(&s)).is_ok());
    }
    // `FUZZ_SEEDS_OUT=DIR` also writes them as libFuzzer's first corpus, DIR/TARGET/seed-N.
    let out = std::env::var_os("FUZZ_SEEDS_OUT").map(std::path::PathBuf::from);
    for (name, target) in targets::TARGETS {
        for (n, seed) in seeds(name).into_iter().enumerate() {
            run(name, target, &seed);
            if let Some(out) = &out {
                std::fs::create_dir_all(out.join(name)).unwrap();
                std::fs::write(out.join(name).join(format!("seed-{n}")), &seed).unwrap();
            }
        }
    }
}

/// Declared counts far beyond the bytes there: refused at once, nothing allocated by them.
#[test]
fn huge_declared_counts_allocate_nothing() {
    for format in ["ascii", "binary_little_endian", "binary_big_endian"] {
        let text = format!(
            "ply\nformat {format} 1.0\nelement vertex 4000000000\nproperty float x\n\
             property float y\nproperty float z\nelement face 4000000000\n\
             property list uchar int vertex_indices\nend_header\n0 0 0\n"
        );
        run("ply", targets::ply, text.as_bytes());
    }
}

/// Found by the mutations above: a cell reference of many letters overflowed calamine's
/// column arithmetic (a panic in builds with overflow checks). Now an error naming the file.
#[test]
fn a_cell_reference_of_many_letters_is_an_error_not_a_panic() {
    use std::io::Write;
    let sheet = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\
        <worksheet xmlns=\"http://schemas.openxmlformats.org/spreadsheetml/2006/main\">\
        <dimension ref=\"A1:ZZZZZZZZZZZZZZ2\"/><sheetData>\
        <row r=\"1\"><c r=\"ZZZZZZZZZZZZZZ1\" t=\"inlineStr\"><is><t>Cr#</t></is></c></row>\
        </sheetData></worksheet>";
    let parts = [
        (
            "[Content_Types].xml",
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\
             <Types xmlns=\"http://schemas.openxmlformats.org/package/2006/content-types\">\
             <Default Extension=\"xml\" ContentType=\"application/xml\"/></Types>",
        ),
        (
            "xl/workbook.xml",
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\
             <workbook xmlns=\"http://schemas.openxmlformats.org/spreadsheetml/2006/main\" \
             xmlns:r=\"http://schemas.openxmlformats.org/officeDocument/2006/relationships\">\
             <sheets><sheet name=\"S\" sheetId=\"1\" r:id=\"rId1\"/></sheets></workbook>",
        ),
        (
            "xl/_rels/workbook.xml.rels",
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\
             <Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">\
             <Relationship Id=\"rId1\" Type=\"http://schemas.openxmlformats.org/officeDocument/2006/relationships/worksheet\" \
             Target=\"worksheets/sheet1.xml\"/></Relationships>",
        ),
        ("xl/worksheets/sheet1.xml", sheet),
    ];
    let mut bytes = Vec::new();
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(&mut bytes));
    for (name, text) in parts {
        zip.start_file(name, zip::write::SimpleFileOptions::default())
            .unwrap();
        zip.write_all(text.as_bytes()).unwrap();
    }
    zip.finish().unwrap();
    run("spreadsheet", targets::spreadsheet, &bytes);
    let read = prismview::composition::read_workbook(
        "long.xlsx",
        &bytes,
        &prismview::composition::ReadOptions::default(),
    );
    let e = read.unwrap_err().to_string();
    assert!(e.starts_with("long.xlsx"), "{e}");
}

/// The demo pattern's text, which the `pattern_toml` finds below are small edits of.
fn demo_pattern() -> String {
    std::fs::read_to_string(format!(
        "{}/data/demo-pattern.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

/// Found by libFuzzer (`pattern_toml`, over its 1 s timeout once under coverage tracing with a
/// build beside it): the demo pattern with one control point 50 prism units off (0.68 s alone
/// under coverage tracing, 0.12 s here), parsed, checked and tessellated to 5 % of its
/// bounds' diagonal.
#[test]
fn a_control_point_far_off_the_prism_is_read_in_time() {
    let demo = demo_pattern();
    let far = demo.replacen("0.6585378666040667]", "50.865378666040667]", 1);
    assert_ne!(far, demo);
    run("pattern_toml", targets::pattern_toml, far.as_bytes());
}

/// Found by libFuzzer (`pattern_toml`, over its 1 s timeout once under coverage tracing, with
/// a build and a second fuzzer beside it): the demo pattern with a point of its last ring
/// pulled from z = 1.008 down through the whole solid to z = 0.008 (0.41 s alone under
/// tracing, against the demo's 0.15 s). Not a hang: the surface's checks and tessellation.
#[test]
fn a_ring_point_pulled_through_the_solid_is_read_in_time() {
    let demo = demo_pattern();
    let pulled = demo.replacen(", 1.008078200909192]", ", 0.008078200909192]", 1);
    assert_ne!(pulled, demo);
    run("pattern_toml", targets::pattern_toml, pulled.as_bytes());
}

/// Found by libFuzzer (`pattern_toml`, 2.1–2.5 s under coverage tracing and debug assertions,
/// so `-timeout=3` for the run of 10⁶): the demo pattern with the first control point of its fifth
/// ring moved 8 prism units off. The work is bounded (the tessellation's grid stops at
/// `MAX_CELLS`); here, without the tracing, it takes 0.05 s.
#[test]
fn a_control_point_eight_units_off_is_read_in_time() {
    let demo = demo_pattern();
    let far = demo.replacen("[[0.7292169575524905", "[[8.7292169575524905", 1);
    assert_ne!(far, demo);
    let t0 = Instant::now();
    run("pattern_toml", targets::pattern_toml, far.as_bytes());
    println!("{:.3} s", t0.elapsed().as_secs_f64());
}

/// Found by libFuzzer (`pattern_toml`, the slowest of the four units over 1 s in the run of
/// 10⁶ that docs/fuzzing.md reports: 3.7 s alone under coverage tracing and debug assertions),
/// kept as libFuzzer wrote it: the demo pattern of degree 4 around and 2 along, a control point
/// 10 and one 90 prism units off, and a dozen digits changed. Bounded as the others (the
/// tessellation's grid stops at `MAX_CELLS`).
#[test]
fn a_reshaped_net_with_points_far_off_is_read_in_time() {
    let unit = std::fs::read(format!(
        "{}/tests/fixtures/fuzz/pattern-toml-slow-unit.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let t0 = Instant::now();
    run("pattern_toml", targets::pattern_toml, &unit);
    println!("{:.3} s", t0.elapsed().as_secs_f64());
}
