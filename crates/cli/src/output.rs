//! The JSON envelope (schema, case, parameters, solver settings) and where it goes:
//! the format of a document (`--format json|csv|table`, `--compact`) and its atomic
//! write to `--out` or stdout.

use crate::args::CommonArgs;
use crate::error::{CliError, CliResult};
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};

/// `{"name": ..., "version": ...}` of an output document.
#[derive(Debug, Clone, Serialize)]
pub struct Schema {
    /// e.g. `geardyn.sweep`.
    pub name: &'static str,
    /// Bumped on any incompatible change.
    pub version: u32,
}

/// Check an output path before any work: its folder exists, it is not a folder itself,
/// it can be created there, and it is none of `inputs` (the same file by canonical path
/// or inode). Errors name `flag` and exit with code 2.
///
/// # Errors
/// [`CliError::BadInput`].
pub fn check_output(flag: &str, path: &Path, inputs: &[&Path]) -> CliResult<()> {
    let bad = |why: String| CliError::BadInput(format!("{flag} {}: {why}", path.display()));
    if path.as_os_str().is_empty() {
        return Err(CliError::BadInput(format!("{flag}: the path is empty")));
    }
    let dir = folder(path);
    match std::fs::metadata(&dir) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => return Err(bad(format!("{} is not a folder", dir.display()))),
        Err(e) => return Err(bad(format!("folder {}: {e}", dir.display()))),
    }
    if let Ok(m) = std::fs::metadata(path) {
        if m.is_dir() {
            return Err(bad("is a folder".into()));
        }
        if is_stream(path, &m) {
            return Ok(());
        }
        if !m.is_file() {
            return Err(bad(
                "is not a regular file, a FIFO, a terminal or /dev/null".into(),
            ));
        }
    }
    if let Some(input) = inputs.iter().find(|i| same_file(path, i)) {
        return Err(bad(format!(
            "is the input {}: an output never replaces an input",
            input.display()
        )));
    }
    // a temporary file is what the real write creates first
    let probe = temp_path(path);
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .map_err(|e| bad(format!("cannot create a file in {}: {e}", dir.display())))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// An output written in place, never renamed over (a rename would replace the node
/// itself): a FIFO, the null device or a terminal. Other devices (`/dev/full`, a disk)
/// are refused before any work.
fn is_stream(path: &Path, m: &std::fs::Metadata) -> bool {
    use std::io::IsTerminal;
    use std::os::unix::fs::{FileTypeExt, MetadataExt};
    let t = m.file_type();
    if t.is_fifo() {
        return true;
    }
    if !t.is_char_device() {
        return false;
    }
    let null = std::fs::metadata("/dev/null").is_ok_and(|n| n.rdev() == m.rdev());
    null || std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .is_ok_and(|f| f.is_terminal())
}

/// [`check_output`] for `--svg`, which must also not be the JSON's `--out`.
///
/// # Errors
/// [`CliError::BadInput`].
pub fn check_svg(svg: &Path, out: Option<&Path>, inputs: &[&Path]) -> CliResult<()> {
    check_output("--svg", svg, inputs)?;
    if out.is_some_and(|o| o == svg || same_file(o, svg)) {
        return Err(CliError::BadInput("--svg: the same file as --out".into()));
    }
    Ok(())
}

/// Whether `a` and `b` name the same existing file.
fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
        _ => match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        },
    }
}

/// The folder a path's file lives in (`.` for a bare name).
fn folder(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// A fresh temporary name next to `path` (same folder, so the rename is atomic).
fn temp_path(path: &Path) -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static SERIAL: AtomicUsize = AtomicUsize::new(0);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    folder(path).join(format!(
        ".{name}.tmp-{}-{}",
        std::process::id(),
        SERIAL.fetch_add(1, Ordering::Relaxed)
    ))
}

/// Write `bytes` to `path` atomically and durably: a temporary file in the same folder,
/// flushed to disk, renamed over `path`, the folder flushed. A failure at any point leaves
/// the old `path` as it was. An existing character device or FIFO (`/dev/null`) is
/// written directly.
///
/// # Errors
/// The I/O error, with the path.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> CliResult<()> {
    write_atomic_with(path, |f| f.write_all(bytes))
}

