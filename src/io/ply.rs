//! The PLY scene of DESIGN.md §11: vertices `x y z` (double when written; float or double
//! read), optional `nx ny nz`, triangles `vertex_indices` counter-clockwise seen from outside,
//! an integer face property `solid`, and one `comment solid K KIND NAME` line per solid.
//!
//! The reader takes ASCII and binary (little and big endian) files, any scalar type for any
//! property, any list count type, and skips properties and elements it does not use. Faces
//! must be triangles; an ASCII body has one element item per line. Errors name the file and the
//! header line, the ASCII line and column, or the byte offset.

use std::io::Write;
use std::path::Path;

use glam::DVec3;

use super::{one_line, parse_kind, split_solids, Location, MeshFileError, MeshPart, NamedMesh};
use crate::solid::SolidKind;

/// How the body of a PLY file is encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlyFormat {
    Ascii,
    BinaryLittleEndian,
    BinaryBigEndian,
}

impl PlyFormat {
    fn name(self) -> &'static str {
        match self {
            PlyFormat::Ascii => "ascii",
            PlyFormat::BinaryLittleEndian => "binary_little_endian",
            PlyFormat::BinaryBigEndian => "binary_big_endian",
        }
    }
}

/// Writes the parts as one binary little-endian PLY scene (solid k = `parts[k]`).
pub fn write_ply(w: &mut impl Write, parts: &[MeshPart<'_>]) -> std::io::Result<()> {
    write_ply_as(w, parts, PlyFormat::BinaryLittleEndian)
}

/// Writes the parts as a PLY scene in the given encoding. Normals are written when every part
/// has them.
pub fn write_ply_as(
    w: &mut impl Write,
    parts: &[MeshPart<'_>],
    format: PlyFormat,
) -> std::io::Result<()> {
    let normals = !parts.is_empty()
        && parts
            .iter()
            .all(|p| p.mesh.normals.len() == p.mesh.positions.len());
    let vertices: usize = parts.iter().map(|p| p.mesh.positions.len()).sum();
    let faces: usize = parts.iter().map(|p| p.mesh.triangles.len()).sum();
    let mut h = format!(
        "ply\nformat {} 1.0\ncomment written by prismview\n",
        format.name()
    );
    for (k, p) in parts.iter().enumerate() {
        h += &format!(
            "comment solid {k} {} {}\n",
            p.kind.as_str(),
            one_line(p.name)
        );
    }
    h += &format!(
        "element vertex {vertices}\nproperty double x\nproperty double y\nproperty double z\n"
    );
    if normals {
        h += "property double nx\nproperty double ny\nproperty double nz\n";
    }
    h += &format!("element face {faces}\nproperty list uchar int vertex_indices\nproperty int solid\nend_header\n");
    w.write_all(h.as_bytes())?;
    let mut out = Record {
        w: std::io::BufWriter::new(w),
        format,
        first: true,
    };
    for p in parts {
        for (i, v) in p.mesh.positions.iter().enumerate() {
            for x in v.to_array() {
                out.f64(x)?;
            }
            if normals {
                for x in p.mesh.normals[i].to_array() {
                    out.f64(x)?;
                }
            }
            out.end()?;
        }
    }
    let mut base = 0usize;
    for (k, p) in parts.iter().enumerate() {
        for t in &p.mesh.triangles {
            out.u8(3)?;
            for i in t {
                out.i32((*i as usize + base) as i32)?;
            }
            out.i32(k as i32)?;
            out.end()?;
        }
        base += p.mesh.positions.len();
    }
    out.w.flush()
}

/// Writes the values of one record (a vertex or a face) in the file's encoding.
struct Record<W: Write> {
    w: std::io::BufWriter<W>,
    format: PlyFormat,
    /// No value written yet on this ASCII line.
    first: bool,
}

impl<W: Write> Record<W> {
    fn text(&mut self, s: std::fmt::Arguments<'_>) -> std::io::Result<()> {
        if !self.first {
            self.w.write_all(b" ")?;
        }
        self.first = false;
        self.w.write_fmt(s)
    }

    fn f64(&mut self, x: f64) -> std::io::Result<()> {
        match self.format {
            PlyFormat::Ascii => self.text(format_args!("{x}")),
            PlyFormat::BinaryLittleEndian => self.w.write_all(&x.to_le_bytes()),
            PlyFormat::BinaryBigEndian => self.w.write_all(&x.to_be_bytes()),
        }
    }

    fn i32(&mut self, x: i32) -> std::io::Result<()> {
        match self.format {
            PlyFormat::Ascii => self.text(format_args!("{x}")),
            PlyFormat::BinaryLittleEndian => self.w.write_all(&x.to_le_bytes()),
            PlyFormat::BinaryBigEndian => self.w.write_all(&x.to_be_bytes()),
        }
    }

    fn u8(&mut self, x: u8) -> std::io::Result<()> {
        match self.format {
            PlyFormat::Ascii => self.text(format_args!("{x}")),
            _ => self.w.write_all(&[x]),
        }
    }

    fn end(&mut self) -> std::io::Result<()> {
        self.first = true;
        match self.format {
            PlyFormat::Ascii => self.w.write_all(b"\n"),
            _ => Ok(()),
        }
    }
}

/// Reads a PLY scene file.
pub fn read_ply(path: &Path) -> Result<Vec<NamedMesh>, MeshFileError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path)
        .map_err(|e| MeshFileError::new(&file, Location::Nowhere, format!("cannot read: {e}")))?;
    read_ply_bytes(&file, &bytes)
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(s: &str) -> Option<Scalar> {
        Some(match s {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }
}

#[derive(Debug)]
struct Property {
    name: String,
    /// `Some(count type)` for a list.
    list: Option<Scalar>,
    ty: Scalar,
}

#[derive(Debug)]
struct Element {
    name: String,
    count: u64,
    props: Vec<Property>,
}

/// Values of the body, ASCII or binary, with the place of the last one read.
///
/// An ASCII body has one element item per line (blank lines between items are skipped), so a
/// line with too few or too many values is an error at that line, not a shift of every value
/// after it.
struct Body<'a> {
    format: PlyFormat,
    data: &'a [u8],
    pos: usize,
    /// For ASCII: the line of the current item (1-based, in the whole file).
    line: usize,
    /// For ASCII: the offsets in `data` where the current item's line starts and ends (at its
    /// `\n`, or the end of the data).
    line_start: usize,
    line_end: usize,
    /// For ASCII: the offset that errors point at (the value being read, or where one is
    /// missing).
    at: usize,
    body_offset: usize,
}

impl Body<'_> {
    fn new(format: PlyFormat, data: &[u8], body_offset: usize, first_line: usize) -> Body<'_> {
        Body {
            format,
            data,
            pos: 0,
            line: first_line,
            line_start: 0,
            line_end: 0,
            at: 0,
            body_offset,
        }
    }

    fn location(&self) -> Location {
        match self.format {
            PlyFormat::Ascii => Location::LineColumn(self.line, self.at - self.line_start + 1),
            _ => Location::Byte((self.body_offset + self.pos) as u64),
        }
    }

    /// Starts the next item (for ASCII, the next non-blank line); false when the data ends
    /// first.
    fn begin_item(&mut self) -> bool {
        if self.format != PlyFormat::Ascii {
            return true;
        }
        while let Some(&c) = self.data.get(self.pos) {
            if !c.is_ascii_whitespace() {
                break;
            }
            if c == b'\n' {
                self.line += 1;
            }
            self.pos += 1;
        }
        self.line_start = self.data[..self.pos]
            .iter()
            .rposition(|&c| c == b'\n')
            .map_or(0, |i| i + 1);
        self.line_end = self.data[self.pos..]
            .iter()
            .position(|&c| c == b'\n')
            .map_or(self.data.len(), |i| self.pos + i);
        self.at = self.pos;
        self.pos < self.data.len()
    }

    /// Ends the current item: for ASCII, nothing but spaces may follow on its line.
    fn end_item(&mut self) -> Result<(), String> {
        if self.format != PlyFormat::Ascii {
            return Ok(());
        }
        match self.token() {
            None => Ok(()),
            Some(tok) => Err(format!(
                "{:?} after the last property: the line has more values than the header declares",
                String::from_utf8_lossy(tok)
            )),
        }
    }

    /// The next token on the current ASCII line, if any; `at` points at it (or at the line's
    /// end).
    fn token(&mut self) -> Option<&[u8]> {
        let line = &self.data[..self.line_end];
        while line.get(self.pos).is_some_and(u8::is_ascii_whitespace) {
            self.pos += 1;
        }
        self.at = self.pos;
        while line.get(self.pos).is_some_and(|c| !c.is_ascii_whitespace()) {
            self.pos += 1;
        }
        (self.at < self.pos).then(|| &self.data[self.at..self.pos])
    }

    /// One value of type `ty`; `what` names it when it is missing.
    fn value(&mut self, ty: Scalar, what: &dyn Fn() -> String) -> Result<f64, String> {
        if self.format == PlyFormat::Ascii {
            return self.ascii_value(ty, what);
        }
        let n = ty.size();
        let Some(b) = self.data.get(self.pos..self.pos + n) else {
            return Err("the file ends inside the data".to_string());
        };
        self.pos += n;
        let mut a = [0u8; 8];
        a[..n].copy_from_slice(b);
        if self.format == PlyFormat::BinaryBigEndian {
            a[..n].reverse();
        }
        Ok(match ty {
            Scalar::I8 => a[0] as i8 as f64,
            Scalar::U8 => a[0] as f64,
            Scalar::I16 => i16::from_le_bytes([a[0], a[1]]) as f64,
            Scalar::U16 => u16::from_le_bytes([a[0], a[1]]) as f64,
            Scalar::I32 => i32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            Scalar::U32 => u32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            Scalar::F32 => f32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            Scalar::F64 => f64::from_le_bytes(a),
        })
    }

    fn ascii_value(&mut self, ty: Scalar, what: &dyn Fn() -> String) -> Result<f64, String> {
        let Some(tok) = self.token() else {
            return Err(format!("the line ends before {}", what()));
        };
        let tok = String::from_utf8_lossy(tok);
        let v: f64 = tok
            .parse()
            .map_err(|_| format!("{tok:?} is not a number"))?;
        let integer = !matches!(ty, Scalar::F32 | Scalar::F64);
        if integer && v.fract() != 0.0 {
            return Err(format!("{tok:?} is not an integer"));
        }
        Ok(v)
    }

    /// One property of one element: a scalar, or a list's items.
    fn property(&mut self, p: &Property, out: &mut Vec<f64>) -> Result<(), String> {
        out.clear();
        match p.list {
            None => out.push(self.value(p.ty, &|| format!("its {} value", p.name))?),
            Some(ct) => {
                let n = self.value(ct, &|| format!("the length of its {} list", p.name))?;
                if !(0.0..=1e6).contains(&n) {
                    return Err(format!("list of {n} items in property {}", p.name));
                }
                for k in 0..n as usize {
                    let item = || format!("item {} of its {} list of {n}", k + 1, p.name);
                    out.push(self.value(p.ty, &item)?);
                }
            }
        }
        Ok(())
    }
}

