//! Recording the uncovering test or a pull by hand without a window: the simulation's plugins
//! in an app with Bevy's renderer but no window, a camera rendering into an image, and a
//! screenshot of that image taken at every iteration of the test, or every few ticks of the
//! pull (at fixed simulation steps, so the same design gives the same video). Each frame is
//! stamped with the iteration (or the distance pulled), the covered count and, on the last,
//! the outcome, and written by [`crate::video::VideoWriter`].

use super::opening::draw_cut;
use super::scene::{ambient_light, flat_mesh, lights, model_material, patch_mesh, strain_mesh};
use crate::cloth::pull_out::PullOut;
use crate::cloth::uncover::{Uncover, Verdict};
use crate::mesh::{Aabb, TriMesh};
use crate::segment::PatchId;
use crate::sim::SimPlugin;
use crate::sim::cloth::{CoverMesh, HullCollider, RelaxSettings};
use crate::sim::pull::{HeadlessPull, ObjectPose, PullingOut, straight_pull_over};
use crate::sim::uncover::{HeadlessTest, UncoverSettings, Uncovering};
use crate::video::{Frame, VideoWriter};
use bevy::camera::RenderTarget;
use bevy::prelude::*;
use bevy::render::RenderPlugin;
use bevy::render::render_resource::{TextureFormat, TextureUsages};
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};
use bevy::window::ExitCondition;
use bevy::winit::WinitPlugin;
use std::path::Path;
use std::sync::{Arc, Mutex};

/// What to record.
pub struct Recording<'a> {
    /// The model, drawn inside the cover.
    pub model: &'a TriMesh,
    /// The patch of every cover face, for the colours.
    pub labels: &'a [PatchId],
    /// The test, as [`crate::sim::uncover::run_headless`] runs it.
    pub test: HeadlessTest<'a>,
    /// Frame size in pixels.
    pub size: (u32, u32),
}

/// What to record of a pull by hand.
pub struct PullRecording<'a> {
    /// The model, drawn inside the cover and moved with G.
    pub model: &'a TriMesh,
    /// The patch of every cover face (the cloth is drawn by its strain while pulled).
    pub labels: &'a [PatchId],
    /// The pull, as [`crate::sim::pull::run_headless`] runs it.
    pub pull: HeadlessPull<'a>,
    /// Frame size in pixels.
    pub size: (u32, u32),
}

/// The overlay of each frame asked for, in order: iteration, covered, of how many, verdict.
type Captions = Arc<Mutex<Vec<(String, Option<String>)>>>;

/// The frames that arrived, in order.
type Frames = Arc<Mutex<Vec<Frame>>>;

/// The cloth's mesh entity.
#[derive(Component)]
struct ClothView;

/// The model's mesh entity.
#[derive(Component)]
struct ModelShown;

/// How far along its pull a recording frames the object, in lengths of the object that way.
const FRAMED_TRAVEL: f32 = 1.3;

/// Ticks of a pull between two frames.
pub(super) const PULL_TICKS_PER_FRAME: usize = 2;

/// Runs the test of `recording` to its verdict, rendering a frame after every
/// iteration, and writes them to `out` at `fps`. Returns the finished test and the frame count;
/// an error names `out`.
pub fn record_uncovering(
    recording: Recording,
    out: &Path,
    fps: u32,
) -> Result<(Uncover, usize), String> {
    let (width, height) = recording.size;
    let writer = VideoWriter::create(out, width, height, fps).map_err(|e| e.to_string())?;
    let mut app = recording_app(recording.labels);
    let target = setup_scene(
        app.world_mut(),
        recording.model,
        recording.test.guide,
        recording.size,
        Vec3::ZERO,
    );
    let (cover, cap) =
        (recording.test.set_up(&mut app)).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut frames = Capture::new(target);
    let mut shown = None;
    for _ in 0..cap {
        app.update();
        let Some(test) = app.world().get::<Uncovering>(cover) else {
            continue;
        };
        let (iteration, finished) = (test.0.iterations(), test.0.verdict.is_some());
        if shown != Some(iteration) || finished {
            shown = Some(iteration);
            let caption = caption(&test.0);
            frames.take(&mut app, caption);
        }
        if finished {
            break;
        }
    }
    let test = app
        .world()
        .get::<Uncovering>(cover)
        .map(|t| t.0.clone())
        .filter(|t| t.verdict.is_some())
        .ok_or_else(|| format!("{}: no verdict after {cap} ticks", out.display()))?;
    let count = frames.write(&mut app, writer, out)?;
    Ok((test, count))
}

