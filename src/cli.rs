//! Command-line arguments and the subcommands behind them.

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use coverwright::cloth::Cloth;
use coverwright::cloth::opening::{OpenSeam, Opening};
use coverwright::cloth::uncover::StuckReason;
use coverwright::cover::{self, CoverKind, CoverParams};
use coverwright::flatten::{FlattenOptions, Method, PAPER_MIN_RATIO, flatten, flatten_patches};
use coverwright::mesh::TriMesh;
use coverwright::mesh::io::{self, LoadOptions, Unit, UpAxis, units, write_obj, write_pattern_obj};
use coverwright::pattern::pdf::Paper;
use coverwright::pattern::{self, PatternOptions};
use coverwright::project::{
    CoverReport, Design, ModelReport, PatchReport, PatternReport, Report, SavedSegmentation,
    SeamReport, UncoverReport, write_json,
};
use coverwright::segment::symmetry::{find_mirror, symmetrize};
use coverwright::segment::{
    self,
    auto::{AutoOptions, auto_segment},
};
use coverwright::sim::uncover::{PREVIEW_TICKS, run_headless};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Design sewable fabric covers for 3D objects. Without a subcommand, opens the designer window.
#[derive(Parser, Debug)]
#[command(version, about)]
pub struct Args {
    #[command(subcommand)]
    command: Option<Command>,
    /// Window options (used when no subcommand is given).
    #[command(flatten)]
    window: WindowArgs,
}