/// Parses the header: format, elements, `solid` comments, and the byte offset of the body.
#[allow(clippy::type_complexity)]
fn header(
    file: &str,
    bytes: &[u8],
) -> Result<
    (
        PlyFormat,
        Vec<Element>,
        Vec<(usize, SolidKind, String)>,
        usize,
        usize,
    ),
    MeshFileError,
> {
    let err = |line: usize, m: String| MeshFileError::new(file, Location::Line(line), m);
    let mut pos = 0;
    let mut line_no = 0;
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut names = Vec::new();
    loop {
        line_no += 1;
        let Some(end) = bytes[pos..].iter().position(|&b| b == b'\n') else {
            return Err(err(line_no, "the header has no end_header line".into()));
        };
        let raw = &bytes[pos..pos + end];
        pos += end + 1;
        let line = std::str::from_utf8(raw)
            .map_err(|_| err(line_no, "the header is not text".into()))?
            .trim_end_matches('\r');
        let words: Vec<&str> = line.split_whitespace().collect();
        if line_no == 1 {
            if line.trim() != "ply" {
                return Err(err(
                    1,
                    "not a PLY file: the first line is not \"ply\"".into(),
                ));
            }
            continue;
        }
        match words.as_slice() {
            ["format", f, _version] => {
                format = Some(match *f {
                    "ascii" => PlyFormat::Ascii,
                    "binary_little_endian" => PlyFormat::BinaryLittleEndian,
                    "binary_big_endian" => PlyFormat::BinaryBigEndian,
                    other => return Err(err(line_no, format!("unknown format {other:?}"))),
                })
            }
            ["comment", "solid", k, kind, ..] => {
                if let (Ok(k), Some(kind)) = (k.parse::<usize>(), parse_kind(kind)) {
                    let name = words[4..].join(" ");
                    names.push((k, kind, one_line(&name)));
                }
            }
            ["comment", ..] | ["obj_info", ..] => {}
            ["element", name, count] => {
                let count = count.parse().map_err(|_| {
                    err(line_no, format!("element count {count:?} is not a number"))
                })?;
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    props: Vec::new(),
                });
            }
            ["property", rest @ ..] => {
                let Some(el) = elements.last_mut() else {
                    return Err(err(line_no, "a property before any element".into()));
                };
                let ty = |s: &str| {
                    Scalar::parse(s).ok_or_else(|| err(line_no, format!("unknown type {s:?}")))
                };
                let prop = match rest {
                    ["list", ct, it, name] => Property {
                        name: name.to_string(),
                        list: Some(ty(ct)?),
                        ty: ty(it)?,
                    },
                    [t, name] => Property {
                        name: name.to_string(),
                        list: None,
                        ty: ty(t)?,
                    },
                    _ => return Err(err(line_no, format!("malformed property line {line:?}"))),
                };
                el.props.push(prop);
            }
            ["end_header"] => break,
            [] => {}
            _ => return Err(err(line_no, format!("unexpected header line {line:?}"))),
        }
    }
    let format = format.ok_or_else(|| err(line_no, "the header has no format line".into()))?;
    Ok((format, elements, names, pos, line_no))
}

