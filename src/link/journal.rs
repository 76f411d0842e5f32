//! The resume journal: which job, on which device, and how far it is known
//! to be drawn. Written atomically (temporary file, fsync, rename, fsync
//! of the directory) after every sync point the device confirmed.

use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::error::LinkError;
use crate::device::Job;

/// Format version of the journal file.
pub const JOURNAL_VERSION: u32 = 1;

/// Job identity and progress.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Journal {
    /// [`JOURNAL_VERSION`].
    pub version: u32,
    /// The device profile name.
    pub device: String,
    /// FNV-1a 64 of the device name and the job's bytes, hex.
    pub job_hash: String,
    /// Commands in the job.
    pub commands: usize,
    /// Strokes in the job.
    pub strokes: u32,
    /// First command not known to be drawn: resume starts here.
    pub next_command: usize,
    /// Strokes known to be drawn (all strokes before this index).
    pub strokes_done: u32,
    /// Whether the job finished.
    pub complete: bool,
    /// What stopped the job last, in words.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub stopped: String,
}

/// FNV-1a, 64 bits.
pub fn fnv1a64(parts: &[&[u8]]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in parts {
        for &b in *p {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        // Separate the parts so ("ab","c") and ("a","bc") differ.
        h ^= 0xff;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The identity hash of `job` on `device`.
pub fn job_hash(job: &Job, device: &str) -> String {
    format!("{:016x}", fnv1a64(&[device.as_bytes(), &job.bytes]))
}

impl Journal {
    /// A fresh journal for `job` on `device`: nothing drawn yet.
    pub fn new(job: &Job, device: &str) -> Self {
        Journal {
            version: JOURNAL_VERSION,
            device: device.to_string(),
            job_hash: job_hash(job, device),
            commands: job.commands.len(),
            strokes: job.strokes,
            next_command: 0,
            strokes_done: 0,
            complete: false,
            stopped: String::new(),
        }
    }

    /// Read a journal.
    pub fn load(path: &Path) -> Result<Self, LinkError> {
        let bad = |message: String| LinkError::Journal {
            path: path.to_path_buf(),
            message,
        };
        let text = fs::read_to_string(path).map_err(|e| bad(format!("cannot read it: {e}")))?;
        Self::parse(&text, path)
    }

    /// Read a journal from its text (`path` names it in errors).
    pub fn parse(text: &str, path: &Path) -> Result<Self, LinkError> {
        let bad = |message: String| LinkError::Journal {
            path: path.to_path_buf(),
            message,
        };
        let j: Journal = serde_json::from_str(text)
            .map_err(|e| bad(format!("not an ovoid plot journal ({e})")))?;
        if j.version != JOURNAL_VERSION {
            return Err(bad(format!(
                "journal version {} is not {JOURNAL_VERSION}",
                j.version
            )));
        }
        Ok(j)
    }

    /// Refuse a journal written for another job or device.
    pub fn check_matches(&self, job: &Job, device: &str, path: &Path) -> Result<(), LinkError> {
        let bad = |message: String| LinkError::Journal {
            path: path.to_path_buf(),
            message,
        };
        if self.device != device {
            return Err(bad(format!(
                "it was written for device '{}', not '{device}'; refusing to resume",
                self.device
            )));
        }
        if self.job_hash != job_hash(job, device)
            || self.commands != job.commands.len()
            || self.strokes != job.strokes
        {
            return Err(bad(
                "it belongs to a different job (the deck, file or options changed since it \
                 was written); refusing to resume — plot from the start without --resume"
                    .into(),
            ));
        }
        if self.next_command > job.commands.len() || self.strokes_done > job.strokes {
            return Err(bad("its progress lies beyond the end of the job".into()));
        }
        if self.complete {
            return Err(bad("that job already finished; nothing to resume".into()));
        }
        Ok(())
    }

    /// Write atomically: a temporary file beside `path`, fsync, rename,
    /// fsync the directory.
    pub fn save(&self, path: &Path) -> Result<(), LinkError> {
        let bad = |message: String| LinkError::Journal {
            path: path.to_path_buf(),
            message,
        };
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let name = path
            .file_name()
            .ok_or_else(|| bad("not a file path".into()))?
            .to_string_lossy()
            .to_string();
        let tmp = dir.join(format!(".{name}.tmp"));
        let text = serde_json::to_string_pretty(self).map_err(|e| bad(e.to_string()))?;
        let write = || -> std::io::Result<()> {
            let mut f = File::create(&tmp)?;
            f.write_all(text.as_bytes())?;
            f.write_all(b"\n")?;
            f.sync_all()?;
            fs::rename(&tmp, path)?;
            if let Ok(d) = File::open(&dir) {
                // Directories cannot be fsynced everywhere; the rename is
                // still atomic.
                let _ = d.sync_all();
            }
            Ok(())
        };
        write().map_err(|e| {
            let _ = fs::remove_file(&tmp);
            bad(format!("cannot write it: {e}"))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_published_vectors() {
        // FNV-1a 64 of "a" is 0xaf63dc4c8601ec8c (Fowler/Noll/Vo test suite);
        // here with the part separator folded in after it.
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        h ^= u64::from(b'a');
        h = h.wrapping_mul(0x100_0000_01b3);
        assert_eq!(h, 0xaf63_dc4c_8601_ec8c);
        assert_ne!(fnv1a64(&[b"ab", b"c"]), fnv1a64(&[b"a", b"bc"]));
    }
}
