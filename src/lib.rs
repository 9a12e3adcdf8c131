//! Coverwright designs sewable fabric covers for 3D objects, after Igarashi et al.,
//! "Interactive Cover Design Considering Physical Constraints".
//!
//! The pipeline, one module per stage, each a plain function on plain data:
//! - [`mesh`]: triangle meshes, model loading (OBJ, STL, PLY, glTF/GLB, XYZ), the demo model;
//! - [`cover`]: the convex hull (wrapping or draping), its resampling G and the target cover C0;
//! - [`segment`]: cloth patches and seams, automatic segmentation by planar proxies;
//! - [`flatten`]: each patch laid flat, shrink-free (no 2D edge shorter than its 3D edge);
//! - [`cloth`]: the sewn cover as cloth, relaxed toward its pattern outside the hull;
//! - [`project`]: the saved design document and the report of a run;
//! - [`document`]: the design being edited: undo, redo, save, autosave;
//! - [`pipeline`]: the designer's steps and what is stale after an upstream change;
//! - [`sim`]: the Bevy ECS side without a renderer: background flattening, the relaxing cloth,
//!   the uncovering test;
//! - [`video`]: videos of the uncovering test (GIF, MP4 through ffmpeg, PNG frames);
//! - `ui` (feature `gui`): the window, the 3D view and the panels.

pub mod atomic;
pub mod cloth;
pub mod cover;
pub mod document;
pub mod flatten;
pub mod mesh;
pub mod pattern;
pub mod pipeline;
pub mod project;
pub mod segment;
pub mod sim;
#[cfg(feature = "gui")]
pub mod ui;
pub mod video;
