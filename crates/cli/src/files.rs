//! Every file the command line writes goes through here: it is written to a temporary file
//! beside its target, and renamed over the target only when it is complete. An interrupt, a
//! full disk or a failed computation never leaves half a file or destroys the old one; two
//! writers of one target leave one whole file (the last to finish), never a mixture.
//!
//! A target that is a symbolic link is written through (the link stays), one that is a
//! device or a pipe is written directly, and a replaced file keeps its permissions; a
//! read-only one is refused. (A hard link to the old file keeps the old content.)
//!
//! A command *stages* its outputs before it computes anything — which also checks that they
//! can be written — writes them as it goes, and its caller commits them all at the end (or
//! drops them, which removes the temporary files).

use crate::Failure;
use std::fs::File;
use std::io::{BufWriter, Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

/// The temporary files alive in this process, removed by the interrupt handler.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// How many outputs are synced to the disk at once, one thread each.
const SYNCED_TOGETHER: usize = 32;

/// Distinguishes the temporary files of one process.
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Removes every temporary file still alive (on an interrupt, before the process exits).
pub fn remove_temporaries() {
    if let Ok(live) = LIVE.lock() {
        for path in live.iter() {
            let _ = std::fs::remove_file(path);
        }
    }
}

fn forget(path: &Path) {
    if let Ok(mut live) = LIVE.lock() {
        live.retain(|p| p != path);
    }
}

/// One output being written: to a temporary file beside its target (None for a device or a
/// pipe, written directly), with the permissions of the file it replaces.
struct Staged {
    target: PathBuf,
    temp: Option<PathBuf>,
    mode: Option<std::fs::Permissions>,
    file: BufWriter<File>,
}

/// A handle to a staged output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FileId(usize);

/// The outputs of a command (or of a whole job or `reproduce`), committed together.
#[derive(Default)]
pub struct Files {
    staged: Vec<Option<Staged>>,
    /// For outputs staged only to check them ([`Files::checking`]): the temporary file made
    /// in each folder, which the other outputs there share instead of making their own.
    probes: Option<Vec<(PathBuf, File)>>,
}

impl Files {
    pub fn new() -> Files {
        Files::default()
    }

    /// Outputs staged only to check that they can be written, never committed: each folder
    /// is probed with one temporary file, however many outputs go there.
    pub fn checking() -> Files {
        Files {
            staged: Vec::new(),
            probes: Some(Vec::new()),
        }
    }

    /// Creates the temporary file for `target` now, so that a missing or read-only folder, or
    /// a target that is a folder, is an error before any work is done. `option` names the
    /// option that gave the path, for the message.
    pub fn stage(&mut self, target: &Path, option: &str) -> Result<FileId, Failure> {
        let fail = |why: String| {
            Failure::input(format!("{option} {}: {why}", target.display())).at(option)
        };
        if target.file_name().is_none() {
            return Err(fail("not a file name".into()));
        }
        if target.is_dir() {
            return Err(fail("is a folder".into()));
        }
        if self.position(target).is_some() {
            return Err(fail("is written twice by this run".into()));
        }
        if let Ok(canonical) = target.canonicalize()
            && crate::commands::specs_read().contains(&canonical)
        {
            return Err(fail("is the spec this run reads".into()));
        }
        // A symbolic link is followed: its target is the file written, the link stays.
        let resolved = match std::fs::symlink_metadata(target) {
            Ok(m) if m.file_type().is_symlink() => target
                .canonicalize()
                .map_err(|e| fail(format!("is a link that cannot be followed: {e}")))?,
            _ => target.to_path_buf(),
        };
        let existing = std::fs::metadata(&resolved).ok();
        if let Some(m) = &existing {
            if m.permissions().readonly() {
                return Err(fail("is read-only".into()));
            }
            // A device, a pipe or a socket is written as it is: there is nothing to keep
            // whole, and renaming over it would replace it with a file.
            if !m.is_file() {
                let file = std::fs::OpenOptions::new()
                    .write(true)
                    .open(&resolved)
                    .map_err(|e| fail(format!("cannot be written: {e}")))?;
                self.staged.push(Some(Staged {
                    target: target.to_path_buf(),
                    temp: None,
                    mode: None,
                    file: BufWriter::new(file),
                }));
                return Ok(FileId(self.staged.len() - 1));
            }
        }
        let folder = match resolved.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if !folder.is_dir() {
            return Err(fail(format!(
                "the folder {} does not exist",
                folder.display()
            )));
        }
        if let Some((_, probe)) = self
            .probes
            .as_ref()
            .and_then(|probes| probes.iter().find(|(f, _)| *f == folder))
        {
            let file = probe
                .try_clone()
                .map_err(|e| fail(format!("cannot be written: {e}")))?;
            self.staged.push(Some(Staged {
                target: resolved,
                temp: None,
                mode: None,
                file: BufWriter::new(file),
            }));
            return Ok(FileId(self.staged.len() - 1));
        }
        let name = resolved.file_name().unwrap_or_default();
        let temp = folder.join(format!(
            ".{}.{}-{}.tmp",
            name.to_string_lossy(),
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        let file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create_new(true)
            .open(&temp)
            .map_err(|e| fail(format!("cannot be written: {e}")))?;
        if let Ok(mut live) = LIVE.lock() {
            live.push(temp.clone());
        }
        if let Some(probes) = &mut self.probes
            && let Ok(shared) = file.try_clone()
        {
            probes.push((folder, shared));
        }
        self.staged.push(Some(Staged {
            target: resolved,
            temp: Some(temp),
            mode: existing.map(|m| m.permissions()),
            file: BufWriter::new(file),
        }));
        Ok(FileId(self.staged.len() - 1))
    }

    fn position(&self, target: &Path) -> Option<usize> {
        self.staged
            .iter()
            .position(|s| s.as_ref().is_some_and(|s| s.target == target))
    }

    fn get(&mut self, id: FileId) -> &mut Staged {
        self.staged[id.0]
            .as_mut()
            .expect("a staged file is written only before it is committed")
    }

    /// Where the output `id` will be.
    pub fn target(&self, id: FileId) -> &Path {
        &self.staged[id.0].as_ref().expect("staged").target
    }

    /// The writer of output `id`; errors name the target.
    pub fn writer(&mut self, id: FileId) -> TargetWriter<'_> {
        let staged = self.get(id);
        TargetWriter {
            target: &staged.target,
            file: &mut staged.file,
        }
    }

    /// Writes all of `bytes` to output `id`.
    pub fn write(&mut self, id: FileId, bytes: &[u8]) -> Result<(), Failure> {
        let mut w = self.writer(id);
        w.write_all(bytes).map_err(|e| w.failure(e))
    }

    /// What has been written so far to the output for `target` (staged by this run), for a
    /// caller that reads its own outputs back before they are committed.
    pub fn read_staged(&mut self, target: &Path) -> Option<Vec<u8>> {
        let k = self.position(target)?;
        let staged = self.staged[k].as_mut()?;
        staged.file.flush().ok()?;
        let file = staged.file.get_mut();
        file.rewind().ok()?;
        let mut bytes = Vec::new();
        file.read_to_end(&mut bytes).ok()?;
        file.seek(std::io::SeekFrom::End(0)).ok()?;
        Some(bytes)
    }

    /// Completes every staged output: flushed, synced and renamed over its target. If one
    /// cannot be written to the disk, none is renamed; a later failure to rename stops there
    /// (those before it are in place).
    pub fn commit(&mut self) -> Result<(), Failure> {
        // The files go to the disk together, each on a thread of its own: the file system
        // commits its journal once for many of them instead of once per file.
        let mut synced = Vec::new();
        let mut live: Vec<&mut Staged> = self.staged.iter_mut().flatten().collect();
        for chunk in live.chunks_mut(SYNCED_TOGETHER) {
            std::thread::scope(|scope| {
                let syncs: Vec<_> = chunk
                    .iter_mut()
                    .map(|staged| {
                        scope.spawn(move || {
                            staged.file.flush()?;
                            match staged.temp {
                                Some(_) => staged.file.get_ref().sync_all(),
                                None => Ok(()),
                            }
                        })
                    })
                    .collect();
                synced.extend(syncs.into_iter().map(|sync| {
                    sync.join()
                        .unwrap_or_else(|_| Err(std::io::Error::other("the writer panicked")))
                }));
            });
        }
        let live = self.staged.iter().flatten().map(|staged| &staged.target);
        if let Some((target, Err(e))) = live.zip(synced).find(|(_, done)| done.is_err()) {
            // Dropping the outputs removes their temporary files.
            let message = format!("cannot write {}: {e}", target.display());
            drop(std::mem::take(&mut self.staged));
            return Err(Failure::runtime(message));
        }
        for slot in &mut self.staged {
            let Some(staged) = slot.take() else {
                continue;
            };
            let Some(temp) = &staged.temp else {
                continue;
            };
            let done = match &staged.mode {
                Some(mode) => std::fs::set_permissions(temp, mode.clone()),
                None => Ok(()),
            }
            .and_then(|_| std::fs::rename(temp, &staged.target));
            if let Err(e) = done {
                let _ = std::fs::remove_file(temp);
                forget(temp);
                return Err(Failure::runtime(format!(
                    "cannot write {}: {e}",
                    staged.target.display()
                )));
            }
            forget(temp);
        }
        self.staged.clear();
        Ok(())
    }

    /// Whether anything is staged.
    pub fn is_empty(&self) -> bool {
        self.staged.iter().all(Option::is_none)
    }
}

impl Drop for Files {
    /// Outputs never committed are removed: the targets keep their old content.
    fn drop(&mut self) {
        for staged in self.staged.iter_mut().filter_map(Option::take) {
            drop(staged.file);
            if let Some(temp) = &staged.temp {
                let _ = std::fs::remove_file(temp);
                forget(temp);
            }
        }
    }
}

/// A writer into a staged output that knows its target's name for messages.
pub struct TargetWriter<'a> {
    target: &'a Path,
    file: &'a mut BufWriter<File>,
}

impl TargetWriter<'_> {
    /// The failure to report for a write error.
    pub fn failure(&self, e: std::io::Error) -> Failure {
        Failure::runtime(format!("cannot write {}: {e}", self.target.display()))
    }
}

impl Write for TargetWriter<'_> {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        self.file.write(bytes)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}
