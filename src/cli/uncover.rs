//! `coverwright uncover`: the uncovering test on a saved design, and its video.

use super::rebuilt::Rebuilt;
use anyhow::{Context, Result};
use coverwright::cloth::Cloth;
use coverwright::cloth::opening::OpenSeam;
use coverwright::cloth::uncover::StuckReason;
use coverwright::cover::CoverKind;
use coverwright::project::{Design, UncoverReport, write_json};
use coverwright::sim::uncover::{PREVIEW_TICKS, run_headless};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A video of the uncovering test to record.
pub(super) struct Video {
    pub(super) out: PathBuf,
    /// Frame size and rate (read only with the renderer).
    #[cfg_attr(not(feature = "gui"), allow(dead_code))]
    pub(super) size: (u32, u32),
    #[cfg_attr(not(feature = "gui"), allow(dead_code))]
    pub(super) fps: u32,
}

/// Reads `WxH`.
pub(super) fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("{text}: expected WxH, like 640x480"))?;
    let side = |s: &str| match s.trim().parse::<u32>() {
        Ok(n) if (16..=4096).contains(&n) => Ok(n),
        _ => Err(format!("{text}: each side must be 16 to 4096 pixels")),
    };
    Ok((side(w)?, side(h)?))
}

/// Runs the uncovering test of `open` on the design in `dir`, writes its report to
/// `report_path` and the opening into the design, and records `video` if asked.
pub(super) fn uncover(
    dir: &Path,
    open: &[OpenSeam],
    max_iterations: Option<usize>,
    report_path: &Path,
    video: Option<&Video>,
) -> Result<()> {
    let rebuilt = Rebuilt::open(dir)?;
    let opening = rebuilt.opening(open)?;
    let mut design = rebuilt.design.clone();
    let (design_path, geometry) = (&rebuilt.design_path, &rebuilt.geometry);
    if let Some(n) = max_iterations {
        design.uncover.max_iterations = n;
    }
    design.opening = open.to_vec();
    if design.cover.kind == CoverKind::Draping {
        println!(
            "a draping cover needs no uncovering test: it comes off through its open bottom -> {}",
            report_path.display()
        );
        let report = UncoverReport::not_needed(opening.length_mm, open);
        return write_json(report_path, &report)
            .with_context(|| format!("{}: cannot write", report_path.display()));
    }
    // The cloth is sewn from the pieces as they will be cut, the opening as hems.
    let (cloth, check) = rebuilt
        .printed_cover()?
        .sew(&opening)
        .with_context(|| format!("{}", design_path.display()))?;
    super::rebuilt::warn_below_floor(&check);
    let started = Instant::now();
    let test = match video {
        Some(video) => record(&rebuilt, cloth, opening, &design, video)?,
        None => {
            run_headless(
                cloth,
                &geometry.guide.mesh,
                opening,
                PREVIEW_TICKS,
                design.uncover,
                design.relax,
            )
            .map_err(|e| anyhow::anyhow!("{}: {e}", design_path.display()))?
            .0
        }
    };
    let ms = started.elapsed().as_secs_f64() * 1000.0;
    let limit = design.uncover.strain_limit(&design.relax);
    let report = UncoverReport::new(&test, open, limit, ms, check);
    write_json(report_path, &report)
        .with_context(|| format!("{}: cannot write", report_path.display()))?;
    design.save(design_path)?;
    let covered = &test.covered_history;
    println!(
        "{}{}: {} iterations ({} ticks, {ms:.0} ms), {:.0} mm open, covered {} -> {} of {} hull vertices -> {}",
        report.verdict,
        report
            .reason
            .map(|r| match r {
                StuckReason::TooSmall => format!(
                    " ({r}: it opens a hole {:.0} mm round; the object's smallest girth is {:.0} \
                     mm, so with the fabric's {:.0}% of stretch the hole must be {:.0} mm round)",
                    report.hole_mm,
                    report.girth_mm,
                    100.0 * design.relax.max_stretch,
                    report.girth_mm / (1.0 + design.relax.max_stretch)
                ),
                _ => format!(" ({r}: make the opening larger)"),
            })
            .unwrap_or_default(),
        report.iterations,
        report.ticks,
        report.opening_length_mm,
        covered.first().unwrap_or(&0),
        covered.last().unwrap_or(&0),
        geometry.guide.mesh.positions.len(),
        report_path.display()
    );
    Ok(())
}

/// Runs the test while recording `video` of it; the same steps as [`run_headless`].
#[cfg(feature = "gui")]
fn record(
    rebuilt: &Rebuilt,
    cloth: Cloth,
    opening: coverwright::cloth::opening::Opening,
    design: &Design,
    video: &Video,
) -> Result<coverwright::cloth::uncover::Uncover> {
    let recording = coverwright::ui::record::Recording {
        model: &rebuilt.model,
        labels: &rebuilt.segmentation.labels,
        test: coverwright::sim::uncover::HeadlessTest {
            cloth,
            guide: &rebuilt.geometry.guide.mesh,
            opening,
            preview_ticks: PREVIEW_TICKS,
            params: design.uncover,
            relaxation: design.relax,
        },
        size: video.size,
    };
    let (test, frames) =
        coverwright::ui::record::record_uncovering(recording, &video.out, video.fps)
            .map_err(anyhow::Error::msg)?;
    println!("recorded {frames} frames -> {}", video.out.display());
    Ok(test)
}

/// Without a renderer there is nothing to record with.
#[cfg(not(feature = "gui"))]
fn record(
    _: &Rebuilt,
    _: Cloth,
    _: coverwright::cloth::opening::Opening,
    _: &Design,
    video: &Video,
) -> Result<coverwright::cloth::uncover::Uncover> {
    anyhow::bail!(
        "{}: this build has no renderer (built without the `gui` feature), so it cannot record",
        video.out.display()
    )
}
