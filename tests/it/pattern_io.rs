//! PLY and OBJ: a pattern's mesh and a second solid written and read back in every encoding,
//! foreign variants (float, big endian, other list types, extra properties and elements,
//! v/vt/vn forms, negative indices, polygons), and errors that name the place.

use glam::DVec3;
use prismview::io::obj::{read_obj_str, write_obj};
use prismview::io::ply::{read_ply_bytes, write_ply, write_ply_as, PlyFormat};
use prismview::io::{Location, MeshPart, NamedMesh};
use prismview::solid::SolidKind;
use prismview::solid::{PatternSolid, Surface, TriangleMesh};

fn pattern_mesh() -> TriangleMesh {
    let text = "name = \"p\"\ncoordinates = \"prism\"\nrings = [\n  [[0.5, 0.3, 0.2]],\n  \
        [[0.6, 0.3, 0.3], [0.5, 0.4, 0.3], [0.4, 0.3, 0.3], [0.5, 0.2, 0.3]],\n  \
        [[0.65, 0.3, 0.5], [0.5, 0.45, 0.5], [0.35, 0.3, 0.5], [0.5, 0.15, 0.5]],\n  \
        [[0.6, 0.3, 0.7], [0.5, 0.4, 0.7], [0.4, 0.3, 0.7], [0.5, 0.2, 0.7]],\n  \
        [[0.5, 0.3, 0.8]],\n]\n";
    let (solid, _, _) = PatternSolid::from_toml_str("p.toml", text).unwrap();
    solid.tessellate(2e-3).mesh
}

fn tetra() -> TriangleMesh {
    TriangleMesh {
        positions: vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z],
        normals: vec![],
        triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    }
}

fn parts<'a>(a: &'a TriangleMesh, b: &'a TriangleMesh) -> Vec<MeshPart<'a>> {
    vec![
        MeshPart {
            name: "Norilsk trend",
            kind: SolidKind::Pattern,
            mesh: a,
        },
        MeshPart {
            name: "probe\nsolid",
            kind: SolidKind::Mesh,
            mesh: b,
        },
    ]
}

fn same(read: &[NamedMesh], a: &TriangleMesh, b: &TriangleMesh, normals: bool) {
    assert_eq!(read.len(), 2);
    assert_eq!(
        (read[0].0.as_str(), read[0].1),
        ("Norilsk trend", SolidKind::Pattern)
    );
    assert_eq!(
        (read[1].0.as_str(), read[1].1),
        ("probe solid", SolidKind::Mesh)
    );
    assert_eq!(read[0].2.positions, a.positions);
    assert_eq!(read[0].2.triangles, a.triangles);
    if normals {
        assert_eq!(read[0].2.normals, a.normals);
    }
    assert_eq!(read[1].2.positions, b.positions);
    assert_eq!(read[1].2.triangles, b.triangles);
    for r in read {
        assert_eq!(r.2.check().unwrap().euler_characteristic, 2);
    }
}

#[test]
fn ply_round_trips_in_every_encoding() {
    let (a, b) = (pattern_mesh(), tetra());
    for format in [
        PlyFormat::Ascii,
        PlyFormat::BinaryLittleEndian,
        PlyFormat::BinaryBigEndian,
    ] {
        let mut buf = Vec::new();
        write_ply_as(&mut buf, &parts(&a, &b), format).unwrap();
        let read = read_ply_bytes("scene.ply", &buf).unwrap();
        same(&read, &a, &b, false);
    }
    // With normals everywhere they are written and read too.
    let mut b = tetra();
    b.normals = b
        .positions
        .iter()
        .map(|p| (*p - 0.25).normalize())
        .collect();
    let mut buf = Vec::new();
    write_ply(&mut buf, &parts(&a, &b)).unwrap();
    let header = String::from_utf8_lossy(&buf[..400]);
    assert!(header.contains("format binary_little_endian 1.0"));
    assert!(header.contains("comment solid 0 pattern Norilsk trend\n"));
    assert!(header.contains("property int solid\n"));
    same(&read_ply_bytes("scene.ply", &buf).unwrap(), &a, &b, true);
}

#[test]
fn foreign_ascii_ply_with_extras() {
    let text = "ply\r\nformat ascii 1.0\r\ncomment made elsewhere\r\nobj_info x\r\n\
        element vertex 4\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\n\
        property uchar red\r\nelement face 4\r\nproperty list ushort uint vertex_index\r\n\
        property float quality\r\nelement edge 1\r\nproperty int vertex1\r\nproperty int vertex2\r\n\
        end_header\r\n0 0 0 255\r\n1 0 0 0\r\n0 1 0 0\r\n0 0 1 0\r\n\
        3 0 2 1 0.5\r\n3 0 1 3 0.5\r\n3 0 3 2 0.5\r\n3 1 2 3 0.5\r\n0 1\r\n";
    let read = read_ply_bytes("foreign.ply", text.as_bytes()).unwrap();
    assert_eq!(read.len(), 1);
    assert_eq!(
        (read[0].0.as_str(), read[0].1),
        ("solid 0", SolidKind::Mesh)
    );
    assert_eq!(read[0].2, tetra());
}

