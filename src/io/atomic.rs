//! Safe file output: every exporter in Velum writes through [`write_atomically`].
//!
//! - **Atomic.** A regular file is written to a temporary file beside it (`.NAME.tmp-PID`) and
//!   renamed over it once complete: a crash, a full disk or an error half-way leaves the previous
//!   file (or none), never half a file.
//! - **Devices and FIFOs are written through**, never replaced: `--json /dev/stdout`, a named
//!   pipe or `/dev/full` receive the bytes (and report their errors) and stay what they are.
//! - **Symbolic links are followed**: the file the link points to is replaced atomically and
//!   the link stays a link.
//! - **Sets.** While an [`OutputSet`] is open on a thread, the writes made on that thread are
//!   staged as temporary files and renamed into place together by [`OutputSet::commit`]; if the
//!   set is dropped uncommitted (an error in any of its files) every staged file is removed, so
//!   a multi-file output appears whole or not at all.
//! - **No temporary file outlives its run.** Live temporary files are registered;
//!   [`remove_live_temporaries`] (called by the command's SIGINT/SIGTERM handler) removes them,
//!   and each write sweeps the directory for temporary files of processes that no longer run.
//!
//! See docs/ARCHITECTURE.md, "Outputs".

use std::cell::RefCell;
use std::collections::HashSet;
use std::fs::{File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

/// Temporary files that exist now, by this process.
static LIVE: Mutex<Option<HashSet<PathBuf>>> = Mutex::new(None);
/// Directories already swept of dead processes' temporary files in this run.
static SWEPT: Mutex<Option<HashSet<PathBuf>>> = Mutex::new(None);
/// Set while a set's renames are in progress (a signal then waits for them to finish).
static COMMITTING: AtomicBool = AtomicBool::new(false);

thread_local! {
    /// Open output sets on this thread, innermost last; each holds its staged (temp, target).
    static STAGED: RefCell<Vec<Vec<(PathBuf, PathBuf)>>> = const { RefCell::new(Vec::new()) };
}

fn register(temp: &Path) {
    let mut live = LIVE.lock().unwrap_or_else(|e| e.into_inner());
    live.get_or_insert_with(HashSet::new)
        .insert(temp.to_path_buf());
}

fn unregister(temp: &Path) {
    let mut live = LIVE.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(set) = live.as_mut() {
        set.remove(temp);
    }
}

/// Removes every temporary file this process has open for writing and returns how many it
/// removed. For a signal handler on its own thread (the signal-hook iterator): waits for a
/// set's renames in progress, so an interrupted run leaves its complete old or new set.
pub fn remove_live_temporaries() -> usize {
    remove_live_where(|_| true)
}

fn remove_live_where(select: impl Fn(&Path) -> bool) -> usize {
    while COMMITTING.load(Ordering::SeqCst) {
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    let mut live = LIVE.lock().unwrap_or_else(|e| e.into_inner());
    let mut removed = 0;
    if let Some(set) = live.as_mut() {
        set.retain(|temp| {
            if !select(temp) {
                return true;
            }
            if std::fs::remove_file(temp).is_ok() {
                removed += 1;
            }
            false
        });
    }
    removed
}

/// The name of a temporary file of `target` made by process `pid`.
fn temporary_name(target: &Path, pid: u32) -> PathBuf {
    let dir = parent_dir(target);
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".to_string());
    dir.join(format!(".{name}.tmp-{pid}"))
}

fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// The process id a temporary file's name ends with, if it is one of Velum's.
fn temporary_pid(name: &str) -> Option<u32> {
    let (head, pid) = name.rsplit_once(".tmp-")?;
    if !head.starts_with('.') || head.len() < 2 || pid.is_empty() {
        return None;
    }
    if !pid.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    pid.parse().ok()
}

/// Whether a process with this id runs now (Linux: `/proc/PID`; elsewhere assumed alive).
fn process_alive(pid: u32) -> bool {
    if pid == std::process::id() {
        return true;
    }
    let proc_root = Path::new("/proc");
    if !proc_root.join("self").exists() {
        return true;
    }
    proc_root.join(pid.to_string()).exists()
}

/// Removes `.NAME.tmp-PID` files in `dir` left by processes that no longer run (a run killed
/// by SIGKILL or a power cut); each directory once per run. Returns how many it removed.
pub fn sweep_stale_temporaries(dir: &Path) -> usize {
    {
        let mut swept = SWEPT.lock().unwrap_or_else(|e| e.into_inner());
        if !swept
            .get_or_insert_with(HashSet::new)
            .insert(dir.to_path_buf())
        {
            return 0;
        }
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    let mut removed = 0;
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(pid) = temporary_pid(&name) else {
            continue;
        };
        let regular = entry.file_type().map(|t| t.is_file()).unwrap_or(false);
        if regular && !process_alive(pid) && std::fs::remove_file(entry.path()).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// Where a write to `path` lands: the path itself, or for a symbolic link the file it points
/// to (links are followed, up to 40 deep as the kernel does).
fn follow_links(path: &Path) -> io::Result<PathBuf> {
    let mut current = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&current) {
            Ok(meta) if meta.file_type().is_symlink() => {
                let target = std::fs::read_link(&current)?;
                current = if target.is_absolute() {
                    target
                } else {
                    parent_dir(&current).join(target)
                };
            }
            _ => return Ok(current),
        }
    }
    Err(io::Error::other(format!(
        "{}: too many levels of symbolic links",
        path.display()
    )))
}

/// How a write to an existing path must go.
enum Existing {
    /// Nothing there, or a regular file: write a temporary file and rename it.
    Replace,
    /// A device, FIFO or socket: write through, never replace.
    WriteThrough,
}

fn existing_kind(path: &Path) -> io::Result<Existing> {
    match std::fs::metadata(path) {
        Ok(meta) if meta.is_dir() => Err(io::Error::other(format!(
            "{} is a directory, expected a file name",
            path.display()
        ))),
        Ok(meta) if meta.is_file() => Ok(Existing::Replace),
        Ok(_) => Ok(Existing::WriteThrough),
        Err(_) => Ok(Existing::Replace),
    }
}

/// Writes `path` by calling `fill` on a buffered writer: a temporary file in the same
/// directory renamed into place (or, inside an [`OutputSet`], staged for the set's commit);
/// a device or FIFO is written through; a symbolic link's target is replaced. If `fill` fails
/// the temporary file is removed and `path` untouched.
pub fn write_atomically<E>(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> Result<(), E>,
) -> Result<(), E>
where
    E: From<io::Error>,
{
    let named = |e: io::Error| named_error(e, path);
    let target = follow_links(path).map_err(named)?;
    if let Existing::WriteThrough = existing_kind(&target).map_err(named)? {
        let file = OpenOptions::new()
            .write(true)
            .open(&target)
            .map_err(named)?;
        let mut writer = BufWriter::new(file);
        fill(&mut writer)?;
        writer.flush().map_err(named)?;
        return Ok(());
    }
    sweep_stale_temporaries(&parent_dir(&target));
    let temp = temporary_name(&target, std::process::id());
    register(&temp);
    let result = (|| {
        let file = File::create(&temp).map_err(named)?;
        let mut writer = BufWriter::new(file);
        fill(&mut writer)?;
        writer.flush().map_err(named)?;
        writer.get_ref().sync_all().map_err(named)?;
        drop(writer);
        let staged = STAGED.with(|s| {
            let mut sets = s.borrow_mut();
            match sets.last_mut() {
                Some(set) => {
                    set.push((temp.clone(), target.clone()));
                    true
                }
                None => false,
            }
        });
        if !staged {
            std::fs::rename(&temp, &target).map_err(named)?;
            unregister(&temp);
        }
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
        unregister(&temp);
    }
    result
}

/// An I/O error on output `path`, with the path in its message (the kind is kept).
fn named_error(e: io::Error, path: &Path) -> io::Error {
    let text = e.to_string();
    if text.contains(&path.display().to_string()) {
        return e;
    }
    io::Error::new(e.kind(), format!("cannot write {}: {text}", path.display()))
}

/// Writes bytes atomically.
pub fn write_bytes_atomically(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_atomically(path, |w| {
        w.write_all(bytes).map_err(|e| named_error(e, path))
    })
}

/// A multi-file output written as a whole: while it is open, [`write_atomically`] calls on
/// this thread stage their files; [`OutputSet::commit`] renames them all into place, and
/// dropping the set uncommitted removes them. Sets nest: each owns the files written while it
/// is the innermost open set on its thread (a sequence step's set inside a rayon job, say).
///
/// ```no_run
/// use velum::io::atomic::{OutputSet, write_bytes_atomically};
/// let set = OutputSet::open();
/// write_bytes_atomically("a.json".as_ref(), b"{}")?;
/// write_bytes_atomically("b.json".as_ref(), b"{}")?; // an error here leaves neither file
/// set.commit()?;
/// # Ok::<(), std::io::Error>(())
/// ```
#[must_use = "an output set's files appear only when it is committed"]
pub struct OutputSet {
    depth: usize,
    // Staging is per thread: the set must be committed on the thread that opened it.
    _not_send: std::marker::PhantomData<*const ()>,
}

impl OutputSet {
    /// Opens a set on this thread.
    pub fn open() -> OutputSet {
        let depth = STAGED.with(|s| {
            let mut sets = s.borrow_mut();
            sets.push(Vec::new());
            sets.len()
        });
        OutputSet {
            depth,
            _not_send: std::marker::PhantomData,
        }
    }

    fn take(&self) -> Vec<(PathBuf, PathBuf)> {
        STAGED.with(|s| {
            let mut sets = s.borrow_mut();
            // Inner sets left open (forgotten) are dropped with this one.
            let mut mine = Vec::new();
            while sets.len() >= self.depth {
                let mut set = sets.pop().unwrap_or_default();
                set.append(&mut mine);
                mine = set;
            }
            mine
        })
    }

    /// Renames every staged file into place. A signal arriving meanwhile waits for the renames.
    pub fn commit(self) -> io::Result<()> {
        let staged = self.take();
        std::mem::forget(self);
        COMMITTING.store(true, Ordering::SeqCst);
        let mut result = Ok(());
        for (k, (temp, target)) in staged.iter().enumerate() {
            if let Err(e) = std::fs::rename(temp, target) {
                result = Err(io::Error::new(
                    e.kind(),
                    format!("cannot move {} into place: {e}", target.display()),
                ));
                for (rest, _) in &staged[k..] {
                    let _ = std::fs::remove_file(rest);
                }
                break;
            }
        }
        for (temp, _) in &staged {
            unregister(temp);
        }
        COMMITTING.store(false, Ordering::SeqCst);
        result
    }
}

impl Drop for OutputSet {
    fn drop(&mut self) {
        for (temp, _) in self.take() {
            let _ = std::fs::remove_file(&temp);
            unregister(&temp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn failure_leaves_old_file_and_no_temp() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        std::fs::write(&path, "old").unwrap();
        let r: Result<(), io::Error> = write_atomically(&path, |w| {
            w.write_all(b"half")?;
            Err(io::Error::other("boom"))
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        write_bytes_atomically(&path, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
    }

    #[test]
    fn a_set_appears_whole_or_not_at_all() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        {
            let _set = OutputSet::open();
            write_bytes_atomically(&a, b"1").unwrap();
            // Staged, not yet in place.
            assert!(!a.exists());
            let missing = dir.path().join("no/such/dir/b");
            assert!(write_bytes_atomically(&missing, b"2").is_err());
            // Dropped uncommitted: nothing left.
        }
        assert_eq!(names(dir.path()), Vec::<String>::new());
        let set = OutputSet::open();
        write_bytes_atomically(&a, b"1").unwrap();
        write_bytes_atomically(&b, b"2").unwrap();
        set.commit().unwrap();
        assert_eq!(names(dir.path()), ["a", "b"]);
        assert_eq!(std::fs::read(&b).unwrap(), b"2");
        // After the set, writes are immediate again.
        write_bytes_atomically(&a, b"3").unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), b"3");
    }

    #[test]
    fn symlinks_are_followed_and_stay_links() {
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("real.txt");
        std::fs::write(&real, "old").unwrap();
        let link = dir.path().join("link.txt");
        std::os::unix::fs::symlink("real.txt", &link).unwrap();
        write_bytes_atomically(&link, b"new").unwrap();
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read_to_string(&real).unwrap(), "new");
        assert_eq!(names(dir.path()), ["link.txt", "real.txt"]);
    }

    #[test]
    fn devices_are_written_through_not_replaced() {
        // /dev/null accepts the bytes; /dev/full reports the full disk; both stay devices.
        write_bytes_atomically(Path::new("/dev/null"), b"x").unwrap();
        let err = write_bytes_atomically(Path::new("/dev/full"), &[0u8; 1 << 16]).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::StorageFull, "{err}");
        assert!(err.to_string().contains("/dev/full"), "{err}");
        assert!(!std::fs::metadata("/dev/null").unwrap().is_file());
        assert!(!std::fs::metadata("/dev/full").unwrap().is_file());
    }

    #[test]
    fn a_directory_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let err = write_bytes_atomically(dir.path(), b"x").unwrap_err();
        assert!(err.to_string().contains("is a directory"), "{err}");
    }

    #[test]
    fn stale_temporaries_of_dead_processes_are_swept() {
        let dir = tempfile::tempdir().unwrap();
        // PID 0 is never a user process; our own PID is alive; a foreign name is left alone.
        let dead = dir.path().join(".x.exr.tmp-4294967");
        let ours = temporary_name(&dir.path().join("y.exr"), std::process::id());
        let other = dir.path().join(".notes.tmp-abc");
        for p in [&dead, &ours, &other] {
            std::fs::write(p, "t").unwrap();
        }
        assert_eq!(sweep_stale_temporaries(dir.path()), 1);
        assert!(!dead.exists() && ours.exists() && other.exists());
        assert_eq!(temporary_pid(".a.b.tmp-12"), Some(12));
        assert_eq!(temporary_pid("a.tmp-12"), None);
        assert_eq!(temporary_pid(".a.tmp-"), None);
    }

    #[test]
    fn live_temporaries_are_removed_on_request() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("big.exr");
        let set = OutputSet::open();
        write_bytes_atomically(&target, b"data").unwrap();
        let temp = temporary_name(&target, std::process::id());
        assert!(temp.exists());
        // (Only this test's directory: other tests of this binary write files meanwhile.)
        assert_eq!(remove_live_where(|p| p.starts_with(dir.path())), 1);
        assert!(!temp.exists());
        // Committing after the temporaries were removed (a signal raced us) reports it.
        assert!(set.commit().is_err());
        assert!(!target.exists());
    }
}
