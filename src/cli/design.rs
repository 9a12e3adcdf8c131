//! `coverwright design`: a model to a whole design (cover, patches, patterns, report).

use super::export::write_svg;
use anyhow::{Context, Result, bail};
use coverwright::cover::{self, CoverKind, CoverParams};
use coverwright::flatten::split::split_curved;
use coverwright::flatten::{FlattenOptions, Patterns, flatten_patches};
use coverwright::mesh::TriMesh;
use coverwright::mesh::io::{self, LoadOptions, units, write_obj, write_pattern_obj};
use coverwright::pattern::{self, PatternOptions};
use coverwright::project::{
    CoverReport, Design, ModelReport, PatchReport, PatternReport, Report, SavedSegmentation,
    SeamReport, write_json,
};
use coverwright::segment::symmetry::{find_mirror, symmetrize};
use coverwright::segment::{
    self,
    auto::{AutoOptions, auto_segment},
};
use std::path::Path;
use std::time::Instant;

/// What the user chose for a design.
pub(super) struct Choices {
    pub(super) params: CoverParams,
    pub(super) auto: AutoOptions,
    /// `None` for no symmetry, `Some(None)` for the best mirror plane, `Some(Some(axis))` for
    /// the plane normal to that axis.
    pub(super) symmetry: Option<Option<usize>>,
    pub(super) flatten: FlattenOptions,
    /// Cut the patches too curved to flatten well (`--split-curved`).
    pub(super) split_curved: bool,
    /// How the pattern is drawn and laid out.
    pub(super) pattern: PatternOptions,
    /// The sheet width was asked for: a piece wider than it is an error, not a wider sheet.
    pub(super) sheet_fixed: bool,
    /// Cut the mirror pairs on folded fabric (`--fold-pairs on`).
    pub(super) fold_pairs: bool,
}

