//! Writes that never leave a half-written file: write a sibling temporary file, then rename.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename, so a
/// crash or a full disk leaves either the old file or the new one, never a mix.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    Staged::write(path, bytes)?.commit()
}

/// New contents written in full beside their file, not yet in its place: until
/// [`Staged::commit`] renames them over it, the file is untouched, so a crash now leaves it
/// whole. Dropped uncommitted (an error on the way), the temporary file is removed.
#[derive(Debug)]
pub struct Staged {
    path: PathBuf,
    temporary: PathBuf,
}

impl Staged {
    /// Writes `bytes` to a temporary file beside `path` and flushes it to the disk.
    pub fn write(path: &Path, bytes: &[u8]) -> std::io::Result<Staged> {
        let name = path
            .file_name()
            .ok_or_else(|| std::io::Error::other("no file name"))?;
        let staged = Staged {
            path: path.to_path_buf(),
            temporary: path.with_file_name(format!(
                ".{}.tmp{}",
                name.to_string_lossy(),
                std::process::id()
            )),
        };
        let mut file = std::fs::File::create(&staged.temporary)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        Ok(staged)
    }

    /// Where the new contents wait.
    pub fn temporary(&self) -> &Path {
        &self.temporary
    }

    /// Puts the new contents in place, in one rename.
    pub fn commit(self) -> std::io::Result<()> {
        std::fs::rename(&self.temporary, &self.path)
        // On an error the drop removes the temporary file; after the rename there is none.
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.temporary);
    }
}
