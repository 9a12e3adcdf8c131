//! Command-line arguments and the subcommands behind them.

use anyhow::Result;
use clap::{Parser, Subcommand};
use coverwright::cloth::advisor;
use coverwright::cloth::opening::OpenSeam;
use coverwright::cover::{CoverKind, CoverParams};
use coverwright::flatten::{DEFAULT_STRETCH_LIMIT, FlattenOptions, Method, PAPER_MIN_RATIO};
use coverwright::mesh::io::{self, LoadOptions, Unit, UpAxis, units};
use coverwright::pattern::grain::GrainRule;
use coverwright::pattern::pdf::Paper;
use coverwright::pattern::{PatternOptions, Title};
use coverwright::project::ModelReport;
use coverwright::segment::auto::AutoOptions;
use std::path::{Path, PathBuf};

mod design;
mod export;
mod flatten;
mod layout_cache;
mod pull;
mod rebuilt;
mod suggest;
mod uncover;

use design::{Choices, design};
use export::{ExportOptions, export};
use flatten::flatten_one;
use pull::{parse_hold, pull};
use suggest::{Ask, KindArg, parse_length, parse_side, suggest};
use uncover::{Video, parse_size, uncover};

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

/// A video to record of a simulation, rendered without a window.
#[derive(clap::Args, Debug)]
pub struct VideoArgs {
    /// Record a video: `.gif`, `.mp4` (needs ffmpeg) or a folder for PNG frames.
    #[arg(long, value_name = "OUT")]
    record: Option<PathBuf>,
    /// The video's frame size.
    #[arg(long, value_name = "WxH", default_value = "640x480", value_parser = parse_size)]
    size: (u32, u32),
    /// The video's frames per second.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=120))]
    fps: u32,
}

