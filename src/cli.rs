//! Command-line arguments and the subcommands behind them.

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use coverwright::cover::{self, CoverKind, CoverParams};
use coverwright::mesh::TriMesh;
use coverwright::mesh::io::{self, LoadOptions, Unit, UpAxis, write_obj};
use coverwright::project::{
    CoverReport, Design, ModelReport, PatchReport, Report, SavedSegmentation, SeamReport,
    write_json,
};
use coverwright::segment::symmetry::{find_mirror, symmetrize};
use coverwright::segment::{
    self,
    auto::{AutoOptions, auto_segment},
};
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
#[derive(clap::Args, Debug, Default)]
pub struct WindowArgs {
    /// A model to open instead of the built-in demo camera.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Save a screenshot of the window to this PNG file, then quit.
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Frames to render before the screenshot is taken.
    #[arg(long, default_value_t = 90)]
    pub frames: u32,
    /// The cover to start with.
    #[arg(long, value_enum, default_value_t = CoverKind::Wrapping)]
    pub cover: CoverKind,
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
    /// Build the cover geometry of a model and write hull.obj, cover.obj, design.json, report.json.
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
        /// Output folder (created if missing).
        #[arg(long)]
        out: PathBuf,
    },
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
            design(&model, &load.options(), &params, &auto, symmetry, &out)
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
    Ok(())
}

/// `symmetry`: `None` for none, `Some(None)` for the best mirror plane, `Some(Some(axis))` for
/// the plane normal to that axis.
fn design(
    path: &Path,
    opts: &LoadOptions,
    params: &CoverParams,
    auto: &AutoOptions,
    symmetry: Option<Option<usize>>,
    out: &Path,
) -> Result<()> {
    let started = Instant::now();
    let model = io::load(path, opts)?;
    let load_ms = started.elapsed().as_secs_f64() * 1000.0;
    let mut geometry =
        cover::build(&model.points, params).with_context(|| format!("{}", path.display()))?;
    geometry.timings.load = load_ms;
    let started = Instant::now();
    let segmentation =
        auto_segment(&geometry.target, auto).with_context(|| format!("{}", path.display()))?;
    let mirror = match symmetry {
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
    let patches = segmentation.patches(&geometry.target);
    let seams = segment::seams(&geometry.target, &segmentation);
    std::fs::create_dir_all(out)
        .with_context(|| format!("{}: cannot create the output folder", out.display()))?;
    let write_mesh = |name: &str, mesh: &TriMesh| {
        let file = out.join(name);
        write_obj(&file, mesh).with_context(|| format!("{}: cannot write", file.display()))
    };
    write_mesh("hull.obj", &geometry.guide.mesh)?;
    write_mesh("cover.obj", &geometry.target)?;
    let design = Design {
        model: Some(path.to_path_buf()),
        load: *opts,
        cover: params.clone(),
        segmentation: Some(SavedSegmentation {
            auto: Some(auto.clone()),
            mirror,
            labels: segmentation.labels.clone(),
        }),
        ..Design::default()
    };
    design.save(&out.join("design.json"))?;
    let report = Report {
        model: ModelReport::new(path, &model),
        cover: CoverReport::new(&geometry, params),
        seams: seams.iter().map(SeamReport::from).collect(),
        patches: patches.iter().map(PatchReport::from).collect(),
        timings_ms: geometry.timings,
    };
    let report_path = out.join("report.json");
    write_json(&report_path, &report)
        .with_context(|| format!("{}: cannot write", report_path.display()))?;
    let c = &report.cover;
    println!(
        "{} cover: {} vertices, {} triangles, min angle {:.1} deg, edge CV {:.3}, hull distance {:.3} mm, {} patches, {} seams -> {}",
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
