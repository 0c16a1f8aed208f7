//! One writer per sequence: the advisory lock on `sequence/.render.lock` and the settings
//! manifest `_render.json` (`schema::render_manifest`).
//!
//! A run first takes the lock exclusively (at once or not at all), compares its settings with
//! the manifest (refusing other settings unless `--overwrite`) and writes the manifest; then,
//! without `--overwrite`, it holds the lock shared for the rest of the run, so that shards of
//! one sequence with the same settings (`--frames` slices of a job array) run side by side while
//! a run with other settings, or with `--overwrite`, fails at once. With `--overwrite` the lock
//! stays exclusive until the run ends.

use std::fs::{File, TryLockError};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use schema::render_manifest::RenderSettings;

use super::RenderCommandError;

/// The lock file's name inside `sequence/`.
pub const LOCK_FILE_NAME: &str = ".render.lock";

/// How long a run waits for another run to finish writing the manifest (the only time the lock
/// is held exclusively by a run without `--overwrite`).
const MANIFEST_WAIT: Duration = Duration::from_secs(2);

/// The lock of a sequence folder, held until dropped.
#[derive(Debug)]
pub struct SequenceLock {
    _file: File,
}

fn busy(path: &Path, detail: &str) -> RenderCommandError {
    RenderCommandError::Sequence(format!(
        "{}: another render is writing this sequence ({detail}); wait for it to finish or \
         render into another dataset root",
        path.display()
    ))
}

fn changed(manifest: &Path, differences: &[&str]) -> RenderCommandError {
    RenderCommandError::Sequence(format!(
        "{} records other settings ({}); pass --overwrite to render over the sequence, or \
         choose another dataset root",
        manifest.display(),
        differences.join(", ")
    ))
}

/// Takes the lock of `dir` and checks or writes the manifest for `settings`.
///
/// # Errors
/// Another run holds the lock incompatibly, the manifest records other settings (without
/// `overwrite`), or a file cannot be read or written.
pub fn acquire(
    dir: &Path,
    settings: &RenderSettings,
    overwrite: bool,
) -> Result<SequenceLock, RenderCommandError> {
    let lock_path = dir.join(LOCK_FILE_NAME);
    let manifest_path = dir.join(RenderSettings::FILE_NAME);
    let io = |path: &PathBuf| {
        let path = path.clone();
        move |source| RenderCommandError::Io { path, source }
    };
    let file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&lock_path)
        .map_err(io(&lock_path))?;
    match file.try_lock() {
        Ok(()) => {
            let existing = RenderSettings::read_if_exists(&manifest_path).map_err(Box::new)?;
            if let Some(existing) = existing {
                let differences = existing.differences(settings);
                if !differences.is_empty() && !overwrite {
                    return Err(changed(&manifest_path, &differences));
                }
            }
            settings.write(&manifest_path).map_err(Box::new)?;
            if overwrite {
                return Ok(SequenceLock { _file: file });
            }
            file.unlock().map_err(io(&lock_path))?;
            shared(file, &lock_path, &manifest_path, settings)
        }
        Err(TryLockError::WouldBlock) => {
            if overwrite {
                return Err(busy(&lock_path, "--overwrite needs the sequence to itself"));
            }
            shared(file, &lock_path, &manifest_path, settings)
        }
        Err(TryLockError::Error(source)) => Err(RenderCommandError::Io {
            path: lock_path,
            source,
        }),
    }
}

/// Holds `file` shared once the manifest (written by whoever holds or held the lock) records
/// `settings`.
fn shared(
    file: File,
    lock_path: &Path,
    manifest_path: &Path,
    settings: &RenderSettings,
) -> Result<SequenceLock, RenderCommandError> {
    let started = Instant::now();
    loop {
        match file.try_lock_shared() {
            Ok(()) => break,
            Err(TryLockError::WouldBlock) if started.elapsed() < MANIFEST_WAIT => {
                std::thread::sleep(Duration::from_millis(20));
            }
            Err(TryLockError::WouldBlock) => {
                return Err(busy(lock_path, "it renders with --overwrite"));
            }
            Err(TryLockError::Error(source)) => {
                return Err(RenderCommandError::Io {
                    path: lock_path.to_path_buf(),
                    source,
                });
            }
        }
    }
    match RenderSettings::read_if_exists(manifest_path).map_err(Box::new)? {
        Some(existing) if existing == *settings => Ok(SequenceLock { _file: file }),
        Some(existing) => Err(busy(
            lock_path,
            &format!(
                "with other settings: {}",
                existing.differences(settings).join(", ")
            ),
        )),
        None => Err(busy(lock_path, "it has not written its manifest")),
    }
}
