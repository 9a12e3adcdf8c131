//! `coverwright pull`: the object of a saved design pulled out by hand along a straight line,
//! the cover held, and its video.

use super::rebuilt::Rebuilt;
use super::uncover::Video;
use anyhow::{Context, Result};
use coverwright::cloth::opening::OpenSeam;
use coverwright::cloth::pull_out::{Holds, PullOut, PullParams};
use coverwright::project::{PullReport, write_json};
use coverwright::sim::pull::{HeadlessPull, run_headless};
use coverwright::sim::uncover::PREVIEW_TICKS;
use glam::Vec3;
use std::path::Path;
use std::time::Instant;

/// Reads a hold: `auto`, or a cover vertex number.
pub(super) fn parse_hold(text: &str) -> Result<Option<u32>, String> {
    match text.trim() {
        "auto" => Ok(None),
        v => v.parse::<u32>().map(Some).map_err(|_| {
            format!("{text}: a hold is `auto` or a cover vertex number (as the window shows it)")
        }),
    }
}

/// What `pull` is asked.
pub(super) struct Ask<'a> {
    /// The seams to open.
    pub(super) open: &'a [OpenSeam],
    /// Which way, a unit vector in model axes.
    pub(super) direction: Vec3,
    /// How far (mm); `None`: twice the cover's size.
    pub(super) distance: Option<f32>,
    /// Cover vertices to hold the cloth at (none: `auto`).
    pub(super) holds: Vec<u32>,
}

/// Pulls the object of the design in `dir` out through `ask.open`, writes the report to
/// `report_path`, and records `video` if asked.
pub(super) fn pull(dir: &Path, ask: &Ask, report_path: &Path, video: Option<&Video>) -> Result<()> {
    let rebuilt = Rebuilt::open(dir)?;
    let opening = rebuilt.opening(ask.open)?;
    let (design, design_path) = (&rebuilt.design, &rebuilt.design_path);
    let (cloth, check) = rebuilt
        .printed_cover()?
        .sew(&opening)
        .with_context(|| format!("{}", design_path.display()))?;
    super::rebuilt::warn_below_floor(&check);
    let guide = &rebuilt.geometry.guide.mesh;
    let size = coverwright::mesh::Aabb::of(&rebuilt.geometry.target.positions)
        .map_or(100.0, |b| b.diagonal());
    let distance = ask.distance.unwrap_or(2.0 * size);
    let holds = if ask.holds.is_empty() {
        Holds::Auto
    } else {
        Holds::At(ask.holds.clone())
    };
    let headless = HeadlessPull {
        cloth,
        guide,
        opening,
        preview_ticks: PREVIEW_TICKS,
        holds,
        target: ask.direction * distance,
        params: PullParams::default(),
        test: design.uncover,
        relaxation: design.relax,
    };
    let started = Instant::now();
    let pulled = match video {
        Some(video) => record(&rebuilt, headless, video),
        None => run_headless(headless).map(|(pull, _)| pull),
    }
    .map_err(|e| anyhow::anyhow!("{}: {e}", design_path.display()))?;
    let report = PullReport {
        came_out: pulled.is_out(),
        out_at_mm: pulled.out_at_mm,
        pulled_mm: pulled.offset.length(),
        distance_mm: distance,
        direction: ask.direction.to_array(),
        largest_strain: pulled.largest_strain,
        judged_strain: pulled.judged_strain,
        strain_limit: design.uncover.strain_limit(&design.relax),
        blocked_by_hand: !pulled.is_out() && pulled.blocked_by_hand,
        ticks: pulled.ticks,
        covered: pulled.covered,
        holds: pulled.hold_centres.clone(),
        opening: ask.open.to_vec(),
        hole_mm: pulled.hole_mm,
        girth_mm: pulled.girth_mm,
        ms: started.elapsed().as_secs_f64() * 1000.0,
    };
    write_json(report_path, &report)
        .with_context(|| format!("{}: cannot write", report_path.display()))?;
    let strain = format!(
        "strain up to {:.1}% of the {:.1}% the fabric gives, {:.1}% at the most stretched edge",
        100.0 * report.judged_strain,
        100.0 * report.strain_limit,
        100.0 * report.largest_strain
    );
    let outcome = match report.out_at_mm {
        Some(mm) => format!("comes out by hand after {mm:.0} mm, {strain}"),
        None if report.blocked_by_hand => format!(
            "held back by the hand after {:.0} mm: the object would push into the cloth held \
             (pull the other way, or hold the cover elsewhere with --hold)",
            report.pulled_mm
        ),
        None if report.pulled_mm < distance => format!(
            "held back: the cloth stops the object after {:.0} mm of {distance:.0} ({strain}; \
             {} of {} hull vertices still covered): make the opening larger",
            report.pulled_mm,
            report.covered,
            pulled.ray_count()
        ),
        None => format!(
            "still covered after the whole {distance:.0} mm ({strain}; {} of {} hull vertices \
             covered): pull farther",
            report.covered,
            pulled.ray_count()
        ),
    };
    println!(
        "{outcome}, {} ticks ({:.0} ms) -> {}",
        report.ticks,
        report.ms,
        report_path.display()
    );
    Ok(())
}

/// Runs the pull while recording `video` of it; the same steps as [`run_headless`].
#[cfg(feature = "gui")]
fn record(rebuilt: &Rebuilt, pull: HeadlessPull, video: &Video) -> Result<PullOut, String> {
    let recording = coverwright::ui::record::PullRecording {
        model: &rebuilt.model,
        labels: &rebuilt.segmentation.labels,
        pull,
        size: video.size,
    };
    let (pulled, frames) = coverwright::ui::record::record_pull(recording, &video.out, video.fps)?;
    println!("recorded {frames} frames -> {}", video.out.display());
    Ok(pulled)
}

/// Without a renderer there is nothing to record with.
#[cfg(not(feature = "gui"))]
fn record(_: &Rebuilt, _: HeadlessPull, video: &Video) -> Result<PullOut, String> {
    Err(format!(
        "{}: this build has no renderer (built without the `gui` feature), so it cannot record",
        video.out.display()
    ))
}