/// Designs a cover for the model at `path` as `choices` say and writes every file of it to
/// `out`: meshes, patterns, the document, the report and the pattern SVG.
pub(super) fn design(path: &Path, opts: &LoadOptions, choices: &Choices, out: &Path) -> Result<()> {
    let Choices {
        params,
        auto,
        symmetry,
        flatten: flatten_options,
        ..
    } = choices;
    if choices.fold_pairs && symmetry.is_none() {
        return Err(super::no_mirror_to_fold(path));
    }
    let started = Instant::now();
    let model = io::load(path, opts)?;
    let load_ms = started.elapsed().as_secs_f64() * 1000.0;
    let warn = || {
        for warning in [
            units::unit_warning(&model, opts.unit),
            cover::play_warning(&model.points, params.play_mm),
        ]
        .into_iter()
        .flatten()
        {
            eprintln!("warning: {}: {warning}", path.display());
        }
    };
    let built = cover::build(&model.points, params);
    // A cover refused for crossing itself may come of a wrong unit: say so first. Other
    // refusals (a flat model, say) stay one line.
    if matches!(built, Ok(_) | Err(cover::CoverError::SelfCrossing { .. })) {
        warn();
    }
    let mut geometry = built.with_context(|| format!("{}", path.display()))?;
    geometry.timings.load = load_ms;
    let started = Instant::now();
    let segmentation =
        auto_segment(&geometry.target, auto).with_context(|| format!("{}", path.display()))?;
    let mirror = match *symmetry {
        None => None,
        Some(axis) => Some(find_mirror(&geometry.hull.mesh, axis).ok_or_else(|| {
            anyhow::anyhow!(
                "{}: the model has no mirror plane there (within 1% of its size)",
                path.display()
            )
        })?),
    };
    let mut segmentation = match &mirror {
        Some(mirror) => symmetrize(&geometry.target, &segmentation, mirror),
        None => segmentation,
    };
    if choices.split_curved {
        let split = split_curved(&geometry.target, &segmentation, flatten_options)
            .with_context(|| format!("{}", path.display()))?;
        for cut in &split.cuts {
            let before = if cut.before.is_finite() {
                format!("an edge stretched {:.2}x", cut.before)
            } else {
                "its pattern folded over itself".to_string()
            };
            println!(
                "split patch {} ({before}): piece {} cut off, at most {:.2}x now",
                cut.patch.0, cut.piece.0, cut.after
            );
        }
        // A cut on one side is made on the other side too: the mirror copies the first side.
        segmentation = match &mirror {
            Some(mirror) => symmetrize(&geometry.target, &split.segmentation, mirror),
            None => split.segmentation,
        };
    }
    geometry.timings.segment = started.elapsed().as_secs_f64() * 1000.0;
    let seams = segment::seams(&geometry.target, &segmentation);
    let started = Instant::now();
    let patterns = flatten_patches(&geometry.target, &segmentation, flatten_options)
        .with_context(|| format!("{}", path.display()))?;
    geometry.timings.flatten = started.elapsed().as_secs_f64() * 1000.0;
    warn_too_curved(path, &patterns, choices.split_curved);
    let mut pattern_options = choices.pattern.clone();
    pattern_options.fold_pairs = mirror.filter(|_| choices.fold_pairs);
    let asked = pattern_options.sheet_width_mm;
    let make = |options: &PatternOptions| {
        pattern::build(
            &geometry.target,
            &patterns,
            &seams,
            &Default::default(),
            options,
        )
    };
    let pattern = if choices.sheet_fixed {
        make(&pattern_options)
    } else {
        pattern::on_a_wide_enough_sheet(&mut pattern_options, make)
    }
    .with_context(|| format!("{}", path.display()))?;
    if pattern_options.sheet_width_mm > asked {
        eprintln!(
            "warning: {}: pieces are wider than a {asked:.0} mm sheet, so they are laid out on a {:.0} mm one (join widths of fabric to cut them, or choose the sheet with --sheet-width)",
            path.display(),
            pattern_options.sheet_width_mm
        );
    }
    // Everything is computed: only now is anything written, so a design refused above
    // leaves the folder as it was.
    std::fs::create_dir_all(out.join("patches"))
        .with_context(|| format!("{}: cannot create the output folder", out.display()))?;
    let write_mesh = |name: &str, mesh: &TriMesh| {
        let file = out.join(name);
        write_obj(&file, mesh).with_context(|| format!("{}: cannot write", file.display()))
    };
    write_mesh("hull.obj", &geometry.guide.mesh)?;
    write_mesh("cover.obj", &geometry.target)?;
    write_svg(&out.join("pattern.svg"), &pattern)?;
    let mut patch_reports = Vec::with_capacity(patterns.patches.len());
    for (patch, mesh, flat) in patterns.each() {
        write_mesh(&format!("patches/patch-{}.obj", patch.id.0), mesh)?;
        let flat_file = out.join(format!("patches/patch-{}.flat.obj", patch.id.0));
        write_pattern_obj(&flat_file, &flat.uv, &mesh.faces)
            .with_context(|| format!("{}: cannot write", flat_file.display()))?;
        patch_reports.push(PatchReport {
            flatten: Some(flat.report.clone()),
            ..PatchReport::from(patch)
        });
    }
    let design = Design {
        model: Some(path.to_path_buf()),
        load: *opts,
        cover: params.clone(),
        segmentation: Some(SavedSegmentation {
            auto: Some(auto.clone()),
            mirror,
            labels: segmentation.labels.clone(),
        }),
        flatten: *flatten_options,
        pattern: pattern_options.clone(),
        ..Design::default()
    };
    design.save(&out.join("design.json"))?;
    let report = Report {
        model: ModelReport::new(path, &model),
        cover: CoverReport::new(&geometry, params),
        seams: seams.iter().map(SeamReport::from).collect(),
        patches: patch_reports,
        pattern: Some(PatternReport::new(&pattern, &pattern_options)),
        timings_ms: geometry.timings,
    };
    let report_path = out.join("report.json");
    write_json(&report_path, &report)
        .with_context(|| format!("{}: cannot write", report_path.display()))?;
    let c = &report.cover;
    let worst = report
        .patches
        .iter()
        .filter_map(|p| p.flatten.as_ref())
        .map(|f| f.min_ratio)
        .fold(f64::INFINITY, f64::min);
    println!(
        "{} cover: {} vertices, {} triangles, min angle {:.1} deg, edge CV {:.3}, hull distance {:.3} mm, {} patches (smallest 2D/3D edge ratio {worst:.3}), {} seams -> {}",
        match params.kind {
            CoverKind::Wrapping => "wrapping",
            CoverKind::Draping => "draping",
        },
        c.vertices,
        c.triangles,
        c.min_angle_deg,
        c.edge_length_cv,
        c.max_hull_distance_mm,
        report.patches.len(),
        report.seams.len(),
        out.display()
    );
    if c.vertices == 0 {
        bail!("no cover was produced");
    }
    Ok(())
}

/// Warns, naming them, about the patches too curved to flatten well.
fn warn_too_curved(path: &Path, patterns: &Patterns, split: bool) {
    let curved: Vec<String> = patterns
        .each()
        .filter(|(_, _, flat)| flat.report.too_curved())
        .map(|(patch, _, flat)| format!("{} ({:.2}x)", patch.id.0, flat.report.max_ratio))
        .collect();
    if let Some(first) = patterns.flats.first().filter(|_| !curved.is_empty()) {
        eprintln!(
            "warning: {}: patch(es) {} too curved to flatten well: an edge stretches past {:.2}x its length, so the cloth there bunches into big wrinkles ({})",
            path.display(),
            curved.join(", "),
            first.report.stretch_limit,
            if split {
                "no cut through them helped, or they took the most cuts a patch may"
            } else {
                "cut them in two with --split-curved, or draw a seam through them"
            }
        );
    }
}
