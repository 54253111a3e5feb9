//! How a command ends: its standard output written fallibly, and why it
//! failed.

use std::fs::File;
use std::io::{BufWriter, ErrorKind, Write};
use std::path::{Path, PathBuf};

/// Why a command did not succeed.
#[derive(Debug)]
pub enum Failure {
    /// An error to print on stderr; exit status 1.
    Message(String),
    /// End with this status, printing nothing: a solver binary the command
    /// ran has reported on the shared stderr, or standard output closed.
    Status(u8),
}

impl From<String> for Failure {
    fn from(message: String) -> Self {
        Failure::Message(message)
    }
}

impl From<&str> for Failure {
    fn from(message: &str) -> Self {
        Failure::Message(message.into())
    }
}

/// The status of a process whose standard output was closed under it (a
/// pipe whose reader exited, `flexloop generate F | head -1`): 128 +
/// SIGPIPE, as a shell reports a process that signal ended.
pub const CLOSED_OUTPUT: u8 = 141;

/// Writes `text` to standard output and flushes it. A closed pipe ends the
/// command quietly with [`CLOSED_OUTPUT`]; any other failure (a full disk)
/// is an error.
pub fn print(text: &str) -> Result<(), Failure> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == ErrorKind::BrokenPipe => Err(Failure::Status(CLOSED_OUTPUT)),
        Err(e) => Err(Failure::Message(format!(
            "error: cannot write to standard output: {e}"
        ))),
    }
}

/// Writes `bytes` to `path` through a temporary file in the same directory,
/// renamed into place: an existing file is replaced only by a complete one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let fail = |e: std::io::Error| format!("error: cannot write {}: {e}", path.display());
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(fail)?;
    }
    let temporary = temporary(path);
    std::fs::write(&temporary, bytes).map_err(fail)?;
    std::fs::rename(&temporary, path).map_err(|e| {
        let _ = std::fs::remove_file(&temporary);
        fail(e)
    })
}

/// The temporary name of `path` while it is written: beside it, unique to
/// this process.
fn temporary(path: &Path) -> PathBuf {
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    path.with_file_name(format!(".{name}.partial-{}", std::process::id()))
}

/// A file being written under its temporary name ([`temporary`]); [`Pending::keep`]
/// renames it into place, and dropping it unkept removes it, so the file at
/// `path` is never emptied or left half-written.
pub struct Pending {
    path: PathBuf,
    temporary: PathBuf,
    /// `None` once kept: the file is closed before it is renamed (Windows
    /// cannot rename an open file).
    writer: Option<BufWriter<File>>,
}

impl Pending {
    pub fn create(path: &Path) -> Result<Pending, String> {
        let temporary = temporary(path);
        let file =
            File::create(&temporary).map_err(|e| format!("error: cannot create {}: {e}", path.display()))?;
        Ok(Pending {
            path: path.to_owned(),
            temporary,
            writer: Some(BufWriter::new(file)),
        })
    }

    /// Flushes the file, closes it and renames it into place.
    pub fn keep(mut self) -> Result<(), String> {
        let fail = |e: std::io::Error| format!("error: cannot write {}: {e}", self.path.display());
        if let Some(writer) = self.writer.take() {
            writer.into_inner().map_err(|e| fail(e.into_error()))?;
        }
        std::fs::rename(&self.temporary, &self.path).map_err(fail)
    }

    fn open(&mut self) -> std::io::Result<&mut BufWriter<File>> {
        self.writer
            .as_mut()
            .ok_or_else(|| std::io::Error::other("the file was already kept"))
    }
}

impl Write for Pending {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.open()?.write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.open()?.flush()
    }
}

impl Drop for Pending {
    fn drop(&mut self) {
        // After `keep` the temporary is gone and this fails harmlessly.
        let _ = std::fs::remove_file(&self.temporary);
    }
}

/// Whether a file can be created at `path` (its folder exists and is
/// writable), tried with its temporary name before a run that writes it.
pub fn check_writable(path: &Path) -> Result<(), String> {
    let probe = temporary(path);
    File::create(&probe).map_err(|e| format!("error: cannot write {}: {e}", path.display()))?;
    let _ = std::fs::remove_file(&probe);
    if path.is_dir() {
        return Err(format!(
            "error: cannot write {}: it is a directory",
            path.display()
        ));
    }
    Ok(())
}

/// Whether `a` and `b` name the same file (or would, once created).
pub fn same_file(a: &Path, b: &Path) -> bool {
    let resolve = |p: &Path| -> Option<PathBuf> {
        if let Ok(c) = p.canonicalize() {
            return Some(c);
        }
        let dir = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.canonicalize().ok()?,
            _ => std::env::current_dir().ok()?,
        };
        Some(dir.join(p.file_name()?))
    };
    match (resolve(a), resolve(b)) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}