/// Options of the designer window.
#[derive(clap::Args, Debug)]
pub struct WindowArgs {
    /// A model to open instead of the built-in demo camera.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Start on the built-in demo camera (what the window does without `--model`).
    #[arg(long, conflicts_with = "model")]
    pub demo: bool,
    /// Save a screenshot of the window to this PNG file, then quit.
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Frames to render before the screenshot is taken.
    #[arg(long, default_value_t = 90)]
    pub frames: u32,
    /// The cover to start with.
    #[arg(long, value_enum, default_value_t = CoverKind::Wrapping)]
    pub cover: CoverKind,
    /// Open the 2D pattern view at start.
    #[arg(long)]
    pub pattern: bool,
    /// How to flatten the patches at start.
    #[command(flatten)]
    flatten: FlattenArgs,
    /// Show the sewn cover relaxing (the preview) at start.
    #[arg(long)]
    pub preview: bool,
    /// Seams of the first patches to leave open, `SEAM` or `SEAM:F` (repeatable).
    #[arg(long = "open", value_name = "SEAM[:F]")]
    pub open: Vec<OpenSeam>,
    /// Run the uncovering test at start (with a screenshot: taken at its verdict).
    #[arg(long, requires = "open")]
    pub uncover: bool,
    /// Open the pattern view as it prints at start.
    #[arg(long)]
    pub printed: bool,
    /// A saved design (`.cover.json`, or the `design.json` that `design` writes) to open.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["model", "demo"])]
    pub design: Option<PathBuf>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Print a model's format, point and triangle counts and bounding box.
    Info {
        /// The model file (OBJ, STL, PLY, glTF/GLB, XYZ).
        model: PathBuf,
        #[command(flatten)]
        load: LoadArgs,
    },
    /// Build the cover of a model, cut it into patches and flatten them: writes hull.obj,
    /// cover.obj, patches/, design.json and report.json.
    Design {
        /// The model file (OBJ, STL, PLY, glTF/GLB, XYZ).
        model: PathBuf,
        #[command(flatten)]
        load: LoadArgs,
        /// Wrapping (encloses the object) or draping (open bottom).
        #[arg(long, value_enum, default_value_t = CoverKind::Wrapping)]
        cover: CoverKind,
        /// Vertices of the resampled hull, 200 to 20000.
        #[arg(long, default_value_t = 1000)]
        vertices: usize,
        /// How far the cover stands off the hull, in millimetres.
        #[arg(long, default_value_t = 2.0)]
        play: f32,
        /// Patches of the automatic segmentation (default 6 wrapping, 5 draping).
        #[arg(long)]
        patches: Option<usize>,
        /// Seed of the automatic segmentation: another seed, another result.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Make the patches mirror-symmetric across the model's mirror plane (found among the
        /// x, y and z planes through its middle).
        #[arg(long)]
        symmetric: bool,
        /// Make the patches mirror-symmetric across the plane normal to this axis.
        #[arg(long, value_enum, conflicts_with = "symmetric")]
        mirror: Option<Axis>,
        #[command(flatten)]
        flatten: FlattenArgs,
        /// The pattern's seam allowance: the cut line this far outside the stitch line (mm).
        #[arg(long, default_value_t = 10.0)]
        seam_allowance: f64,
        /// Passes of outline smoothing for the pattern (0: outlines follow the mesh edges).
        #[arg(long, default_value_t = 8)]
        smoothing: usize,
        /// The width of the fabric the pieces are laid out on (mm). Without it, 1400 mm,
        /// widened (with a warning) to the widest piece of a large object.
        #[arg(long)]
        sheet_width: Option<f64>,
        /// Output folder (created if missing).
        #[arg(long)]
        out: PathBuf,
    },
    /// Test whether the object comes out of the cover `design` made, through an opening of
    /// seams: sews the patterns, cuts the opening and virtually pulls the object out.
    Uncover {
        /// The folder `design` wrote.
        dir: PathBuf,
        /// A seam to leave open (its number in report.json), or `SEAM:F` for its middle
        /// fraction F by length; repeat for more.
        #[arg(long = "open", required = true, value_name = "SEAM[:F]")]
        open: Vec<OpenSeam>,
        /// Give up after this many iterations.
        #[arg(long)]
        max_iterations: Option<usize>,
        /// Where to write the result as JSON (default DIR/uncover.json).
        #[arg(long)]
        report: Option<PathBuf>,
        /// Record a video of the test: `.gif`, `.mp4` (needs ffmpeg) or a folder for PNG
        /// frames, one frame at the start and one per iteration (rendered without a window).
        #[arg(long, value_name = "OUT")]
        record: Option<PathBuf>,
        /// The video's frame size.
        #[arg(long, value_name = "WxH", default_value = "640x480", value_parser = parse_size)]
        size: (u32, u32),
        /// The video's frames per second.
        #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=120))]
        fps: u32,
    },
    /// Export the pattern of the design `design` wrote, laid out at true scale, with the
    /// saved opening's edges as hems.
    Export {
        /// The folder `design` wrote.
        dir: PathBuf,
        /// The file format (default: by the extension of `--out`).
        #[arg(long, value_enum)]
        format: Option<ExportFormat>,
        /// The cut line this far outside the stitch line (mm; default: the design's).
        #[arg(long)]
        seam_allowance: Option<f64>,
        /// The width of the fabric or paper the pieces are laid out on (mm).
        #[arg(long)]
        sheet_width: Option<f64>,
        /// Passes of outline smoothing (default: the design's).
        #[arg(long)]
        smoothing: Option<usize>,
        /// For PDF: the pages to tile the pattern onto, or `none` for one page.
        #[arg(long, value_enum, default_value_t = Paper::A4)]
        paper: Paper,
        /// The file to write.
        #[arg(long)]
        out: PathBuf,
    },
    /// Flatten one patch (an OBJ mesh that is a disk) into a 2D pattern piece.
    Flatten {
        /// The patch, an OBJ file (e.g. DIR/patches/patch-0.obj written by `design`).
        patch: PathBuf,
        #[command(flatten)]
        flatten: FlattenArgs,
        /// The pattern: the input's vertices and faces in the same order, at (u, v, 0).
        #[arg(long)]
        out: PathBuf,
        /// Write the measurements as JSON here.
        #[arg(long)]
        report: Option<PathBuf>,
    },
}

/// What `export` writes.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum ExportFormat {
    /// SVG at true scale (width and height in millimetres, one unit = 1 mm).
    Svg,
    /// PDF at true scale, on one sheet or tiled onto pages (`--paper`).
    Pdf,
    /// DXF for cutters and CAD, in millimetres, a layer per kind of line.
    Dxf,
}

impl ExportFormat {
    /// The format a file's extension names.
    fn of(path: &Path) -> Option<Self> {
        let extension = path.extension()?.to_str()?.to_ascii_lowercase();
        match extension.as_str() {
            "svg" => Some(ExportFormat::Svg),
            "pdf" => Some(ExportFormat::Pdf),
            "dxf" => Some(ExportFormat::Dxf),
            _ => None,
        }
    }
}

