//! The end-to-end section (issue 22): from analyses to a finished picture, as a user waits for
//! it. prismview's whole `render` command (process start to PNG written, README's Norilsk
//! example: the fitted trend and the new analyses) beside the Python way on the same two sets
//! and camera (`kde_pyvista.py` of ../shared/peers: scipy's KDE on a 64³ grid, VTK's marching
//! cubes and depth peeling, its own in-process `total_s`, imports excluded).
//!
//! The inputs are made as README makes them, in a work folder: the data file split by a column
//! into the historical rows and the others, `prismview fit-pattern` of the historical ones,
//! `prismview recalc` of both (the peer reads prism x y z) and the camera as JSON. None of
//! that is timed.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Instant;

use anyhow::{bail, Context};

use super::peers::{number, run_script};
use crate::composition::csv::writer::push_record;
use crate::scene::Camera;

/// prismview's `render` is timed best of this many runs.
pub const OWN_RUNS: usize = 3;
/// The Python pipeline, best of this many.
pub const PEER_RUNS: usize = 2;
/// The peer's script in the peers' folder.
pub const PEER_SCRIPT: &str = "kde_pyvista.py";

/// How a data file splits into the pattern's rows and the samples' rows: rows whose
/// `column` is `pattern_value` make the pattern, the others the samples.
#[derive(Debug, Clone, Copy)]
pub struct Split<'a> {
    pub column: &'a str,
    pub pattern_value: &'a str,
}

/// What to run: the prismview binary, the data file and its split, the camera, the peers.
pub struct EndToEndPlan<'a> {
    pub exe: &'a Path,
    pub data: &'a Path,
    pub split: Split<'a>,
    pub camera: &'a Camera,
    pub python: &'a Path,
    pub peers: &'a Path,
    /// Inputs and outputs of both sides.
    pub work: &'a Path,
}

/// One scene's figures (JSON key `end_to_end`).
#[derive(Debug, Clone, serde::Serialize)]
pub struct EndToEnd {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    /// The whole `render` command, best of [`OWN_RUNS`] (seconds).
    pub prismview_s: f64,
    /// The Python pipeline's `total_s`, best of [`PEER_RUNS`] (seconds).
    pub peer_s: f64,
    /// `peer_s / prismview_s`.
    pub ratio: f64,
    /// The default level's thickness error against the reference engine (the bench's row of
    /// the same scene), relative to the prism height: 99th percentile and largest, outside
    /// silhouettes.
    pub p99_rel: f64,
    pub max_rel: f64,
    /// The command timed, as a user would type it in the work folder.
    pub command: String,
    /// The work folder.
    pub work: String,
}

/// Makes the inputs and times both sides; `errors` are the default level's (p99, max).
pub fn measure(
    scene: &str,
    plan: &EndToEndPlan<'_>,
    errors: (f64, f64),
) -> anyhow::Result<EndToEnd> {
    let work = plan.work;
    std::fs::create_dir_all(work).with_context(|| format!("{}: cannot create", work.display()))?;
    let (pattern_csv, samples_csv) = (work.join("historical.csv"), work.join("new.csv"));
    split_file(plan.data, plan.split, &pattern_csv, &samples_csv)?;
    run_quiet(
        plan.exe,
        work,
        &["fit-pattern", "historical.csv", "--out", "trend.toml"],
    )?;
    for (csv, xyz) in [
        ("historical.csv", "historical_xyz.csv"),
        ("new.csv", "new_xyz.csv"),
    ] {
        run_quiet(plan.exe, work, &["recalc", csv, "--out", xyz])?;
    }
    let camera = work.join("camera.json");
    std::fs::write(&camera, plan.camera.to_json())
        .with_context(|| format!("{}: cannot write", camera.display()))?;

    let args = [
        "render",
        "--pattern",
        "trend.toml",
        "--samples",
        "new.csv",
        "--camera",
        "camera.json",
        "--out",
        "prismview.png",
    ];
    let mut prismview_s = f64::INFINITY;
    for _ in 0..OWN_RUNS {
        let t0 = Instant::now();
        run_quiet(plan.exe, work, &args)?;
        prismview_s = prismview_s.min(t0.elapsed().as_secs_f64());
    }
    let script = plan.peers.join(PEER_SCRIPT);
    let mut peer_s = f64::INFINITY;
    for _ in 0..PEER_RUNS {
        let json = run_script(
            plan.python,
            &script,
            [
                "--sets".into(),
                work.join("historical_xyz.csv").into(),
                work.join("new_xyz.csv").into(),
                "--camera".into(),
                camera.clone().into(),
                "--out".into(),
                work.join("peer.png").into(),
            ],
        )?;
        peer_s = peer_s.min(number(&json, "total_s")?);
    }
    Ok(EndToEnd {
        scene: scene.to_string(),
        width: plan.camera.width,
        height: plan.camera.height,
        prismview_s,
        peer_s,
        ratio: peer_s / prismview_s,
        p99_rel: errors.0,
        max_rel: errors.1,
        command: format!("prismview {}", args.join(" ")),
        work: work.display().to_string(),
    })
}