/// Runs the pull of `recording` to its end (as [`crate::sim::pull::run_headless`] does),
/// rendering a frame every [`PULL_TICKS_PER_FRAME`] ticks and at the end, the cloth coloured
/// by its strain, and writes them to `out` at `fps`. Returns the finished pull and the frame
/// count; an error names `out`.
pub fn record_pull(
    recording: PullRecording,
    out: &Path,
    fps: u32,
) -> Result<(PullOut, usize), String> {
    let (width, height) = recording.size;
    let writer = VideoWriter::create(out, width, height, fps).map_err(|e| e.to_string())?;
    let mut app = recording_app(recording.labels);
    let (target, params) = (recording.pull.target, recording.pull.params);
    // Framed on the object and where it is once clear of where it was (with some margin):
    // a pull that goes farther leaves the picture, one that stops short is not lost in it.
    let guide = recording.pull.guide;
    let extent = target.try_normalize().map_or(0.0, |d| {
        let along = guide.positions.iter().map(|p| p.dot(d));
        let (low, high) = along.fold((f32::INFINITY, f32::NEG_INFINITY), |(l, h), a| {
            (l.min(a), h.max(a))
        });
        high - low
    });
    let travel = target.clamp_length_max(FRAMED_TRAVEL * extent);
    let image = setup_scene(
        app.world_mut(),
        recording.model,
        guide,
        recording.size,
        travel,
    );
    let named = |e: String| format!("{}: {e}", out.display());
    let (cover, _) = recording.pull.set_up(&mut app).map_err(named)?;
    let mut frames = Capture::new(image);
    loop {
        let over = straight_pull_over(&app, cover, target, &params).map_err(named)?;
        let pull = &app.world().get::<PullingOut>(cover).ok_or("no pull")?.0;
        if over || pull.ticks % PULL_TICKS_PER_FRAME == 0 {
            let caption = pull_caption(pull, over);
            frames.take(&mut app, caption);
        }
        if over {
            break;
        }
        app.update();
    }
    let pull = app
        .world()
        .get::<PullingOut>(cover)
        .ok_or("no pull")?
        .0
        .clone();
    let count = frames.write(&mut app, writer, out)?;
    Ok((pull, count))
}

/// An app that renders into an image, with the simulation and the cloth's and the cut's
/// drawing, for `labels`' patch colours.
fn recording_app(labels: &[PatchId]) -> App {
    let mut app = App::new();
    app.add_plugins(
        DefaultPlugins
            .set(WindowPlugin {
                primary_window: None,
                exit_condition: ExitCondition::DontExit,
                close_when_requested: false,
                ..default()
            })
            .set(RenderPlugin {
                synchronous_pipeline_compilation: true,
                ..default()
            })
            .disable::<WinitPlugin>(),
    )
    .add_plugins(SimPlugin)
    .insert_resource(ClearColor(Color::srgb(0.16, 0.17, 0.19)))
    .insert_resource(Labels(labels.to_vec()))
    .add_systems(Update, (follow_pose, show_cloth, draw_cut).chain());
    app.finish();
    app.cleanup();
    let (gizmos, _) = app
        .world_mut()
        .resource_mut::<GizmoConfigStore>()
        .into_inner()
        .config_mut::<DefaultGizmoConfigGroup>();
    gizmos.line.width = 4.0;
    app
}