/// [`write_atomic`] with the content written by `fill` (tests inject a failing writer).
fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut std::fs::File) -> std::io::Result<()>,
) -> CliResult<()> {
    if std::fs::metadata(path).is_ok_and(|m| is_stream(path, &m)) {
        let result = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .and_then(|mut f| fill(&mut f).and_then(|()| f.flush()));
        return result.map_err(CliError::io(format!("writing {}", path.display())));
    }
    let tmp = temp_path(path);
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        fill(&mut f)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)?;
        // the rename itself is durable once the folder is
        std::fs::File::open(folder(path))?.sync_all()
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(CliError::io(format!("writing {}", path.display())))
}

/// Write `doc` as pretty JSON to `out` (atomically) or stdout. A closed stdout (`| head`)
/// is not an error: the reader wanted no more.
///
/// # Errors
/// Serialization or I/O failure.
pub fn write_json<T: Serialize>(doc: &T, out: Option<&Path>) -> CliResult<()> {
    let text = json_text(doc, false)?;
    match out {
        Some(p) => write_atomic(p, text.as_bytes()),
        None => write_stdout(text.as_bytes()),
    }
}

/// The format of a document (`--format`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// The whole document as JSON (pretty unless `--compact`).
    Json,
    /// Tidy CSV: a header row, one row per observation (docs/output.md).
    Csv,
    /// A short human summary in aligned columns.
    Table,
}

/// A command's format when `--format` is not given: the small commands (simulate,
/// branch, jumps) print a table on a terminal, the grid commands always write JSON.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DefaultFormat {
    /// `table` on a terminal without `--out`, `json` otherwise.
    TableOnTerminal,
    /// Always `json`.
    Json,
}

/// Where a document goes and in which format, checked before any work.
#[derive(Debug, Clone)]
pub struct Emit {
    /// `--out`, or stdout.
    pub out: Option<PathBuf>,
    /// The chosen format.
    pub format: Format,
    /// `--compact`: JSON on one line.
    pub compact: bool,
}

impl Emit {
    /// The format of `--format`, or the default: `table` for a
    /// [`DefaultFormat::TableOnTerminal`] command writing to a terminal, `json` otherwise.
    ///
    /// # Errors
    /// [`CliError::BadInput`] for `--compact` with a format other than JSON.
    pub fn new(
        out: Option<&Path>,
        format: Option<Format>,
        compact: bool,
        default: DefaultFormat,
    ) -> CliResult<Self> {
        use std::io::IsTerminal;
        let format = format.unwrap_or_else(|| {
            let terminal = out.is_none() && std::io::stdout().is_terminal();
            if default == DefaultFormat::TableOnTerminal && terminal {
                Format::Table
            } else {
                Format::Json
            }
        });
        if compact && format != Format::Json {
            return Err(CliError::BadInput(format!(
                "--compact: only JSON has a compact form, not --format {}",
                format_name(format)
            )));
        }
        Ok(Self {
            out: out.map(Path::to_path_buf),
            format,
            compact,
        })
    }

    /// [`Emit::new`] from a subcommand's common options.
    ///
    /// # Errors
    /// As [`Emit::new`].
    pub fn of(c: &CommonArgs, default: DefaultFormat) -> CliResult<Self> {
        Self::new(c.out.as_deref(), c.format, c.compact, default)
    }

    /// Refuse a format other than JSON for a shard (`geardyn merge` reads shards back).
    ///
    /// # Errors
    /// [`CliError::BadInput`].
    pub fn json_only_for_shards(&self, sharded: bool) -> CliResult<()> {
        if sharded && self.format != Format::Json {
            return Err(CliError::BadInput(format!(
                "--format {} with --shard: a shard is JSON (`geardyn merge` reads it back); give --format to merge",
                format_name(self.format)
            )));
        }
        Ok(())
    }

    /// Write `doc` in the chosen format (atomically to `--out`, or to stdout).
    ///
    /// # Errors
    /// Serialization, rendering or I/O failure.
    pub fn write<T: Serialize>(&self, doc: &T) -> CliResult<()> {
        let text = match self.format {
            Format::Json => json_text(doc, self.compact)?,
            Format::Csv => crate::format::csv(&serde_json::to_value(doc)?)?,
            Format::Table => crate::format::table(&serde_json::to_value(doc)?)?,
        };
        match &self.out {
            Some(p) => write_atomic(p, text.as_bytes()),
            None => write_stdout(text.as_bytes()),
        }
    }
}