/// Runs `exe args…` in `dir` with its output dropped; fails with its last lines of stderr.
fn run_quiet(exe: &Path, dir: &Path, args: &[&str]) -> anyhow::Result<()> {
    let out = Command::new(exe)
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output()
        .with_context(|| format!("{}: cannot run", exe.display()))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        let tail: Vec<&str> = err.lines().rev().take(3).collect();
        bail!(
            "prismview {} failed ({}): {}",
            args.join(" "),
            out.status,
            tail.into_iter().rev().collect::<Vec<_>>().join(" | ")
        );
    }
    Ok(())
}

/// Writes the header and the records of the CSV file `data` whose `split.column` is
/// `split.pattern_value` to `pattern`, the header and the others to `samples`.
pub fn split_file(
    data: &Path,
    split: Split<'_>,
    pattern: &Path,
    samples: &Path,
) -> anyhow::Result<()> {
    let bytes = std::fs::read(data).with_context(|| format!("{}: cannot read", data.display()))?;
    let records = records(&bytes);
    let Some((header, rows)) = records.split_first() else {
        bail!("{}: empty", data.display());
    };
    let column = header
        .iter()
        .position(|f| f == split.column)
        .with_context(|| format!("{}: no `{}` column", data.display(), split.column))?;
    let mut outs = [Vec::new(), Vec::new()];
    for out in &mut outs {
        push_record(out, header);
    }
    for r in rows {
        let is_pattern = r.get(column).is_some_and(|f| f == split.pattern_value);
        push_record(&mut outs[usize::from(!is_pattern)], r);
    }
    for (path, out) in [pattern, samples].into_iter().zip(outs) {
        std::fs::write(path, out).with_context(|| format!("{}: cannot write", path.display()))?;
    }
    Ok(())
}

/// The records of a CSV file (RFC 4180 quoting, by csv-core), each as its fields.
fn records(bytes: &[u8]) -> Vec<Vec<String>> {
    let mut reader = csv_core::Reader::new();
    // The output holds the whole file, and a record has at most a byte's worth of fields.
    let (mut out, mut ends) = (vec![0u8; bytes.len() + 1], vec![0usize; bytes.len() + 1]);
    let (mut at, mut list) = (0, Vec::new());
    // Output and field ends of the record so far (a record may take more than one call: the
    // last one ends when the empty rest of the input says the file ended); csv-core counts
    // the ends from the record's start.
    let (mut written, mut fields) = (0, 0);
    loop {
        let (result, nin, nout, nend) =
            reader.read_record(&bytes[at..], &mut out[written..], &mut ends[fields..]);
        at += nin;
        written += nout;
        fields += nend;
        match result {
            csv_core::ReadRecordResult::Record => {
                let mut from = 0;
                let record = ends[..fields]
                    .iter()
                    .map(|&end| {
                        let f = String::from_utf8_lossy(&out[from..end]).into_owned();
                        from = end;
                        f
                    })
                    .collect();
                list.push(record);
                (written, fields) = (0, 0);
            }
            csv_core::ReadRecordResult::End => return list,
            // Input used up: the next call, with none left, ends the file.
            csv_core::ReadRecordResult::InputEmpty => {}
            // Neither can fill up: each holds more than the whole file.
            csv_core::ReadRecordResult::OutputFull | csv_core::ReadRecordResult::OutputEndsFull => {
                return list
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_split_keeps_the_header_and_quoted_fields_and_sends_each_row_one_way() {
        let dir = tempfile::tempdir().unwrap();
        let data = dir.path().join("d.csv");
        std::fs::write(
            &data,
            "Sample,Reference,Cr2O3\r\na,\"Old, 2000\",40\r\nb,New,\"3\"\"\"\r\nc,\"Old, 2000\",41",
        )
        .unwrap();
        let (p, s) = (dir.path().join("p.csv"), dir.path().join("s.csv"));
        let split = Split {
            column: "Reference",
            pattern_value: "Old, 2000",
        };
        split_file(&data, split, &p, &s).unwrap();
        let read = |f: &Path| records(&std::fs::read(f).unwrap());
        let header = vec!["Sample", "Reference", "Cr2O3"];
        assert_eq!(
            read(&p),
            vec![
                header.clone(),
                vec!["a", "Old, 2000", "40"],
                vec!["c", "Old, 2000", "41"]
            ]
        );
        assert_eq!(read(&s), vec![header, vec!["b", "New", "3\""]]);
        let missing = Split {
            column: "Source",
            ..split
        };
        let e = split_file(&data, missing, &p, &s).unwrap_err();
        assert!(format!("{e:#}").contains("no `Source` column"), "{e:#}");
    }
}
