//! Output files written whole or not at all.
//!
//! Every file a command writes goes first to a temporary file beside its path (the same
//! directory, so on the same file system) and is renamed over the path only once everything is
//! written: a full disk, a failed encoding or a later error leaves any earlier file at that path
//! as it was and no partial output. Creating the temporary files before the work starts also
//! turns an unwritable path into an error before a long render, not after it.
//!
//! A path that names something other than a regular file — `/dev/null`, `/dev/stdout` on a
//! pipe or a terminal, a named pipe — is written directly instead: renaming over it would
//! replace the device or the pipe with a plain file. Such a stream cannot be written whole or
//! not at all; it gets what was written up to an error. A symbolic link to a regular file stays
//! a link: the temporary goes beside the file it points to, and replaces that file.
//!
//! No temporary file outlives the run: an error or a panic drops it (and the drop removes it),
//! a failed rename removes it, and a SIGINT, SIGTERM or SIGHUP removes every live one before
//! the process ends by that signal ([`end_cleanly_on_signals`], which the command line
//! installs; the terminal view, which catches those signals itself, calls
//! [`remove_temporaries`] on its way out).

use std::ffi::OsString;
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, PoisonError};

use anyhow::Context;

/// The temporary files of every [`StagedFile`] not yet committed or dropped.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn live() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    LIVE.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Removes the temporary file of every output still being written (the outputs themselves,
/// and any earlier file at their paths, are untouched).
pub fn remove_temporaries() {
    for temporary in live().drain(..) {
        let _ = fs::remove_file(temporary);
    }
}

/// Makes SIGINT, SIGTERM and SIGHUP remove the live temporary files, then end the process
/// by that same signal (so a shell or a supervisor sees what stopped it). Call once, at the
/// start of a command that is not the terminal view.
pub fn end_cleanly_on_signals() -> io::Result<()> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP])?;
    std::thread::Builder::new()
        .name("prismview-outputs".into())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                remove_temporaries();
                let _ = signal_hook::low_level::emulate_default_handler(signal);
                std::process::exit(128 + signal);
            }
        })?;
    Ok(())
}

/// An output file being written: a temporary file beside `path` until [`StagedFile::commit`]
/// renames it over `path` (or over the file a link at `path` points to); written directly
/// when `path` is a device or a pipe (see the module's notes).
///
/// # Guarantees
/// Dropped without a commit (an error, a panic), the temporary file is removed and `path` is
/// untouched. `path`'s file type never changes: a device stays a device, a link a link.
#[derive(Debug)]
pub struct StagedFile {
    path: PathBuf,
    /// The temporary file and the file it replaces; `None` when writing to `path` directly.
    staging: Option<Staging>,
    writer: Option<BufWriter<File>>,
    /// Renamed into place: nothing left to remove.
    committed: bool,
}

#[derive(Debug)]
struct Staging {
    temporary: PathBuf,
    target: PathBuf,
}

impl StagedFile {
    /// Creates the temporary file for `path` (or opens `path` itself when it is a device or a
    /// pipe). Fails when `path` names a directory or its directory cannot take a new file.
    pub fn create(path: &Path) -> anyhow::Result<StagedFile> {
        let shown = path.display();
        if path.is_dir() {
            anyhow::bail!("{shown}: is a directory");
        }
        let existing = fs::metadata(path).ok();
        if existing.as_ref().is_some_and(|m| !m.is_file()) {
            let file = OpenOptions::new()
                .write(true)
                .open(path)
                .with_context(|| format!("{shown}: cannot open"))?;
            return Ok(StagedFile {
                path: path.to_path_buf(),
                staging: None,
                writer: Some(BufWriter::new(file)),
                committed: false,
            });
        }
        // Through a link to an existing file: that file is the one replaced.
        let target = match existing {
            Some(_) => {
                fs::canonicalize(path).with_context(|| format!("{shown}: cannot resolve"))?
            }
            None => path.to_path_buf(),
        };
        let name = target
            .file_name()
            .with_context(|| format!("{shown}: not a file name"))?;
        // Hidden and named after the process, so neither a listing nor a second run trips on it.
        let mut temporary = OsString::from(".");
        temporary.push(name);
        temporary.push(format!(".{}.partial", std::process::id()));
        let temporary = target.with_file_name(temporary);
        // Listed before it exists, so a signal between the two cannot miss it.
        live().push(temporary.clone());
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temporary)
            .with_context(|| format!("{shown}: cannot create"));
        let file = match file {
            Ok(file) => file,
            Err(e) => {
                forget(&temporary);
                return Err(e);
            }
        };
        Ok(StagedFile {
            path: path.to_path_buf(),
            staging: Some(Staging { temporary, target }),
            writer: Some(BufWriter::new(file)),
            committed: false,
        })
    }

    /// Where the file will be.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The buffered temporary file.
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        self.writer
            .as_mut()
            .expect("a staged file has its writer until it is committed")
    }

    /// Flushes the temporary file and renames it over the path. (No fsync: the guarantee is
    /// against failures of the run, not of the machine.) On an error the temporary file is
    /// removed and the path is as it was. A device or a pipe is only flushed.
    pub fn commit(mut self) -> anyhow::Result<()> {
        let shown = self.path.display().to_string();
        let writer = self.writer.take().expect("committed once");
        writer
            .into_inner()
            .map_err(io::IntoInnerError::into_error)
            .with_context(|| format!("{shown}: cannot write"))?;
        if let Some(staging) = &self.staging {
            fs::rename(&staging.temporary, &staging.target)
                .with_context(|| format!("{shown}: cannot write"))?;
            forget(&staging.temporary);
        }
        self.committed = true;
        Ok(())
    }
}

