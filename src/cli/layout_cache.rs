//! The last layout `export` made, kept beside the design (`layout.json`): exporting the same
//! pattern again (as SVG, then PDF or DXF) lays its pieces out as before, at once, even where
//! the nesting's time limit cut that search short and a new one would end elsewhere.

use coverwright::pattern::{Layout, LayoutCache};
use std::path::{Path, PathBuf};

/// The file's name in the design's folder.
pub(super) const FILE: &str = "layout.json";

/// What the file holds: the key of what was laid out, and the layout.
#[derive(serde::Serialize, serde::Deserialize)]
struct Saved {
    /// [`coverwright::pattern::layout::key`], in hexadecimal (JSON numbers are not exact past
    /// 2^53).
    key: String,
    layout: Layout,
}

/// The design's saved layout, read when the pattern asks for one.
pub(super) struct FileCache {
    path: PathBuf,
    /// Whether the pieces were laid out anew (the pattern gave the cache a new layout): when
    /// not, the saved layout was taken.
    pub(super) laid_anew: bool,
}

impl FileCache {
    /// The cache of the design in `dir`.
    pub(super) fn new(dir: &Path) -> Self {
        FileCache {
            path: dir.join(FILE),
            laid_anew: false,
        }
    }
}

impl LayoutCache for FileCache {
    fn get(&mut self, key: u64) -> Option<Layout> {
        let text = std::fs::read_to_string(&self.path).ok()?;
        let saved: Saved = match serde_json::from_str(&text) {
            Ok(saved) => saved,
            Err(e) => {
                eprintln!(
                    "warning: {}: not a saved layout ({e}); laying the pieces out anew",
                    self.path.display()
                );
                return None;
            }
        };
        (saved.key == format!("{key:016x}")).then_some(saved.layout)
    }

    fn put(&mut self, key: u64, layout: &Layout) {
        self.laid_anew = true;
        let saved = Saved {
            key: format!("{key:016x}"),
            layout: layout.clone(),
        };
        let written = serde_json::to_vec_pretty(&saved)
            .map_err(std::io::Error::other)
            .and_then(|bytes| coverwright::atomic::write_atomic(&self.path, &bytes));
        // The pattern is made all the same: only the next export will search again.
        if let Err(e) = written {
            eprintln!(
                "warning: {}: cannot keep the layout: {e}",
                self.path.display()
            );
        }
    }
}
