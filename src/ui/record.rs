//! Recording the uncovering test without a window: the simulation's plugins in an app with
//! Bevy's renderer but no window, a camera rendering into an image, and a screenshot of that
//! image taken at every iteration of the test (at fixed simulation steps, so the same design
//! gives the same video). Each frame is stamped with the iteration, the covered count and, on
//! the last, the verdict, and written by [`crate::video::VideoWriter`].

use super::opening::draw_cut;
use super::scene::{ambient_light, flat_mesh, lights, model_material, patch_mesh};
use crate::cloth::uncover::{Uncover, Verdict};
use crate::mesh::{Aabb, TriMesh};
use crate::segment::PatchId;
use crate::sim::SimPlugin;
use crate::sim::cloth::CoverMesh;
use crate::sim::uncover::{HeadlessTest, Uncovering};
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

/// The overlay of each frame asked for, in order: iteration, covered, of how many, verdict.
type Captions = Arc<Mutex<Vec<(String, Option<String>)>>>;

/// The frames that arrived, in order.
type Frames = Arc<Mutex<Vec<Frame>>>;

/// The cloth's mesh entity.
#[derive(Component)]
struct ClothView;

/// Runs the test of `recording` to its verdict, rendering a frame after every
/// iteration, and writes them to `out` at `fps`. Returns the finished test and the frame count;
/// an error names `out`.
pub fn record_uncovering(
    recording: Recording,
    out: &Path,
    fps: u32,
) -> Result<(Uncover, usize), String> {
    let (width, height) = recording.size;
    let mut writer = VideoWriter::create(out, width, height, fps).map_err(|e| e.to_string())?;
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
    .insert_resource(Labels(recording.labels.to_vec()))
    .add_systems(Update, (show_cloth, draw_cut).chain());
    app.finish();
    app.cleanup();
    let (gizmos, _) = app
        .world_mut()
        .resource_mut::<GizmoConfigStore>()
        .into_inner()
        .config_mut::<DefaultGizmoConfigGroup>();
    gizmos.line.width = 4.0;
    let target = setup_scene(app.world_mut(), &recording);
    let (cover, cap) =
        (recording.test.set_up(&mut app)).map_err(|e| format!("{}: {e}", out.display()))?;
    let (captions, frames): (Captions, Frames) = Default::default();
    let arrived = frames.clone();
    let mut shown = None;
    for _ in 0..cap {
        app.update();
        let Some(test) = app.world().get::<Uncovering>(cover) else {
            continue;
        };
        let (iteration, finished) = (test.0.iterations(), test.0.verdict.is_some());
        if shown != Some(iteration) || finished {
            shown = Some(iteration);
            captions.lock().expect("captions").push(caption(&test.0));
            let (captions, arrived) = (captions.clone(), arrived.clone());
            app.world_mut()
                .spawn(Screenshot::image(target.clone()))
                .observe(move |captured: On<ScreenshotCaptured>| {
                    let mut arrived = arrived.lock().expect("frames");
                    let caption = captions.lock().expect("captions")[arrived.len()].clone();
                    let mut frame = to_frame(&captured.image);
                    stamp_caption(&mut frame, caption);
                    arrived.push(frame);
                });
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
    let asked = captions.lock().expect("captions").len();
    for _ in 0..30 {
        if frames.lock().expect("frames").len() >= asked {
            break;
        }
        app.update(); // screenshots arrive a frame or two later
    }
    let frames = std::mem::take(&mut *frames.lock().expect("frames"));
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
    Ok((test, frames.len()))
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

/// The camera into an image, the lights, the model and the cloth's entity; returns the image.
fn setup_scene(world: &mut World, recording: &Recording) -> Handle<Image> {
    let (width, height) = recording.size;
    let mut image = Image::new_target_texture(width, height, TextureFormat::Rgba8UnormSrgb, None);
    image.texture_descriptor.usage |= TextureUsages::COPY_SRC;
    let target = world.resource_mut::<Assets<Image>>().add(image);
    let bounds = Aabb::of(&recording.test.guide.positions).expect("G has vertices");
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
    let model = world
        .resource_mut::<Assets<Mesh>>()
        .add(flat_mesh(recording.model));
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
    world.spawn((Mesh3d(model), MeshMaterial3d(model_material)));
    let cloth = world
        .resource_mut::<Assets<Mesh>>()
        .add(Mesh::from(Cuboid::default()));
    world.spawn((ClothView, Mesh3d(cloth), MeshMaterial3d(cloth_material)));
    target
}

/// Shows the cloth as it is, each face in its patch's colour.
fn show_cloth(
    labels: Res<Labels>,
    cloth: Single<(&CoverMesh, Option<&Uncovering>)>,
    view: Single<&Mesh3d, With<ClothView>>,
    mut meshes: ResMut<Assets<Mesh>>,
) {
    let (cover, test) = *cloth;
    let faces: Vec<PatchId> = match test {
        Some(test) => test
            .0
            .face_origin
            .iter()
            .map(|&f| labels.0[f as usize])
            .collect(),
        None => labels.0.clone(),
    };
    if faces.len() == cover.cloth.faces.len()
        && let Some(mut mesh) = meshes.get_mut(&view.0)
    {
        *mesh = patch_mesh(&cover.cloth.mesh(), faces);
    }
}