/// Takes `temporary` off the list of live temporaries.
fn forget(temporary: &Path) {
    let mut live = live();
    if let Some(i) = live.iter().position(|t| t == temporary) {
        live.swap_remove(i);
    }
}

impl Drop for StagedFile {
    fn drop(&mut self) {
        if let (false, Some(staging)) = (self.committed, &self.staging) {
            let _ = fs::remove_file(&staging.temporary);
            forget(&staging.temporary);
        }
    }
}

/// Writes `path` whole through `write`, or not at all (see the module's notes). `write`'s
/// errors come back as they are: they should name the file.
pub fn write_replacing<T>(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> anyhow::Result<T>,
) -> anyhow::Result<T> {
    let mut file = StagedFile::create(path)?;
    let value = write(file.writer())?;
    file.commit()?;
    Ok(value)
}

/// Whether `a` and `b` name the same file, once links and `..` are resolved (for a file that
/// does not exist yet, in its directory).
pub fn same_file(a: &Path, b: &Path) -> bool {
    resolved(a) == resolved(b)
}

fn resolved(p: &Path) -> PathBuf {
    if let Ok(p) = fs::canonicalize(p) {
        return p;
    }
    let parent = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    match (fs::canonicalize(parent), p.file_name()) {
        (Ok(d), Some(name)) => d.join(name),
        _ => std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf()),
    }
}

/// The first path of `paths` that names the same file as an earlier one, with that earlier one.
pub fn first_repeated<'a>(paths: &[&'a Path]) -> Option<(&'a Path, &'a Path)> {
    paths.iter().enumerate().find_map(|(i, &b)| {
        paths[..i]
            .iter()
            .find(|&&a| same_file(a, b))
            .map(|&a| (a, b))
    })
}

#[cfg(test)]
mod tests {
    use std::io::Write;

    use super::*;

    fn files_in(dir: &Path) -> usize {
        fs::read_dir(dir).unwrap().count()
    }

    #[test]
    fn a_failed_write_keeps_the_old_file_and_leaves_nothing_else() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.txt");
        fs::write(&path, "old").unwrap();
        let e = write_replacing::<()>(&path, |w| {
            w.write_all(b"half")?;
            anyhow::bail!("out.txt: the encoder gave up")
        })
        .unwrap_err();
        assert_eq!(format!("{e:#}"), "out.txt: the encoder gave up");
        assert_eq!(fs::read_to_string(&path).unwrap(), "old");
        assert_eq!(files_in(dir.path()), 1);
        write_replacing(&path, |w| Ok(w.write_all(b"new")?)).unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "new");
        assert_eq!(files_in(dir.path()), 1);
    }

    #[test]
    fn a_staged_file_dropped_uncommitted_leaves_no_trace() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("v.png");
        let mut staged = StagedFile::create(&path).unwrap();
        staged.writer().write_all(b"partial").unwrap();
        assert_eq!(files_in(dir.path()), 1);
        drop(staged);
        assert_eq!(files_in(dir.path()), 0);
    }

    #[test]
    fn unwritable_paths_fail_at_once() {
        let dir = tempfile::tempdir().unwrap();
        let e = StagedFile::create(dir.path()).unwrap_err();
        assert!(format!("{e:#}").contains("is a directory"), "{e:#}");
        let e = StagedFile::create(&dir.path().join("no/such/dir/v.png")).unwrap_err();
        assert!(format!("{e:#}").contains("cannot create"), "{e:#}");
    }

    #[test]
    fn a_named_pipe_is_written_directly_and_stays_a_pipe() {
        use std::os::unix::fs::FileTypeExt;
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("out.csv");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        assert!(made.is_ok_and(|s| s.success()), "mkfifo failed");
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || fs::read(fifo).unwrap())
        };
        write_replacing(&fifo, |w| Ok(w.write_all(b"a,b\n1,2\n")?)).unwrap();
        assert_eq!(reader.join().unwrap(), b"a,b\n1,2\n");
        let kind = fs::symlink_metadata(&fifo).unwrap().file_type();
        assert!(kind.is_fifo(), "{kind:?}");
        assert_eq!(files_in(dir.path()), 1);
    }

    #[test]
    fn a_link_stays_a_link_and_its_file_is_replaced() {
        let dir = tempfile::tempdir().unwrap();
        let (file, link) = (dir.path().join("real.png"), dir.path().join("link.png"));
        fs::write(&file, "old").unwrap();
        std::os::unix::fs::symlink("real.png", &link).unwrap();
        write_replacing(&link, |w| Ok(w.write_all(b"new")?)).unwrap();
        assert!(fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(fs::read_to_string(&file).unwrap(), "new");
        assert_eq!(files_in(dir.path()), 2);
        // Dropped uncommitted: nothing left beside the file either.
        let mut staged = StagedFile::create(&link).unwrap();
        staged.writer().write_all(b"partial").unwrap();
        assert_eq!(files_in(dir.path()), 3);
        drop(staged);
        assert_eq!(files_in(dir.path()), 2);
        assert_eq!(fs::read_to_string(&file).unwrap(), "new");
    }

    #[test]
    fn repeated_paths_are_found_however_they_are_spelled() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("v.png");
        let b = dir.path().join("sub/../v.png");
        fs::create_dir(dir.path().join("sub")).unwrap();
        let c = dir.path().join("t.npy");
        assert_eq!(first_repeated(&[&a, &c]), None);
        // Neither exists yet: compared in their resolved directory.
        assert!(same_file(&a, &b));
        assert!(!same_file(&a, &c));
        fs::write(&a, "x").unwrap();
        assert_eq!(
            first_repeated(&[&a, &c, &b]),
            Some((a.as_path(), b.as_path()))
        );
    }
}
