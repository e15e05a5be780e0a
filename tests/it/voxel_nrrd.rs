//! NRRD output: header fields as DESIGN.md §11 and the NRRD0004 format ask, and data byte
//! counts, raw and gzip (decompressed and counted), against the voxel grid they came from.

use std::collections::HashMap;
use std::io::Read;

use crate::common::analytic::{exact_columns, Cuboid, Sphere};
use glam::DVec3;
use prismview::analysis::voxel::grid::{LABEL_PATTERN, LABEL_SAMPLES};
use prismview::analysis::{ColumnGrid, VoxelGrid};
use prismview::commands::voxelize::nrrd_header;
use prismview::io::nrrd::{write_u8_volume, NrrdEncoding};
use prismview::solid::Surface;
use prismview::style::Group;

/// Splits a NRRD file into its header fields (`field: value`, and `key:=value` with the key
/// prefixed by `=`) and its data section.
fn parse(bytes: &[u8]) -> (String, HashMap<String, String>, &[u8]) {
    let end = bytes
        .windows(2)
        .position(|w| w == b"\n\n")
        .expect("a blank line ends the header");
    let text = std::str::from_utf8(&bytes[..end]).expect("the header is text");
    let mut lines = text.lines();
    let magic = lines.next().unwrap().to_owned();
    let mut fields = HashMap::new();
    for line in lines.filter(|l| !l.starts_with('#')) {
        if let Some((k, v)) = line.split_once(":=") {
            fields.insert(format!("={k}"), v.to_owned());
        } else {
            let (k, v) = line.split_once(": ").expect("field: value");
            assert!(
                fields.insert(k.to_owned(), v.to_owned()).is_none(),
                "{k} twice"
            );
        }
    }
    (magic, fields, &bytes[end + 2..])
}

fn vectors(s: &str) -> Vec<DVec3> {
    s.split_whitespace()
        .map(|v| {
            let n: Vec<f64> = v
                .trim_matches(['(', ')'])
                .split(',')
                .map(|x| x.parse().unwrap())
                .collect();
            DVec3::new(n[0], n[1], n[2])
        })
        .collect()
}

#[test]
fn header_fields_and_byte_counts() {
    let sphere = Sphere {
        centre: DVec3::new(0.4, 0.3, 0.5),
        radius: 0.2,
    };
    let cuboid = Cuboid {
        min: DVec3::new(0.35, 0.2, 0.3),
        max: DVec3::new(0.8, 0.45, 0.6),
    };
    let bounds = sphere.bounds().union(cuboid.bounds());
    let grid = ColumnGrid::around(bounds, 24);
    let cols = exact_columns(grid, &[&sphere, &cuboid]);
    let vox = VoxelGrid::from_columns(&cols, vec![Group::Pattern, Group::Samples]).unwrap();
    let names = ["trend".to_string(), "new grains".to_string()];
    let header = nrrd_header(&vox, &names);
    let counts = vox.label_counts();
    assert!(
        counts.iter().all(|&c| c > 0),
        "every label occurs: {counts:?}"
    );
    let cells = grid.cells();

    for encoding in [NrrdEncoding::Raw, NrrdEncoding::Gzip] {
        let bytes = write_u8_volume(Vec::new(), &header, encoding, |k, buf| {
            vox.fill_z_slice(k, buf)
        })
        .unwrap();
        let (magic, f, data) = parse(&bytes);
        assert_eq!(magic, "NRRD0004");
        assert_eq!(f["type"], "uint8");
        assert_eq!(f["dimension"], "3");
        assert_eq!(f["space dimension"], "3");
        assert_eq!(f["sizes"], "24 24 24");
        assert_eq!(f["encoding"], encoding.name());
        assert_eq!(f["centers"], "cell cell cell");
        assert!(
            !f.contains_key("space"),
            "space and space dimension exclude each other"
        );
        let d = vectors(&f["space directions"]);
        assert_eq!(
            d,
            [
                DVec3::X * grid.spacing.x,
                DVec3::Y * grid.spacing.y,
                DVec3::Z * grid.spacing.z
            ]
        );
        // The origin is the first voxel's centre.
        let o = vectors(&f["space origin"])[0];
        assert_eq!(o, grid.centre(0, 0, 0));
        assert!(
            f["=prismview_label_bit_1"].contains("trend")
                && f["=prismview_label_bit_2"].contains("new grains")
        );

        let raw = match encoding {
            NrrdEncoding::Raw => data.to_vec(),
            NrrdEncoding::Gzip => {
                let mut out = Vec::new();
                flate2::read::GzDecoder::new(data)
                    .read_to_end(&mut out)
                    .unwrap();
                assert!(data.len() < out.len() / 4, "labels compress");
                out
            }
        };
        assert_eq!(raw.len(), cells, "{encoding:?}: one byte a voxel");
        let mut seen = [0u64; 4];
        raw.iter().for_each(|&b| seen[b as usize] += 1);
        assert_eq!(seen, counts, "{encoding:?}");
        // x fastest, then y, then z: byte (i, j, k) is the label at voxel (i, j, k).
        for (i, j, k) in [
            (0, 0, 0),
            (5, 9, 12),
            (12, 8, 11),
            (23, 23, 23),
            (15, 6, 10),
        ] {
            let b = raw[i + 24 * (j + 24 * k)];
            assert_eq!(b, vox.label(vox.mask(i, j, k)), "({i}, {j}, {k})");
            let c = grid.centre(i, j, k);
            let want = (sphere.contains(c) as u8) * LABEL_PATTERN
                + (cuboid.contains(c) as u8) * LABEL_SAMPLES;
            assert_eq!(b, want, "({i}, {j}, {k}) at {c}");
        }
    }
}