impl VideoArgs {
    /// The video asked for, if any.
    fn video(self) -> Option<Video> {
        let (size, fps) = (self.size, self.fps);
        self.record.map(|out| Video { out, size, fps })
    }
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
    /// Seams of the first patches to leave open, `SEAM`, `SEAM:F` or `SEAM:F@end` (repeatable).
    #[arg(long = "open", value_name = "SEAM[:F]")]
    pub open: Vec<OpenSeam>,
    /// Run the uncovering test at start (with a screenshot: taken at its verdict).
    #[arg(long, requires = "open")]
    pub uncover: bool,
    /// Open the pattern view as it prints at start.
    #[arg(long)]
    pub printed: bool,
    /// Suggest openings at start (with a screenshot: taken once the search ends).
    #[arg(long)]
    pub suggest: bool,
    /// Start with the pull object tool, to pull the object out by hand (with a screenshot:
    /// taken once a pull is over and the pointer has let go).
    #[arg(long)]
    pub pull_object: bool,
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
        /// Cut each patch too curved to flatten well (some edge stretched past the stretch
        /// limit) in two through its most curved region, and again while it helps.
        #[arg(long)]
        split_curved: bool,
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
        #[command(flatten)]
        layout: LayoutArgs,
        /// The design's name on the pattern (default: the model file's name).
        #[arg(long)]
        name: Option<String>,
        /// Output folder (created if missing).
        #[arg(long)]
        out: PathBuf,
    },
    /// Test whether the object comes out of the cover `design` made, through an opening of
    /// seams: sews the patterns, cuts the opening and virtually pulls the object out.
    Uncover {
        /// The folder `design` wrote.
        dir: PathBuf,
        /// A seam to leave open (its number in report.json), `SEAM:F` for its middle
        /// fraction F by length, or `SEAM:F@start` / `SEAM:F@end` for F of it from that end
        /// (as `suggest` prints a trimmed zipper); repeat for more.
        #[arg(long = "open", required = true, value_name = "SEAM[:F[@start|@end]]")]
        open: Vec<OpenSeam>,
        /// Give up after this many iterations.
        #[arg(long)]
        max_iterations: Option<usize>,
        /// Where to write the result as JSON (default DIR/uncover.json).
        #[arg(long)]
        report: Option<PathBuf>,
        /// Record a video of the test (one frame at the start and one per iteration).
        #[command(flatten)]
        video: VideoArgs,
    },
    /// Pull the object out of its cover by hand along a straight line, the cover held, and
    /// say whether it comes out or the cloth holds it back.
    Pull {
        /// The folder `design` wrote.
        dir: PathBuf,
        /// A seam to leave open, as `uncover` takes it; repeat for more.
        #[arg(long = "open", required = true, value_name = "SEAM[:F[@start|@end]]")]
        open: Vec<OpenSeam>,
        /// Which way to pull: bottom, top, front (+z), back, left (-x), right, or a
        /// direction X,Y,Z in model axes (+y up).
        #[arg(long, value_parser = parse_side, allow_hyphen_values = true)]
        direction: glam::Vec3,
        /// How far to pull the object (mm; default: twice the cover's size).
        #[arg(long, value_name = "MM", value_parser = parse_length, allow_hyphen_values = true)]
        distance: Option<f32>,
        /// Where the hand holds the cover: `auto` (the cloth farthest from the opening) or
        /// a cover vertex (a disc of cloth around it); repeat for more.
        #[arg(long, value_name = "auto|VERTEX", value_parser = parse_hold, default_value = "auto")]
        hold: Vec<Option<u32>>,
        /// Where to write the result as JSON (default DIR/pull.json).
        #[arg(long)]
        report: Option<PathBuf>,
        /// Record a video of the pull (a frame every two ticks).
        #[command(flatten)]
        video: VideoArgs,
    },
    /// Suggest where the zipper should go: the shortest openings of whole seams that let
    /// the object out (each judged by the uncovering test), with the zipper to buy.
    Suggest {
        /// The folder `design` wrote.
        dir: PathBuf,
        /// One continuous zipper, a flap (all round a patch but one seam), or either.
        #[arg(long, value_enum, default_value_t = KindArg::Zipper)]
        kind: KindArg,
        /// Only openings on this side of the object: bottom, top, front (+z), back, left
        /// (-x), right, or a direction X,Y,Z in model axes (+y up).
        #[arg(long, value_parser = parse_side, allow_hyphen_values = true)]
        prefer: Option<glam::Vec3>,
        /// A seam the opening must not use (its number in report.json); repeat for more.
        #[arg(long, value_name = "SEAM")]
        avoid: Vec<u32>,
        /// A patch the opening must not run along (its number in report.json); repeat for
        /// more.
        #[arg(long, value_name = "PATCH")]
        avoid_patch: Vec<u32>,
        /// The longest opening wanted (mm).
        #[arg(long, value_name = "MM", value_parser = parse_length, allow_hyphen_values = true)]
        max_length: Option<f32>,
        /// Only openings longer than this (mm): larger than one found stuck.
        #[arg(long, value_name = "MM", value_parser = parse_length, allow_hyphen_values = true)]
        min_length: Option<f32>,
        /// How many passing openings to find.
        #[arg(long, default_value_t = advisor::DEFAULT_COUNT as u32, value_parser = clap::value_parser!(u32).range(1..=20))]
        count: u32,
        /// The most openings to test.
        #[arg(long, default_value_t = advisor::DEFAULT_BUDGET as u32, value_parser = clap::value_parser!(u32).range(1..))]
        budget: u32,
        /// Where to write the suggestions as JSON (default DIR/suggestions.json).
        #[arg(long)]
        report: Option<PathBuf>,
        /// Record the best suggestion as the design's opening (as `uncover` records one).
        #[arg(long)]
        apply: bool,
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
        #[command(flatten)]
        layout: LayoutArgs,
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

/// How the pieces are laid out on the fabric (for `export`, the design's where not given).
#[derive(clap::Args, Debug)]
pub struct LayoutArgs {
    /// The fabric's grain: `woven` (grain lines along the selvage, pieces either way up),
    /// `nap` (the same, never turned: velvet, corduroy, one-way prints) or `free` (felt,
    /// fleece: any turn). Default woven.
    #[arg(long, value_enum)]
    grain: Option<GrainRule>,
    /// How long the true-shape nesting may search (seconds; 0 packs the pieces' bounding
    /// rectangles only). Default 2.
    #[arg(long)]
    nest_seconds: Option<f64>,
    /// The nesting's seed: the same seed gives the same layout. Default 1.
    #[arg(long)]
    nest_seed: Option<u64>,
    /// `on`: cut each mirror pair of a symmetric design (`--symmetric` or `--mirror`) from
    /// one piece marked "CUT 2 MIRRORED" on fabric folded in half lengthwise, the layout half
    /// the fabric's width. Default off (for `export`, the design's).
    #[arg(long, value_enum)]
    fold_pairs: Option<Switch>,
}

/// On or off.
#[derive(Clone, Copy, Debug, PartialEq, clap::ValueEnum)]
pub enum Switch {
    /// On.
    On,
    /// Off.
    Off,
}

impl LayoutArgs {
    /// Sets what was given in `options`.
    fn apply(&self, options: &mut PatternOptions) {
        if let Some(grain) = self.grain {
            options.grain = grain;
        }
        if let Some(seconds) = self.nest_seconds {
            options.nest_seconds = seconds;
        }
        if let Some(seed) = self.nest_seed {
            options.nest_seed = seed;
        }
    }

    /// Folds the mirror pairs of `options` across `mirror` (the design's plane) as asked (on,
    /// off, or as `options` had it, while the design is symmetric); an error naming `design`
    /// when asked on and the design has no mirror plane.
    fn fold(
        &self,
        options: &mut PatternOptions,
        mirror: Option<coverwright::segment::symmetry::Mirror>,
        design: &Path,
    ) -> Result<()> {
        options.fold_pairs = match (self.fold_pairs, mirror) {
            (Some(Switch::Off), _) => None,
            (Some(Switch::On), Some(mirror)) => Some(mirror),
            (Some(Switch::On), None) => return Err(no_mirror_to_fold(design)),
            // As saved, across the design's plane (none once its symmetry was turned off).
            (None, mirror) => options.fold_pairs.and(mirror),
        };
        Ok(())
    }
}

/// Why `--fold-pairs on` is refused for the design or model at `path`.
fn no_mirror_to_fold(path: &Path) -> anyhow::Error {
    anyhow::anyhow!(
        "{}: --fold-pairs needs a symmetric design: design it with --symmetric or --mirror",
        path.display()
    )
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
    /// A patch whose pattern stretches some edge past this many times its 3D length is
    /// reported as too curved to flatten well (above 1).
    #[arg(long, default_value_t = DEFAULT_STRETCH_LIMIT, value_parser = stretch_limit)]
    stretch_limit: f64,
}

/// A stretch limit as `--stretch-limit` takes it: a number above 1, said once, not per patch.
fn stretch_limit(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(limit) if limit > 1.0 && limit.is_finite() => Ok(limit),
        _ => Err(format!("stretch limit {text} is not a number above 1")),
    }
}

