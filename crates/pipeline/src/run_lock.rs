//! The lock of a run folder: one `vipgran run` at a time writes into it. The lock is the
//! operating system's lock on DIR/.lock, released however the holder ends; the file says who
//! holds it (pid, host, start time, command), and a holder that ended without unlocking
//! (killed) leaves its line there, which the next run reports as it takes over.

use anyhow::{bail, Context, Result};
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::Path;

/// A held lock; dropping it releases the folder.
pub struct RunLock {
    file: File,
}

/// A run folder locked by another process (the error [`lock_run_folder`] returns then; other
/// errors are I/O failures).
#[derive(Debug)]
pub struct FolderInUse {
    /// The folder.
    pub dir: std::path::PathBuf,
    /// Who holds it: the holder's line in DIR/.lock (pid, host, start, command).
    pub holder: String,
}

impl std::fmt::Display for FolderInUse {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(
            f,
            "{} is in use by another `vipgran run` ({}): wait for it to finish, or give another folder with -o",
            self.dir.display(),
            self.holder
        )
    }
}

impl std::error::Error for FolderInUse {}

/// Locks the run folder `dir` (created if missing), or says who holds it ([`FolderInUse`]).
pub fn lock_run_folder(dir: &Path) -> Result<RunLock> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let path = dir.join(".lock");
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .with_context(|| format!("cannot open {}", path.display()))?;
    let mut holder = String::new();
    match file.try_lock() {
        Ok(()) => {}
        Err(TryLockError::WouldBlock) => {
            file.read_to_string(&mut holder).ok();
            let who = if holder.trim().is_empty() { "one just starting".into() } else { holder.trim().to_string() };
            return Err(FolderInUse { dir: dir.to_path_buf(), holder: who }.into());
        }
        Err(TryLockError::Error(e)) => bail!("cannot lock {}: {e}", path.display()),
    }
    file.read_to_string(&mut holder).with_context(|| format!("cannot read {}", path.display()))?;
    if !holder.trim().is_empty() {
        eprintln!("{}: taking over the lock of a run that is no longer running ({})", dir.display(), holder.trim());
    }
    let me = format!("pid {} on {}, started {}: {}\n", std::process::id(), host(), now_utc(), command());
    let write = |f: &mut File| -> std::io::Result<()> {
        f.set_len(0)?;
        f.rewind()?;
        f.write_all(me.as_bytes())?;
        f.sync_data()
    };
    write(&mut file).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(RunLock { file })
}

impl Drop for RunLock {
    /// Empties the holder line (the OS lock goes with the file handle).
    fn drop(&mut self) {
        self.file.set_len(0).ok();
    }
}

/// This machine's host name, for the records of who holds or ran what.
pub fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_string())
        .or_else(|_| std::env::var("HOSTNAME"))
        .unwrap_or_else(|_| "an unknown host".into())
}

fn command() -> String {
    std::env::args().collect::<Vec<_>>().join(" ")
}

/// The time now as `YYYY-MM-DD HH:MM:SS UTC`.
fn now_utc() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs()) as i64;
    let (days, s) = (secs.div_euclid(86400), secs.rem_euclid(86400));
    // civil date from days since 1970-01-01 (proleptic Gregorian calendar)
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02} UTC", s / 3600, s / 60 % 60, s % 60)
}
