//! `coverwright export`: the pattern of a saved design, laid out and written.

use super::ExportFormat;
use super::layout_cache::{FILE, FileCache};
use super::rebuilt::Rebuilt;
use anyhow::{Context, Result};
use coverwright::pattern::pdf::Paper;
use coverwright::pattern::{self};
use std::path::Path;

/// Writes the pattern as SVG, atomically.
pub(super) fn write_svg(path: &Path, pattern: &pattern::Pattern) -> Result<()> {
    coverwright::atomic::write_atomic(path, pattern::svg::to_svg(pattern).as_bytes())
        .with_context(|| format!("{}: cannot write", path.display()))
}

/// What `export` was asked for.
pub(super) struct ExportOptions {
    pub(super) format: Option<ExportFormat>,
    pub(super) seam_allowance: Option<f64>,
    pub(super) sheet_width: Option<f64>,
    pub(super) smoothing: Option<usize>,
    pub(super) layout: super::LayoutArgs,
    pub(super) paper: Paper,
}

/// Writes the pattern of the design in `dir` to `out`, laid out as `asked`, with the
/// opening last recorded by `uncover` as hems.
pub(super) fn export(dir: &Path, asked: &ExportOptions, out: &Path) -> Result<()> {
    let format = asked.format.or_else(|| ExportFormat::of(out)).with_context(|| {
        format!(
            "{}: cannot tell the format from the extension: name it .svg, .pdf or .dxf, or give --format",
            out.display()
        )
    })?;
    let rebuilt = Rebuilt::open(dir)?;
    let mut options = rebuilt.design.pattern.clone();
    if let Some(mm) = asked.seam_allowance {
        options.seam_allowance_mm = mm;
    }
    if let Some(mm) = asked.sheet_width {
        options.sheet_width_mm = mm;
    }
    if let Some(passes) = asked.smoothing {
        options.smoothing = passes;
    }
    asked.layout.apply(&mut options);
    let mirror = rebuilt.design.segmentation.as_ref().and_then(|s| s.mirror);
    asked
        .layout
        .fold(&mut options, mirror, &rebuilt.design_path)?;
    options.title = rebuilt.design.title();
    let opening = rebuilt.opening(&rebuilt.design.opening)?;
    let patterns = rebuilt.patterns()?;
    let mut saved = FileCache::new(dir);
    let pattern = pattern::build_placed(
        &rebuilt.geometry.target,
        &patterns,
        &rebuilt.seams,
        &opening.edges,
        &options,
        pattern::Placing::Cached(&mut saved),
    )
    .with_context(|| format!("{}", rebuilt.design_path.display()))?;
    let printed = rebuilt.printed(&patterns, &opening, &options)?;
    super::rebuilt::warn_below_floor(&printed.check);
    let pages = match format {
        ExportFormat::Dxf => {
            let bytes = pattern::dxf::to_dxf(&pattern)
                .map_err(anyhow::Error::msg)
                .with_context(|| format!("{}", out.display()))?;
            coverwright::atomic::write_atomic(out, &bytes)
                .with_context(|| format!("{}: cannot write", out.display()))?;
            String::new()
        }
        ExportFormat::Svg => {
            write_svg(out, &pattern)?;
            String::new()
        }
        ExportFormat::Pdf => {
            coverwright::atomic::write_atomic(out, &pattern::pdf::to_pdf(&pattern, asked.paper))
                .with_context(|| format!("{}: cannot write", out.display()))?;
            let (across, down) = pattern::pdf::tiles(pattern.drawing_size(), asked.paper);
            let pages = across * down;
            let plural = if pages == 1 { "" } else { "s" };
            format!(", {pages} page{plural} ({across} x {down})")
        }
    };
    let eased = pattern.seams.iter().filter(|s| s.easing).count();
    let nested = match &pattern.nesting {
        None => "",
        Some(n) if n.sheet_mm.y > pattern.sheet_mm.y => {
            ", the rectangles' layout shorter than the nest"
        }
        Some(n) if n.timed_out => ", nested (the time limit cut the search short)",
        Some(_) => ", nested",
    };
    let again = if !saved.laid_anew {
        format!(" as the last export did ({})", dir.join(FILE).display())
    } else {
        String::new()
    };
    let sheet = if pattern.folded {
        format!(
            "{:.0} mm wide fabric folded to {:.0} mm",
            2.0 * pattern.sheet_mm.x,
            pattern.sheet_mm.x
        )
    } else {
        format!("a {:.0} mm wide sheet", pattern.sheet_mm.x)
    };
    println!(
        "{} pieces on {sheet}{again}, {:.0} mm long (buy {}; {:.0}% used{nested}), {} of {} seams to ease{pages} -> {}",
        pattern.pieces.len(),
        pattern.sheet_mm.y,
        pattern::to_buy(pattern.sheet_mm.y),
        100.0 * pattern.utilisation,
        eased,
        pattern.seams.len(),
        out.display()
    );
    Ok(())
}