/// Reads a PLY scene from memory; `file` names it in messages.
pub fn read_ply_bytes(file: &str, bytes: &[u8]) -> Result<Vec<NamedMesh>, MeshFileError> {
    let (format, elements, names, start, header_lines) = header(file, bytes)?;
    for needed in ["vertex", "face"] {
        if !elements.iter().any(|e| e.name == needed) {
            return Err(MeshFileError::new(
                file,
                Location::Nowhere,
                format!(
                    "the header declares no {needed} element: a PLY scene needs vertices and faces"
                ),
            ));
        }
    }
    let mut body = Body::new(format, &bytes[start..], start, header_lines + 1);
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut triangles = Vec::new();
    let mut vals = Vec::new();
    let fail = |body: &Body<'_>, m: String| MeshFileError::new(file, body.location(), m);
    for el in &elements {
        let find = |n: &str| {
            el.props
                .iter()
                .position(|p| p.name == n && p.list.is_none())
        };
        let is_vertex = el.name == "vertex";
        let is_face = el.name == "face";
        let xyz = [find("x"), find("y"), find("z")];
        let nxyz = [find("nx"), find("ny"), find("nz")];
        if is_vertex && xyz.iter().any(Option::is_none) {
            return Err(MeshFileError::new(
                file,
                Location::Nowhere,
                "the vertex element lacks x, y or z",
            ));
        }
        let has_normals = nxyz.iter().all(Option::is_some);
        let indices = el.props.iter().position(|p| {
            p.list.is_some() && (p.name == "vertex_indices" || p.name == "vertex_index")
        });
        let solid = find("solid");
        if is_face && indices.is_none() {
            return Err(MeshFileError::new(
                file,
                Location::Nowhere,
                "the face element has no vertex_indices list",
            ));
        }
        let mut row = vec![0.0; el.props.len()];
        // An element without properties takes no room, whatever its count says.
        let count = if el.props.is_empty() { 0 } else { el.count };
        for item in 0..count {
            if !body.begin_item() {
                return Err(fail(
                    &body,
                    format!(
                        "the file ends after {item} of the {} {} items the header declares",
                        el.count, el.name
                    ),
                ));
            }
            let at = body.location();
            let mut face = None;
            for (k, p) in el.props.iter().enumerate() {
                body.property(p, &mut vals)
                    .map_err(|m| fail(&body, format!("{} {item}: {m}", el.name)))?;
                if is_face && Some(k) == indices {
                    face = Some(vals.clone());
                } else {
                    row[k] = vals.first().copied().unwrap_or(0.0);
                }
            }
            body.end_item()
                .map_err(|m| fail(&body, format!("{} {item}: {m}", el.name)))?;
            if is_vertex {
                let p = DVec3::from_array(xyz.map(|i| row[i.expect("checked")]));
                if !p.is_finite() {
                    return Err(MeshFileError::new(
                        file,
                        at,
                        format!("vertex {item} is not finite"),
                    ));
                }
                positions.push(p);
                if has_normals {
                    normals.push(DVec3::from_array(nxyz.map(|i| row[i.expect("checked")])));
                }
            } else if is_face {
                let f = face.expect("face has indices");
                if f.len() != 3 {
                    return Err(MeshFileError::new(
                        file,
                        at,
                        format!(
                            "face {item} has {} vertices; only triangles are read",
                            f.len()
                        ),
                    ));
                }
                let s = solid.map_or(0.0, |k| row[k]);
                if !(0.0..=1e6).contains(&s) || s.fract() != 0.0 {
                    return Err(MeshFileError::new(
                        file,
                        at,
                        format!("face {item} has solid {s}"),
                    ));
                }
                triangles.push(([f[0], f[1], f[2]], s as usize, item, at));
            }
        }
    }
    let n = positions.len();
    let tris: Vec<([u32; 3], usize)> = triangles
        .into_iter()
        .map(|(f, s, item, at)| {
            if f.iter().any(|&i| !(i >= 0.0 && (i as usize) < n)) {
                return Err(MeshFileError::new(
                    file,
                    at,
                    format!("face {item} refers to a vertex outside 0..{n}"),
                ));
            }
            Ok((f.map(|i| i as u32), s))
        })
        .collect::<Result<_, _>>()?;
    split_solids(file, &positions, &normals, &tris, &names)
}