/// How patches are flattened.
#[derive(clap::Args, Debug)]
pub struct FlattenArgs {
    /// Every 2D edge at least this fraction of its 3D edge (0.5 to 1; the paper used 0.94).
    #[arg(long, default_value_t = PAPER_MIN_RATIO)]
    min_ratio: f64,
    /// Shrink-free (the paper's method) or LSCM scaled to the area (the baseline).
    #[arg(long, value_enum, default_value_t = Method::ShrinkFree)]
    method: Method,
}

impl FlattenArgs {
    fn options(&self) -> FlattenOptions {
        FlattenOptions {
            method: self.method,
            min_ratio: self.min_ratio,
            ..Default::default()
        }
    }
}

/// A coordinate axis, for `--mirror`.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum Axis {
    /// The plane normal to x.
    X,
    /// The plane normal to y.
    Y,
    /// The plane normal to z.
    Z,
}

/// How to read a model file.
#[derive(clap::Args, Debug)]
struct LoadArgs {
    /// The model's unit; default mm (glTF: m, as its specification says).
    #[arg(long, value_enum)]
    unit: Option<Unit>,
    /// The model's up axis.
    #[arg(long, value_enum, default_value_t = UpAxis::Y)]
    up: UpAxis,
}

impl LoadArgs {
    fn options(&self) -> LoadOptions {
        LoadOptions {
            unit: self.unit,
            up: self.up,
        }
    }
}

/// Runs what the arguments ask for.
pub fn run(args: Args) -> Result<()> {
    match args.command {
        Some(Command::Info { model, load }) => info(&model, &load.options()),
        Some(Command::Design {
            model,
            load,
            cover,
            vertices,
            play,
            patches,
            seed,
            symmetric,
            mirror,
            flatten,
            seam_allowance,
            smoothing,
            sheet_width,
            out,
        }) => {
            let params = CoverParams {
                kind: cover,
                vertices,
                play_mm: play,
            };
            let default_patches = match cover {
                CoverKind::Wrapping => 6,
                CoverKind::Draping => 5,
            };
            let auto = AutoOptions {
                patches: patches.unwrap_or(default_patches),
                seed,
                ..Default::default()
            };
            let symmetry = match (symmetric, mirror) {
                (_, Some(axis)) => Some(Some(axis as usize)),
                (true, None) => Some(None),
                (false, None) => None,
            };
            let choices = Choices {
                params,
                auto,
                symmetry,
                flatten: flatten.options(),
                pattern: PatternOptions {
                    seam_allowance_mm: seam_allowance,
                    smoothing,
                    sheet_width_mm: sheet_width.unwrap_or(PatternOptions::default().sheet_width_mm),
                    ..PatternOptions::default()
                },
                sheet_fixed: sheet_width.is_some(),
            };
            design(&model, &load.options(), &choices, &out)
        }
        Some(Command::Flatten {
            patch,
            flatten,
            out,
            report,
        }) => flatten_one(&patch, &flatten.options(), &out, report.as_deref()),
        Some(Command::Uncover {
            dir,
            open,
            max_iterations,
            report,
            record,
            size,
            fps,
        }) => {
            let report = report.unwrap_or_else(|| dir.join("uncover.json"));
            let video = record.map(|out| Video { out, size, fps });
            uncover(&dir, &open, max_iterations, &report, video.as_ref())
        }
        Some(Command::Export {
            dir,
            format,
            seam_allowance,
            sheet_width,
            smoothing,
            paper,
            out,
        }) => {
            let options = ExportOptions {
                format,
                seam_allowance,
                sheet_width,
                smoothing,
                paper,
            };
            export(&dir, &options, &out)
        }
        None => open_window(args.window),
    }
}

#[cfg(feature = "gui")]
fn open_window(window: WindowArgs) -> Result<()> {
    coverwright::ui::run(coverwright::ui::Launch {
        model: window.model,
        screenshot: window.screenshot,
        frames: window.frames,
        cover: CoverParams {
            kind: window.cover,
            ..Default::default()
        },
        pattern: window.pattern,
        flatten: window.flatten.options(),
        preview: window.preview,
        open: window.open,
        uncover: window.uncover,
        printed: window.printed,
        design: window.design,
    });
    Ok(())
}