#[test]
fn big_endian_float_ply_with_solids_renumbers_vertices() {
    // Two tetrahedra sharing one vertex array; the second solid's vertices come first.
    let mut body = Vec::new();
    let verts: Vec<DVec3> = tetra()
        .positions
        .iter()
        .map(|p| *p + 2.0)
        .chain(tetra().positions)
        .collect();
    for v in &verts {
        for x in v.to_array() {
            body.extend_from_slice(&(x as f32).to_be_bytes());
        }
    }
    for (k, base) in [(0i16, 4u32), (1, 0)] {
        for t in tetra().triangles {
            body.extend_from_slice(&3u32.to_be_bytes());
            for i in t {
                body.extend_from_slice(&((i + base) as i32).to_be_bytes());
            }
            body.extend_from_slice(&k.to_be_bytes());
        }
    }
    let header = "ply\nformat binary_big_endian 1.0\ncomment solid 1 samples far one\n\
        element vertex 8\nproperty float32 x\nproperty float32 y\nproperty float32 z\n\
        element face 8\nproperty list uint int vertex_indices\nproperty short solid\nend_header\n";
    let bytes = [header.as_bytes(), &body].concat();
    let read = read_ply_bytes("be.ply", &bytes).unwrap();
    assert_eq!(read.len(), 2);
    assert_eq!(read[0].2, tetra());
    assert_eq!(
        (read[1].0.as_str(), read[1].1),
        ("far one", SolidKind::Samples)
    );
    assert_eq!(
        read[1].2.positions,
        tetra()
            .positions
            .iter()
            .map(|p| *p + 2.0)
            .collect::<Vec<_>>()
    );
    assert_eq!(read[1].2.triangles, tetra().triangles);
    // Truncated: the error gives the byte offset.
    let err = read_ply_bytes("be.ply", &bytes[..bytes.len() - 3]).unwrap_err();
    assert!(matches!(err.location, Location::Byte(_)), "{err}");
    assert!(err.to_string().starts_with("be.ply: at byte "), "{err}");
}

#[test]
fn ply_errors_name_the_place() {
    let header = |faces: &str| {
        format!(
            "ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\nproperty double y\n\
             property double z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\
             0 0 0\n1 0 0\n0 1 0\n0 0 1\n{faces}\n"
        )
    };
    let e = read_ply_bytes("q.ply", header("4 0 1 2 3").as_bytes()).unwrap_err();
    assert_eq!(e.location, Location::LineColumn(14, 1), "{e}");
    assert!(e.message.contains("face 0 has 4 vertices"), "{e}");
    let e = read_ply_bytes("q.ply", header("3 0 1 7").as_bytes()).unwrap_err();
    assert!(e.message.contains("outside 0..4"), "{e}");
    let e = read_ply_bytes("q.ply", header("3 0 1 x").as_bytes()).unwrap_err();
    assert_eq!(e.to_string(), "q.ply:14:7: face 0: \"x\" is not a number");
    let e = read_ply_bytes("q.ply", header("3 0 1").as_bytes()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "q.ply:14:6: face 0: the line ends before item 3 of its vertex_indices list of 3"
    );
    let bad = header("3 0 1 2").replace("property double y", "property quad y");
    let e = read_ply_bytes("q.ply", bad.as_bytes()).unwrap_err();
    assert_eq!(e.to_string(), "q.ply:5: unknown type \"quad\"");
    let e = read_ply_bytes("q.ply", b"solid x\nfacet\n").unwrap_err();
    assert_eq!(e.location, Location::Line(1));
    let e = read_ply_bytes("q.ply", b"ply\nformat ascii 1.0\n").unwrap_err();
    assert!(e.message.contains("end_header"), "{e}");
    let e = read_ply_bytes("q.ply", &[0xff; 64]).unwrap_err();
    assert!(matches!(e.location, Location::Line(_)), "{e}");
}

#[test]
fn files_without_vertices_or_faces_are_errors() {
    let vertices = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
    let faces = |n: usize| format!("element face {n}\nproperty list uchar int vertex_indices\n");
    let ply = |elements: &str, body: &str| {
        format!("ply\nformat ascii 1.0\n{elements}end_header\n{body}").into_bytes()
    };
    let cases = [
        (ply("", ""), "no vertex element"),
        (ply(vertices, "0 0 0\n1 0 0\n0 1 0\n"), "no face element"),
        (ply(&faces(1), "3 0 1 2\n"), "no vertex element"),
        (
            ply(&format!("{vertices}{}", faces(0)), "0 0 0\n1 0 0\n0 1 0\n"),
            "no faces",
        ),
    ];
    for (bytes, want) in cases {
        let e = read_ply_bytes("e.ply", &bytes).unwrap_err();
        assert!(e.to_string().starts_with("e.ply: "), "{e}");
        assert!(e.message.contains(want), "{e}");
    }
    let e = read_obj_str("e.obj", "v 0 0 0\nv 1 0 0\n").unwrap_err();
    assert_eq!(
        e.to_string(),
        "e.obj: the file has no faces: a mesh needs at least one triangle"
    );
}

