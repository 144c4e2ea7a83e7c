//! Reading inputs and writing outputs: JSON on stdout, formula files, and result files
//! written as one set.
//!
//! A result set ([`OutputSet`]) is checked before any work starts (the destination is a
//! directory we can create files in, and no target name is taken by a directory), then
//! each file goes to a temporary file in the same directory, is flushed to disk, and only
//! when every file of the set is written are they renamed over the old ones. A failure
//! while writing leaves the old set untouched; a failed rename removes the rest of the old
//! set and the new files already moved, so the directory never holds a new `results.json`
//! beside an old `figure.svg`.
use crate::CliError;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A FORMULA argument: the text itself, or `@path` to read a file.
pub fn formula_text(arg: &str) -> Result<String, CliError> {
    match arg.strip_prefix('@') {
        Some(path) => read_text(Path::new(path)),
        None => Ok(arg.to_string()),
    }
}

/// The whole of a text file, or a user error naming it.
pub fn read_text(path: &Path) -> Result<String, CliError> {
    std::fs::read_to_string(path)
        .map_err(|e| CliError::user(format!("cannot read {}: {e}", path.display())))
}

/// Print a serialisable value as pretty JSON on stdout, streamed (the text is never
/// held whole in memory); a closed pipe is not an error.
pub fn print_json<T: serde::Serialize + ?Sized>(v: &T) -> Result<(), CliError> {
    let mut out = BufWriter::new(std::io::stdout().lock());
    let written = serde_json::to_writer_pretty(&mut out, v)
        .map_err(std::io::Error::from)
        .and_then(|()| writeln!(out))
        .and_then(|()| out.flush());
    match written {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(CliError::user(format!("cannot write to stdout: {e}")))
        }
        _ => Ok(()),
    }
}

/// Write `text` and a newline on stdout; a closed pipe (`riskstl ... | head`) is not an
/// error.
pub fn write_stdout(text: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    match writeln!(out, "{text}").and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(CliError::user(format!("cannot write to stdout: {e}")))
        }
        _ => Ok(()),
    }
}

/// Writes one file's content into a writer.
pub type Render<'a> = Box<dyn FnOnce(&mut dyn Write) -> std::io::Result<()> + 'a>;

/// A set of files to be written together into one directory.
pub struct OutputSet {
    dir: PathBuf,
    names: Vec<&'static str>,
    /// The directory did not exist before [`OutputSet::prepare`] created it.
    created: bool,
}

impl OutputSet {
    /// Check that `dir` can receive `names` before any work is done: create it if it is
    /// missing, reject a path that is not a directory, a name taken by a non-file, and a
    /// directory in which a file cannot be created (probed with a temporary file).
    pub fn prepare(dir: &Path, names: &[&'static str]) -> Result<OutputSet, CliError> {
        let shown = dir.display();
        let created = !dir.exists();
        if created {
            std::fs::create_dir_all(dir)
                .map_err(|e| CliError::user(format!("--out {shown}: cannot create it: {e}")))?;
        } else if !dir.is_dir() {
            return Err(CliError::user(format!(
                "--out {shown}: exists and is not a directory"
            )));
        }
        for name in names {
            let path = dir.join(name);
            if path.exists() && !path.is_file() {
                return Err(CliError::user(format!(
                    "--out {shown}: {} exists and is not a file",
                    path.display()
                )));
            }
        }
        let set = OutputSet {
            dir: dir.to_path_buf(),
            names: names.to_vec(),
            created,
        };
        let probe = set.temp_path("probe");
        File::create(&probe)
            .and_then(|_| std::fs::remove_file(&probe))
            .map_err(|e| CliError::user(format!("--out {shown}: cannot write there: {e}")))?;
        Ok(set)
    }

    /// The paths of the set, in the order given to [`OutputSet::prepare`].
    pub fn paths(&self) -> Vec<PathBuf> {
        self.names.iter().map(|n| self.dir.join(n)).collect()
    }

    /// Open the temporary file of `name` (one of the set's names) to write it while the
    /// work runs (e.g. `runs.json`, streamed); [`OutputSet::commit_streamed`] then
    /// renames it with the others.
    pub fn stream(&self, name: &str) -> Result<BufWriter<File>, CliError> {
        let temp = self.temp_path(name);
        File::create(&temp).map(BufWriter::new).map_err(|e| {
            CliError::user(format!(
                "cannot write {}: {e}",
                self.dir.join(name).display()
            ))
        })
    }

    /// Give up: remove streamed temporary files, and the directory again if `prepare`
    /// created it and it is now empty.
    pub fn abandon(self) {
        for name in &self.names {
            let _ = std::fs::remove_file(self.temp_path(name));
        }
        if self.created {
            let _ = std::fs::remove_dir(&self.dir);
        }
    }

    /// Give up with `e`: [`OutputSet::abandon`] the set and return `e` as a user error.
    pub fn fail<T>(self, e: impl std::fmt::Display) -> Result<T, CliError> {
        self.abandon();
        Err(CliError::user(e.to_string()))
    }

    /// Write every file (one `Render` per name, in order) and replace the old set; a
    /// `None` render is a file already written through [`OutputSet::stream`]: its writer
    /// is one of `streamed`, flushed to disk here.
    pub fn commit_streamed(
        self,
        renders: Vec<Option<Render<'_>>>,
        streamed: Vec<BufWriter<File>>,
    ) -> Result<Vec<PathBuf>, CliError> {
        debug_assert_eq!(renders.len(), self.names.len());
        let mut streamed = streamed.into_iter();
        let mut temps = Vec::with_capacity(renders.len());
        for (name, render) in self.names.iter().zip(renders) {
            let temp = self.temp_path(name);
            temps.push(temp.clone());
            let written = match render {
                Some(render) => write_file(&temp, render),
                None => streamed
                    .next()
                    .map_or_else(|| Err(std::io::Error::other("no content")), finish_file),
            };
            if let Err(e) = written {
                for t in &temps {
                    let _ = std::fs::remove_file(t);
                }
                let path = self.dir.join(name);
                return Err(CliError::user(format!(
                    "cannot write {}: {e} (the old files are unchanged)",
                    path.display()
                )));
            }
        }
        let paths = self.paths();
        for (k, (temp, path)) in temps.iter().zip(&paths).enumerate() {
            if let Err(e) = std::fs::rename(temp, path) {
                // Not a mixed set: drop the new files already moved and the old rest.
                for p in &paths[..k] {
                    let _ = std::fs::remove_file(p);
                }
                for (t, p) in temps[k..].iter().zip(&paths[k..]) {
                    let _ = std::fs::remove_file(t);
                    let _ = std::fs::remove_file(p);
                }
                return Err(CliError::user(format!(
                    "cannot replace {}: {e} (the set was removed rather than left mixed)",
                    path.display()
                )));
            }
        }
        Ok(paths)
    }

    fn temp_path(&self, name: &str) -> PathBuf {
        self.dir
            .join(format!(".{name}.riskstl-{}.tmp", std::process::id()))
    }
}

/// `result`'s value, or its error as a user error after abandoning the set in `out`
/// (taken, so nothing is written).
pub fn or_abandon<T, E: std::fmt::Display>(
    result: Result<T, E>,
    out: &mut Option<OutputSet>,
) -> Result<T, CliError> {
    result.or_else(|e| match out.take() {
        Some(set) => set.fail(e),
        None => Err(CliError::user(e.to_string())),
    })
}

/// Finish a result set whose last file is a figure: without a set, nothing (no files
/// written). Otherwise draw `figure` first (a failure abandons the set), then write
/// `files` (the renders before the figure, `None` for a file written through
/// [`OutputSet::stream`], one of `streamed`) and the figure, as one set
/// ([`OutputSet::commit_streamed`]).
pub fn commit_with_figure<'a, E: std::fmt::Display>(
    out: Option<OutputSet>,
    figure: impl FnOnce() -> Result<String, E>,
    mut files: Vec<Option<Render<'a>>>,
    streamed: Vec<BufWriter<File>>,
) -> Result<Vec<PathBuf>, CliError> {
    let Some(set) = out else {
        return Ok(Vec::new());
    };
    let svg = match figure() {
        Ok(svg) => svg,
        Err(e) => return set.fail(e),
    };
    files.push(Some(Box::new(move |w| w.write_all(svg.as_bytes()))));
    set.commit_streamed(files, streamed)
}