#[cfg(not(feature = "gui"))]
fn open_window(_: WindowArgs) -> Result<()> {
    bail!(
        "this build has no window (built without the `gui` feature); see `coverwright --help` for the subcommands"
    )
}

fn info(path: &Path, opts: &LoadOptions) -> Result<()> {
    let model = io::load(path, opts)?;
    let report = ModelReport::new(path, &model);
    let b = &report.bbox_mm;
    println!("file:      {}", path.display());
    println!("format:    {}", model.format.name());
    println!("points:    {}", report.points);
    println!("triangles: {}", report.triangles);
    println!("unit:      {:?}", report.unit);
    println!("bbox min:  {:.3} {:.3} {:.3} mm", b.min.x, b.min.y, b.min.z);
    println!("bbox max:  {:.3} {:.3} {:.3} mm", b.max.x, b.max.y, b.max.z);
    println!(
        "size:      {:.3} x {:.3} x {:.3} mm",
        b.size.x, b.size.y, b.size.z
    );
    for u in units::UNITS {
        let [x, y, z] = (b.size / u.to_mm()).to_array().map(units::three_digits);
        println!(
            "in {:<6} {x} x {y} x {z} {}",
            format!("{}:", u.name()),
            u.name()
        );
    }
    if let Some(warning) = units::unit_warning(&model, opts.unit) {
        eprintln!("warning: {}: {warning}", path.display());
    }
    Ok(())
}

/// What the user chose for a design.
struct Choices {
    params: CoverParams,
    auto: AutoOptions,
    /// `None` for no symmetry, `Some(None)` for the best mirror plane, `Some(Some(axis))` for
    /// the plane normal to that axis.
    symmetry: Option<Option<usize>>,
    flatten: FlattenOptions,
    /// How the pattern is drawn and laid out.
    pattern: PatternOptions,
    /// The sheet width was asked for: a piece wider than it is an error, not a wider sheet.
    sheet_fixed: bool,
}