/// The `--format` name of `f`.
fn format_name(f: Format) -> &'static str {
    match f {
        Format::Json => "json",
        Format::Csv => "csv",
        Format::Table => "table",
    }
}

/// `doc` as JSON text with a final newline: pretty, or on one line.
fn json_text<T: Serialize>(doc: &T, compact: bool) -> CliResult<String> {
    let mut text = if compact {
        serde_json::to_string(doc)?
    } else {
        serde_json::to_string_pretty(doc)?
    };
    text.push('\n');
    Ok(text)
}

/// Write text to stdout; a closed pipe ends the output quietly.
///
/// # Errors
/// Any other I/O failure.
pub fn write_stdout(bytes: &[u8]) -> CliResult<()> {
    let mut so = std::io::stdout().lock();
    match so.write_all(bytes).and_then(|()| so.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.map_err(CliError::io("writing to stdout")),
    }
}

/// Write a picture (SVG) after its JSON: atomically, and never touching the JSON, so a
/// failing picture keeps the numbers.
///
/// # Errors
/// The I/O error, saying that the JSON was kept.
pub fn write_picture(path: &Path, svg: &str) -> CliResult<()> {
    write_atomic(path, svg.as_bytes()).map_err(|e| CliError::Picture(Box::new(e)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("geardyn-output-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("scratch folder");
        dir
    }

    #[test]
    fn a_failing_write_keeps_the_old_file() {
        let dir = scratch("fail");
        let target = dir.join("fig04.json");
        std::fs::write(&target, "old and good").expect("old file");
        let err = write_atomic_with(&target, |f| {
            f.write_all(b"half of the new")?;
            Err(std::io::Error::other("disk full"))
        })
        .expect_err("the injected failure is reported");
        assert!(err.message().contains("disk full"), "{}", err.message());
        assert_eq!(
            std::fs::read_to_string(&target).expect("reads"),
            "old and good"
        );
        let left: Vec<_> = std::fs::read_dir(&dir).expect("lists").collect();
        assert_eq!(left.len(), 1, "the temporary file is removed: {left:?}");
        write_atomic(&target, b"new").expect("a good write");
        assert_eq!(std::fs::read_to_string(&target).expect("reads"), "new");
        std::fs::remove_dir_all(&dir).expect("cleanup");
    }

    #[test]
    fn a_folder_in_place_of_the_target_fails_and_keeps_it() {
        let dir = scratch("folder");
        let target = dir.join("x.json");
        std::fs::create_dir_all(target.join("inside")).expect("folder target");
        assert!(write_atomic(&target, b"new").is_err());
        assert!(target.join("inside").is_dir());
        let e = check_output("--out", &target, &[]).expect_err("refused");
        assert!(
            e.to_string().starts_with("--out ") && e.to_string().contains("is a folder"),
            "{}",
            e
        );
        std::fs::remove_dir_all(&dir).expect("cleanup");
    }

    #[test]
    fn a_device_is_written_in_place() {
        use std::os::unix::fs::FileTypeExt;
        let null = Path::new("/dev/null");
        check_output("--out", null, &[]).expect("/dev/null is a valid output");
        write_atomic(null, b"discarded").expect("written");
        assert!(
            std::fs::metadata(null).is_ok_and(|m| m.file_type().is_char_device()),
            "still the device"
        );
        let e = check_output("--out", Path::new("/dev/full"), &[]).expect_err("refused");
        assert!(e.to_string().contains("not a regular file"), "{e}");
    }

    #[test]
    fn an_output_equal_to_an_input_is_refused() {
        let dir = scratch("input");
        let input = dir.join("case.json");
        std::fs::write(&input, "{}").expect("input");
        let alias = dir.join(".").join("case.json");
        let e = check_output("--svg", &alias, &[&input]).expect_err("refused");
        assert!(
            e.to_string().starts_with("--svg ") && e.to_string().contains("is the input"),
            "{}",
            e
        );
        assert!(check_output("--svg", &dir.join("other.svg"), &[&input]).is_ok());
        let e = check_output("--out", &dir.join("no/such/x.json"), &[]).expect_err("refused");
        assert!(e.to_string().contains("folder"), "{e}");
        assert_eq!(std::fs::read_to_string(&input).expect("reads"), "{}");
        std::fs::remove_dir_all(&dir).expect("cleanup");
    }
}