/// Write the one file `name` into `dir` (checked first, as [`OutputSet::prepare`]) as
/// `write` streams it: `write` gets the temporary file and a way to name a write error,
/// and returns the file when done; the file is then renamed into place. On an error
/// nothing is left behind.
pub fn stream_one(
    dir: &Path,
    name: &str,
    write: impl FnOnce(
        BufWriter<File>,
        &dyn Fn(std::io::Error) -> CliError,
    ) -> Result<BufWriter<File>, CliError>,
) -> Result<Vec<PathBuf>, CliError> {
    // The set's names are 'static; one such file per process.
    let name: &'static str = Box::leak(name.to_string().into_boxed_str());
    let mut out = Some(OutputSet::prepare(dir, &[name])?);
    let shown = dir.join(name).display().to_string();
    let io = move |e: std::io::Error| CliError::user(format!("cannot write {shown}: {e}"));
    let stream = out.as_ref().map_or_else(
        || Err(CliError::user("no output set")),
        |set| set.stream(name),
    );
    let file = or_abandon(stream.and_then(|w| write(w, &io)), &mut out)?;
    match out {
        Some(set) => set.commit_streamed(vec![None], vec![file]),
        None => Ok(Vec::new()),
    }
}

/// Write one file atomically: a temporary file beside it, then a rename.
pub fn write_atomic(path: &Path, render: Render<'_>) -> Result<(), CliError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let temp = dir.join(format!(".{name}.riskstl-{}.tmp", std::process::id()));
    let fail = |e: std::io::Error| CliError::user(format!("cannot write {}: {e}", path.display()));
    if path.is_dir() {
        return Err(CliError::user(format!(
            "cannot write {}: it is a directory",
            path.display()
        )));
    }
    write_file(&temp, render)
        .and_then(|()| std::fs::rename(&temp, path))
        .map_err(|e| {
            let _ = std::fs::remove_file(&temp);
            fail(e)
        })
}

/// Create `path`, render into it through a buffer, and flush it to disk.
fn write_file(path: &Path, render: Render<'_>) -> std::io::Result<()> {
    let mut w = BufWriter::new(File::create(path)?);
    render(&mut w)?;
    finish_file(w)
}

/// Flush a buffered file and sync it to disk.
fn finish_file(w: BufWriter<File>) -> std::io::Result<()> {
    let file = w.into_inner().map_err(|e| e.into_error())?;
    file.sync_all()
}

/// A render that writes `text`.
pub fn text(text: &str) -> Render<'_> {
    Box::new(move |w| w.write_all(text.as_bytes()))
}

/// A render that streams `value` as pretty JSON.
pub fn json_pretty<T: serde::Serialize + ?Sized>(value: &T) -> Render<'_> {
    Box::new(move |w| serde_json::to_writer_pretty(w, value).map_err(std::io::Error::from))
}