/// The frames asked for and those that arrived, from the camera's image.
struct Capture {
    image: Handle<Image>,
    captions: Captions,
    frames: Frames,
}

impl Capture {
    fn new(image: Handle<Image>) -> Capture {
        Capture {
            image,
            captions: Captions::default(),
            frames: Frames::default(),
        }
    }

    /// Asks for a frame of what the app shows now, stamped with `caption`.
    fn take(&mut self, app: &mut App, caption: (String, Option<String>)) {
        self.captions.lock().expect("captions").push(caption);
        let (captions, arrived) = (self.captions.clone(), self.frames.clone());
        app.world_mut()
            .spawn(Screenshot::image(self.image.clone()))
            .observe(move |captured: On<ScreenshotCaptured>| {
                let mut arrived = arrived.lock().expect("frames");
                let caption = captions.lock().expect("captions")[arrived.len()].clone();
                let mut frame = to_frame(&captured.image);
                stamp_caption(&mut frame, caption);
                arrived.push(frame);
            });
    }

    /// Waits for every frame asked for and writes them all with `writer` (to `out`); returns
    /// how many.
    fn write(self, app: &mut App, mut writer: VideoWriter, out: &Path) -> Result<usize, String> {
        let asked = self.captions.lock().expect("captions").len();
        for _ in 0..30 {
            if self.frames.lock().expect("frames").len() >= asked {
                break;
            }
            app.update(); // screenshots arrive a frame or two later
        }
        let frames = std::mem::take(&mut *self.frames.lock().expect("frames"));
        if frames.len() != asked {
            return Err(format!(
                "{}: {} of {asked} frames were rendered",
                out.display(),
                frames.len()
            ));
        }
        for frame in &frames {
            writer.push(frame).map_err(|e| e.to_string())?;
        }
        writer.finish().map_err(|e| e.to_string())?;
        Ok(frames.len())
    }
}

/// The overlay of the frame showing `pull` now: how far the object has moved and what is
/// still covered, and the outcome once `over`.
pub(super) fn pull_caption(pull: &PullOut, over: bool) -> (String, Option<String>) {
    let line = format!(
        "PULLED {:.0} MM  COVERED {}/{}",
        pull.offset.length(),
        pull.covered,
        pull.ray_count()
    );
    let outcome = over.then(|| {
        if pull.is_out() {
            "IT COMES OUT BY HAND".to_string()
        } else {
            "HELD BACK - MAKE THE OPENING LARGER".to_string()
        }
    });
    (line, outcome)
}

/// Stamps a frame's overlay (see [`caption`]) on it, in letters a 24th of its height.
pub(super) fn stamp_caption(frame: &mut Frame, (line, verdict): (String, Option<String>)) {
    let lines: Vec<String> = std::iter::once(line).chain(verdict).collect();
    let size = (frame.height / 24).max(10);
    frame.stamp(&lines, size, [235, 235, 235]);
}

/// The overlay of the frame showing `test` now: its iteration and covered count, and the
/// verdict once there is one.
pub(super) fn caption(test: &Uncover) -> (String, Option<String>) {
    let covered = test.covered_history.last().copied().unwrap_or(0);
    let line = format!(
        "ITERATION {}  COVERED {covered}/{}",
        test.iterations(),
        test.ray_count()
    );
    let verdict = test.verdict.map(|v| match v {
        Verdict::Success => "IT COMES OUT".to_string(),
        Verdict::Stuck(_) => "STUCK - MAKE THE OPENING LARGER".to_string(),
    });
    (line, verdict)
}

/// A captured image as an RGBA frame.
pub(super) fn to_frame(image: &Image) -> Frame {
    let (width, height) = (image.width(), image.height());
    let mut rgba = image.data.clone().unwrap_or_default();
    if image.texture_descriptor.format == TextureFormat::Bgra8UnormSrgb {
        rgba.chunks_mut(4).for_each(|p| p.swap(0, 2));
    }
    rgba.resize((4 * width * height) as usize, 0);
    Frame {
        width,
        height,
        rgba,
    }
}