#[test]
fn ascii_ply_errors_point_at_the_line_at_fault() {
    // Faces with a `solid` property; the second face line lacks it, the third has one too
    // many values. Read as a stream of values, the first shifted every value after it and
    // was blamed on the next line.
    let ply = |faces: &str| {
        format!(
            "ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\nproperty double y\n\
             property double z\nelement face 4\nproperty list uchar int vertex_indices\n\
             property int solid\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n{faces}"
        )
    };
    let good = "3 0 2 1 0\n3 0 1 3 0\n\n3 0 3 2 0\n3 1 2 3 0\n";
    assert_eq!(
        read_ply_bytes("ok.ply", ply(good).as_bytes())
            .unwrap()
            .len(),
        1
    );
    let cases = [
        (
            good.replace("3 0 1 3 0", "3 0 1 3"),
            "few.ply:16:8: face 1: the line ends before its solid value",
        ),
        (
            good.replace("3 0 1 3 0", "3 0 1 3 0 7"),
            "few.ply:16:11: face 1: \"7\" after the last property: the line has more values \
             than the header declares",
        ),
        (
            good.replace("3 1 2 3 0\n", ""),
            "few.ply:19:1: the file ends after 3 of the 4 face items the header declares",
        ),
    ];
    for (faces, want) in cases {
        let e = read_ply_bytes("few.ply", ply(&faces).as_bytes()).unwrap_err();
        assert_eq!(e.to_string(), want);
    }
}

#[test]
fn obj_round_trips() {
    let (a, mut b) = (pattern_mesh(), tetra());
    let mut buf = Vec::new();
    write_obj(&mut buf, &parts(&a, &b)).unwrap();
    let text = String::from_utf8(buf).unwrap();
    assert!(text.contains("o Norilsk trend\n"));
    same(&read_obj_str("scene.obj", &text).unwrap(), &a, &b, false);
    b.normals = b
        .positions
        .iter()
        .map(|p| (*p - 0.25).normalize())
        .collect();
    let mut buf = Vec::new();
    write_obj(&mut buf, &parts(&a, &b)).unwrap();
    let read = read_obj_str("scene.obj", &String::from_utf8(buf).unwrap()).unwrap();
    same(&read, &a, &b, true);
}

#[test]
fn foreign_obj_forms() {
    // A cube as quads with every index form, negative indices and two groups.
    let text = "mtllib x.mtl\n# a cube\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n\
        vt 0 0\nvn 0 0 1\ng cube\nusemtl m\ns off\n\
        f 1 3 4 2\nf 5/1 6/1 8/1 7/1\nf 1//1 2//1 6//1 5//1\nf -6/1/1 -2/1/1 -1/1/1 -5/1/1\n\
        f 1 5 7 3\nf 2 4 8 6\n\
        g second\nv 5 5 5\nv 6 5 5\nv 5 6 5\nv 5 5 6\nf -4 -2 -3\nf -4 -3 -1\nf -4 -1 -2\nf -3 -2 -1\n";
    let read = read_obj_str("f.obj", text).unwrap();
    assert_eq!(read.len(), 2);
    assert_eq!((read[0].0.as_str(), read[0].1), ("cube", SolidKind::Mesh));
    let r = read[0].2.check().unwrap();
    assert_eq!((r.triangles, r.euler_characteristic), (12, 2));
    assert!((r.volume - 1.0).abs() < 1e-15);
    assert!(
        read[0].2.normals.is_empty(),
        "not every corner names a normal"
    );
    assert_eq!(read[1].0, "second");
    assert_eq!(read[1].2.positions.len(), 4);
    assert!((read[1].2.check().unwrap().volume - 1.0 / 6.0).abs() < 1e-15);
}

#[test]
fn obj_errors_name_the_line() {
    let e = read_obj_str("e.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap_err();
    assert_eq!(e.location, Location::Line(3));
    assert!(e.to_string().starts_with("e.obj:3: "), "{e}");
    let e = read_obj_str("e.obj", "v 0 0\n").unwrap_err();
    assert_eq!(e.location, Location::Line(1));
    let e = read_obj_str("e.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n").unwrap_err();
    assert_eq!(e.location, Location::Line(4));
    let e = read_obj_str("e.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n").unwrap_err();
    assert!(e.message.contains("index 0"), "{e}");
    let e = read_obj_str("e.obj", "v nan 0 0\n").unwrap_err();
    assert!(e.message.contains("finite"), "{e}");
}

#[test]
fn huge_counts_without_data_end_quickly() {
    let text = "ply\nformat binary_little_endian 1.0\nelement nothing 999999999999\n\
        element vertex 99999999999\nproperty float x\nproperty float y\nproperty float z\n\
        element face 1\nproperty list uchar int vertex_indices\nend_header\n\
        \x00\x00\x00\x00";
    let e = read_ply_bytes("huge.ply", text.as_bytes()).unwrap_err();
    assert!(e.message.contains("ends"), "{e}");
}