fn design(path: &Path, opts: &LoadOptions, choices: &Choices, out: &Path) -> Result<()> {
    let Choices {
        params,
        auto,
        symmetry,
        flatten: flatten_options,
        ..
    } = choices;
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
    // A cover refused for crossing itself is what a wrong unit does: say so first. Other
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
    let segmentation = match &mirror {
        Some(mirror) => symmetrize(&geometry.target, &segmentation, mirror),
        None => segmentation,
    };
    geometry.timings.segment = started.elapsed().as_secs_f64() * 1000.0;
    let seams = segment::seams(&geometry.target, &segmentation);
    let started = Instant::now();
    let patterns = flatten_patches(&geometry.target, &segmentation, flatten_options)
        .with_context(|| format!("{}", path.display()))?;
    geometry.timings.flatten = started.elapsed().as_secs_f64() * 1000.0;
    let mut pattern_options = choices.pattern.clone();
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
    for ((patch, mesh), flat) in patterns
        .patches
        .iter()
        .zip(&patterns.meshes)
        .zip(&patterns.flats)
    {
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

fn flatten_one(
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
    Ok(())
}

/// The model a saved design names (as written, else beside the design's folder; none names
/// the demo camera): its points, and its triangles where it has them.
fn design_model(design: &Design, dir: &Path) -> Result<coverwright::mesh::TriMesh> {
    let Some(path) = &design.model else {
        return Ok(coverwright::mesh::demo::camera());
    };
    let found = [path.clone(), dir.join(path)]
        .into_iter()
        .find(|p| p.exists())
        .with_context(|| {
            format!(
                "{}: the design's model {} is not there",
                dir.join("design.json").display(),
                path.display()
            )
        })?;
    let model = io::load(&found, &design.load)?;
    Ok(coverwright::mesh::TriMesh {
        positions: model.points,
        faces: model.triangles,
    })
}

/// A saved design rebuilt: the cover from its parameters, its patches from the saved labels.
struct Rebuilt {
    design_path: PathBuf,
    design: Design,
    /// The model, drawn in a recording (read only with the renderer).
    #[cfg_attr(not(feature = "gui"), allow(dead_code))]
    model: coverwright::mesh::TriMesh,
    geometry: cover::CoverGeometry,
    segmentation: segment::Segmentation,
    seams: Vec<segment::Seam>,
}

impl Rebuilt {
    /// Reads `DIR/design.json` and rebuilds what it describes.
    fn open(dir: &Path) -> Result<Rebuilt> {
        let design_path = dir.join("design.json");
        let design = Design::open(&design_path)?;
        let model = design_model(&design, dir)?;
        let geometry = cover::build(&model.positions, &design.cover)
            .with_context(|| format!("{}", design_path.display()))?;
        let labels = design
            .segmentation
            .as_ref()
            .map(|s| s.labels.clone())
            .with_context(|| format!("{}: the design has no patches", design_path.display()))?;
        if labels.len() != geometry.target.faces.len() {
            bail!(
                "{}: the design's patches ({} faces) do not match its rebuilt cover ({} faces)",
                design_path.display(),
                labels.len(),
                geometry.target.faces.len()
            );
        }
        let segmentation = segment::Segmentation { labels };
        let seams = segment::seams(&geometry.target, &segmentation);
        Ok(Rebuilt {
            design_path,
            design,
            model,
            geometry,
            segmentation,
            seams,
        })
    }

    /// The opening `open` names on this cover.
    fn opening(&self, open: &[OpenSeam]) -> Result<Opening> {
        Opening::from_seams(&self.geometry.target.positions, &self.seams, open)
            .map_err(|e| anyhow::anyhow!("{}: --open: {e}", self.design_path.display()))
    }

    /// Every patch flattened with the design's options.
    fn patterns(&self) -> Result<coverwright::flatten::Patterns> {
        flatten_patches(
            &self.geometry.target,
            &self.segmentation,
            &self.design.flatten,
        )
        .with_context(|| format!("{}", self.design_path.display()))
    }
}

/// A video of the uncovering test to record.
struct Video {
    out: PathBuf,
    /// Frame size and rate (read only with the renderer).
    #[cfg_attr(not(feature = "gui"), allow(dead_code))]
    size: (u32, u32),
    #[cfg_attr(not(feature = "gui"), allow(dead_code))]
    fps: u32,
}

/// Reads `WxH`.
fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("{text}: expected WxH, like 640x480"))?;
    let side = |s: &str| match s.trim().parse::<u32>() {
        Ok(n) if (16..=4096).contains(&n) => Ok(n),
        _ => Err(format!("{text}: each side must be 16 to 4096 pixels")),
    };
    Ok((side(w)?, side(h)?))
}

fn uncover(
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
    let patterns = rebuilt.patterns()?;
    let cloth = Cloth::from_patterns(&geometry.target, &patterns)
        .with_context(|| format!("{}", design_path.display()))?;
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
    let report = UncoverReport::new(&test, open, limit, ms);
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
    bail!(
        "{}: this build has no renderer (built without the `gui` feature), so it cannot record",
        video.out.display()
    )
}

/// Writes the pattern as SVG, atomically.
fn write_svg(path: &Path, pattern: &pattern::Pattern) -> Result<()> {
    coverwright::atomic::write_atomic(path, pattern::svg::to_svg(pattern).as_bytes())
        .with_context(|| format!("{}: cannot write", path.display()))
}

/// What `export` was asked for.
struct ExportOptions {
    format: Option<ExportFormat>,
    seam_allowance: Option<f64>,
    sheet_width: Option<f64>,
    smoothing: Option<usize>,
    paper: Paper,
}

fn export(dir: &Path, asked: &ExportOptions, out: &Path) -> Result<()> {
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
    let opening = rebuilt.opening(&rebuilt.design.opening)?;
    let patterns = rebuilt.patterns()?;
    let pattern = pattern::build(
        &rebuilt.geometry.target,
        &patterns,
        &rebuilt.seams,
        &opening.edges,
        &options,
    )
    .with_context(|| format!("{}", rebuilt.design_path.display()))?;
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
    println!(
        "{} pieces on a {:.0} mm wide sheet, {:.0} mm long ({:.0}% used), {} of {} seams to ease{pages} -> {}",
        pattern.pieces.len(),
        pattern.sheet_mm.x,
        pattern.sheet_mm.y,
        100.0 * pattern.utilisation,
        eased,
        pattern.seams.len(),
        out.display()
    );
    Ok(())
}