/// The patch of every cover face.
#[derive(Resource)]
struct Labels(Vec<PatchId>);

/// The camera into an image of `size`, framing G (`guide`) where it is and moved by
/// `travel`, the lights, the model and the cloth's entity; returns the image.
fn setup_scene(
    world: &mut World,
    model: &TriMesh,
    guide: &TriMesh,
    size: (u32, u32),
    travel: Vec3,
) -> Handle<Image> {
    let (width, height) = size;
    let mut image = Image::new_target_texture(width, height, TextureFormat::Rgba8UnormSrgb, None);
    image.texture_descriptor.usage |= TextureUsages::COPY_SRC;
    let target = world.resource_mut::<Assets<Image>>().add(image);
    let moved = guide.positions.iter().map(|&p| p + travel);
    let reach: Vec<Vec3> = guide.positions.iter().copied().chain(moved).collect();
    let bounds = Aabb::of(&reach).expect("G has vertices");
    let centre = 0.5 * (bounds.min + bounds.max);
    let eye = centre + Vec3::new(1.0, 0.75, 1.15).normalize() * 1.4 * bounds.diagonal();
    world.spawn((
        Camera3d::default(),
        RenderTarget::Image(target.clone().into()),
        Transform::from_translation(eye).looking_at(centre, Vec3::Y),
    ));
    lights().for_each(|light| {
        world.spawn(light);
    });
    world.insert_resource(ambient_light());
    let model = world.resource_mut::<Assets<Mesh>>().add(flat_mesh(model));
    let (model_material, cloth_material) = {
        let mut materials = world.resource_mut::<Assets<StandardMaterial>>();
        (
            materials.add(model_material()),
            materials.add(StandardMaterial {
                base_color: Color::srgba(1.0, 1.0, 1.0, 0.8),
                alpha_mode: AlphaMode::Blend,
                double_sided: true,
                cull_mode: None,
                perceptual_roughness: 0.9,
                ..default()
            }),
        )
    };
    world.spawn((ModelShown, Mesh3d(model), MeshMaterial3d(model_material)));
    let cloth = world
        .resource_mut::<Assets<Mesh>>()
        .add(Mesh::from(Cuboid::default()));
    world.spawn((ClothView, Mesh3d(cloth), MeshMaterial3d(cloth_material)));
    target
}

/// The entities a pull moves with the object: the model and the cloth.
type Moved = Or<(With<ModelShown>, With<ClothView>)>;

/// Moves the model and the cloth with the object's pose (a pull simulates the cloth in the
/// object's frame).
fn follow_pose(
    pose: Option<Single<&ObjectPose, With<HullCollider>>>,
    mut shown: Query<&mut Transform, Moved>,
) {
    let offset = pose.map_or(Vec3::ZERO, |p| p.0);
    for mut transform in &mut shown {
        transform.translation = offset;
    }
}

/// Shows the cloth as it is: each face in its patch's colour, or by its strain while pulled.
fn show_cloth(
    labels: Res<Labels>,
    limit: (Res<UncoverSettings>, Res<RelaxSettings>),
    cloth: Single<(&CoverMesh, Option<&Uncovering>, Option<&PullingOut>)>,
    view: Single<&Mesh3d, With<ClothView>>,
    mut meshes: ResMut<Assets<Mesh>>,
) {
    let (cover, test, pull) = *cloth;
    let Some(mut mesh) = meshes.get_mut(&view.0) else {
        return;
    };
    if pull.is_some() {
        *mesh = strain_mesh(&cover.cloth, limit.0.0.strain_limit(&limit.1.0));
        return;
    }
    let faces: Vec<PatchId> = match test {
        Some(test) => test
            .0
            .face_origin
            .iter()
            .map(|&f| labels.0[f as usize])
            .collect(),
        None => labels.0.clone(),
    };
    if faces.len() == cover.cloth.faces.len() {
        *mesh = patch_mesh(&cover.cloth.mesh(), faces);
    }
}
