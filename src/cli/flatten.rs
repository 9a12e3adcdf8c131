//! `coverwright flatten`: one patch mesh flattened on its own, with its report.

use anyhow::{Context, Result};
use coverwright::flatten::{FlattenOptions, Method, flatten};
use coverwright::mesh::io::{self, write_pattern_obj};
use coverwright::project::write_json;
use std::path::Path;

/// Flattens the patch mesh at `path` with `options`, writes its pattern to `out` (and its
/// report to `report`), and prints the report in one line.
pub(super) fn flatten_one(
    path: &Path,
    options: &FlattenOptions,
    out: &Path,
    report: Option<&Path>,
) -> Result<()> {
    let mesh = io::load_obj_exact(path)?;
    let flat = flatten(&mesh, options).map_err(|e| {
        // Exporters often split vertices at texture seams: say so, it is the likely cause.
        let mut seen = std::collections::HashSet::new();
        let copies = mesh
            .positions
            .iter()
            .filter(|p| !seen.insert(p.to_array().map(f32::to_bits)))
            .count();
        let hint = if copies > 0 {
            format!(" ({copies} vertices repeat an earlier one's position: weld them first)")
        } else {
            String::new()
        };
        anyhow::anyhow!("{}: {e}{hint}", path.display())
    })?;
    write_pattern_obj(out, &flat.uv, &mesh.faces)
        .with_context(|| format!("{}: cannot write", out.display()))?;
    if let Some(report_path) = report {
        write_json(report_path, &flat.report)
            .with_context(|| format!("{}: cannot write", report_path.display()))?;
    }
    let r = &flat.report;
    println!(
        "{}: {} vertices, min 2D/3D edge ratio {:.4} (floor {}), {} shortened edges, area ratio {:.4}, L2 stretch {:.4}, {} flipped, {} overlaps, {} iterations, {:.1} ms -> {}",
        match r.method {
            Method::ShrinkFree => "shrink-free",
            Method::Lscm => "lscm",
        },
        r.vertices,
        r.min_ratio,
        r.floor,
        r.shortened_edges,
        r.area_ratio,
        r.l2_stretch,
        r.flipped,
        r.overlaps,
        r.iterations,
        r.ms,
        out.display()
    );
    if r.too_curved() {
        eprintln!(
            "warning: {}: too curved to flatten well: an edge stretches {:.2}x its length (limit {:.2}x), so the cloth bunches into big wrinkles; cut the patch in two",
            path.display(),
            r.max_ratio,
            r.stretch_limit
        );
    }
    Ok(())
}