impl FlattenArgs {
    fn options(&self) -> FlattenOptions {
        FlattenOptions {
            method: self.method,
            min_ratio: self.min_ratio,
            stretch_limit: self.stretch_limit,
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
            split_curved,
            seam_allowance,
            smoothing,
            sheet_width,
            layout,
            name,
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
            let mut pattern = PatternOptions {
                seam_allowance_mm: seam_allowance,
                smoothing,
                sheet_width_mm: sheet_width.unwrap_or(PatternOptions::default().sheet_width_mm),
                title: Title::of(Some(&model), cover),
                ..PatternOptions::default()
            };
            if let Some(name) = name {
                pattern.title.name = name;
            }
            layout.apply(&mut pattern);
            let choices = Choices {
                params,
                auto,
                symmetry,
                flatten: flatten.options(),
                split_curved,
                pattern,
                sheet_fixed: sheet_width.is_some(),
                fold_pairs: layout.fold_pairs == Some(Switch::On),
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
            video,
        }) => {
            let report = report.unwrap_or_else(|| dir.join("uncover.json"));
            let video = video.video();
            uncover(&dir, &open, max_iterations, &report, video.as_ref())
        }
        Some(Command::Pull {
            dir,
            open,
            direction,
            distance,
            hold,
            report,
            video,
        }) => {
            let report = report.unwrap_or_else(|| dir.join("pull.json"));
            let video = video.video();
            let ask = pull::Ask {
                open: &open,
                direction,
                distance,
                holds: hold.into_iter().flatten().collect(),
            };
            pull(&dir, &ask, &report, video.as_ref())
        }
        Some(Command::Suggest {
            dir,
            kind,
            prefer,
            avoid,
            avoid_patch,
            max_length,
            min_length,
            count,
            budget,
            report,
            apply,
        }) => {
            let report = report.unwrap_or_else(|| dir.join("suggestions.json"));
            let wishes = advisor::Wishes {
                kind: kind.into(),
                prefer,
                avoid: avoid
                    .into_iter()
                    .map(coverwright::segment::SeamId)
                    .collect(),
                avoid_patches: avoid_patch
                    .into_iter()
                    .map(coverwright::segment::PatchId)
                    .collect(),
                max_length_mm: max_length,
                min_length_mm: min_length,
            };
            let ask = Ask {
                wishes,
                count: count as usize,
                budget: budget as usize,
                report: &report,
                apply,
            };
            suggest(&dir, &ask)
        }
        Some(Command::Export {
            dir,
            format,
            seam_allowance,
            sheet_width,
            smoothing,
            layout,
            paper,
            out,
        }) => {
            let options = ExportOptions {
                format,
                seam_allowance,
                sheet_width,
                smoothing,
                layout,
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
        suggest: window.suggest,
        pull_object: window.pull_object,
        design: window.design,
    });
    Ok(())
}

#[cfg(not(feature = "gui"))]
fn open_window(_: WindowArgs) -> Result<()> {
    anyhow::bail!(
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
