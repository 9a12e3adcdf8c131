//! The 3D scene: camera, lights, and the model and cover meshes kept in step with the workspace.

use super::{ViewOptions, Workspace};
use crate::mesh::{Aabb, TriMesh};
use crate::segment::PatchId;
use bevy::asset::RenderAssetUsages;
use bevy::camera::visibility::RenderLayers;
use bevy::camera::{CameraOutputMode, ClearColorConfig, Viewport};
use bevy::mesh::{Indices, PrimitiveTopology};
use bevy::prelude::*;
use bevy::render::render_resource::BlendState;
use bevy::window::PrimaryWindow;
use bevy_egui::{EguiGlobalSettings, PrimaryEguiContext};
use bevy_panorbit_camera::PanOrbitCamera;

/// The model's mesh entity.
#[derive(Component)]
pub struct ModelView;

/// The cover surface entity.
#[derive(Component)]
pub struct CoverSurface;

/// The cover wireframe entity.
#[derive(Component)]
pub struct CoverWireframe;

/// The seams between patches, drawn as lines.
#[derive(Component)]
pub struct SeamLines;

/// The cover's two looks: one colour, or coloured by patch (vertex colours on white).
#[derive(Resource)]
pub struct CoverMaterials {
    /// Before segmentation.
    pub plain: Handle<StandardMaterial>,
    /// With a colour per patch.
    pub patches: Handle<StandardMaterial>,
}

/// A grid on the ground plane under the model, for scale and orientation.
#[derive(Component)]
pub struct GroundGrid;

/// Width of the side panel in logical pixels, written by the panel, read for the viewport.
#[derive(Resource, Default)]
pub struct PanelWidth(pub f32);

/// Spawns the cameras (the 3D view, and one that only draws the panels over the whole
/// window), the lights and the (empty) mesh entities.
pub fn setup(
    mut commands: Commands,
    mut materials: ResMut<Assets<StandardMaterial>>,
    mut egui_settings: ResMut<EguiGlobalSettings>,
) {
    commands.init_resource::<PanelWidth>();
    // The panels get their own camera, so the 3D camera's viewport can leave room for them.
    egui_settings.auto_create_primary_context = false;
    commands.spawn((
        PrimaryEguiContext,
        Camera3d::default(),
        RenderLayers::none(),
        Camera {
            order: 1,
            output_mode: CameraOutputMode::Write {
                blend_state: Some(BlendState::ALPHA_BLENDING),
                clear_color: ClearColorConfig::None,
            },
            clear_color: ClearColorConfig::Custom(Color::NONE),
            ..default()
        },
    ));
    commands.spawn((
        Camera3d::default(),
        Transform::from_xyz(250.0, 200.0, 300.0).looking_at(Vec3::ZERO, Vec3::Y),
        PanOrbitCamera {
            button_pan: MouseButton::Right,
            button_orbit: MouseButton::Left,
            ..default()
        },
    ));
    lights().for_each(|light| {
        commands.spawn(light);
    });
    commands.insert_resource(ambient_light());
    commands.spawn((ModelView, MeshMaterial3d(materials.add(model_material()))));
    let cover_material = |base_color: Color| StandardMaterial {
        base_color,
        alpha_mode: AlphaMode::Blend,
        double_sided: true,
        cull_mode: None,
        perceptual_roughness: 0.9,
        ..default()
    };
    let cover_materials = CoverMaterials {
        plain: materials.add(cover_material(Color::srgba(0.35, 0.6, 0.95, 0.55))),
        patches: materials.add(cover_material(Color::srgba(1.0, 1.0, 1.0, 0.55))),
    };
    commands.spawn((CoverSurface, MeshMaterial3d(cover_materials.plain.clone())));
    commands.insert_resource(cover_materials);
    commands.spawn((
        SeamLines,
        MeshMaterial3d(materials.add(StandardMaterial {
            base_color: Color::srgb(1.0, 0.55, 0.1),
            unlit: true,
            ..default()
        })),
    ));
    commands.spawn((
        GroundGrid,
        MeshMaterial3d(materials.add(StandardMaterial {
            base_color: Color::srgb(0.32, 0.34, 0.38),
            unlit: true,
            ..default()
        })),
    ));
    commands.spawn((
        CoverWireframe,
        MeshMaterial3d(materials.add(StandardMaterial {
            base_color: Color::srgb(0.85, 0.92, 1.0),
            unlit: true,
            ..default()
        })),
    ));
}

/// The view's key and fill lights (the recording's too).
pub fn lights() -> impl Iterator<Item = (DirectionalLight, Transform)> {
    [
        (9000.0, Vec3::new(1.0, 2.0, 1.5)),
        (2500.0, Vec3::new(-1.5, 0.5, -1.0)),
    ]
    .into_iter()
    .map(|(illuminance, from)| {
        let light = DirectionalLight {
            illuminance,
            ..default()
        };
        (
            light,
            Transform::from_translation(from).looking_at(Vec3::ZERO, Vec3::Y),
        )
    })
}

/// The view's ambient light.
pub fn ambient_light() -> GlobalAmbientLight {
    GlobalAmbientLight {
        brightness: 300.0,
        ..default()
    }
}

/// The model's look.
pub fn model_material() -> StandardMaterial {
    StandardMaterial {
        base_color: Color::srgb(0.78, 0.62, 0.42),
        perceptual_roughness: 0.7,
        ..default()
    }
}

/// A flat-shaded triangle mesh (each face its own vertices), as polygon soups want.
pub fn flat_mesh(mesh: &TriMesh) -> Mesh {
    let mut positions = Vec::with_capacity(mesh.faces.len() * 3);
    let mut normals = Vec::with_capacity(mesh.faces.len() * 3);
    for f in 0..mesh.faces.len() {
        let tri = mesh.triangle(f);
        let n = crate::mesh::triangle_normal(tri);
        for p in tri {
            positions.push(p.to_array());
            normals.push(n.to_array());
        }
    }
    Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::default(),
    )
    .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, positions)
    .with_inserted_attribute(Mesh::ATTRIBUTE_NORMAL, normals)
}

/// A smooth-shaded triangle mesh sharing vertices.
pub fn smooth_mesh(mesh: &TriMesh) -> Mesh {
    let positions: Vec<[f32; 3]> = mesh.positions.iter().map(|p| p.to_array()).collect();
    let normals: Vec<[f32; 3]> = mesh.vertex_normals().iter().map(|n| n.to_array()).collect();
    Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::default(),
    )
    .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, positions)
    .with_inserted_attribute(Mesh::ATTRIBUTE_NORMAL, normals)
    .with_inserted_indices(Indices::U32(mesh.faces.iter().flatten().copied().collect()))
}

/// The edges of a mesh as a line list.
pub fn edge_lines(mesh: &TriMesh) -> Mesh {
    lines(mesh, &mesh.edges())
}

/// Some edges of a mesh as a line list.
pub fn lines(mesh: &TriMesh, edges: &[[u32; 2]]) -> Mesh {
    let positions: Vec<[f32; 3]> = mesh.positions.iter().map(|p| p.to_array()).collect();
    let normals = vec![[0.0, 1.0, 0.0]; positions.len()];
    Mesh::new(PrimitiveTopology::LineList, RenderAssetUsages::default())
        .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, positions)
        .with_inserted_attribute(Mesh::ATTRIBUTE_NORMAL, normals)
        .with_inserted_indices(Indices::U32(edges.iter().flatten().copied().collect()))
}

/// A square grid of lines on the plane y = `height`, centred on `centre`, `cells` cells of
/// `step` across: the ground the model stands on.
pub fn ground_grid(centre: Vec3, height: f32, step: f32, cells: i32) -> Mesh {
    let half = step * cells as f32 / 2.0;
    let mut positions = Vec::new();
    for i in 0..=cells {
        let t = -half + step * i as f32;
        positions.push([centre.x + t, height, centre.z - half]);
        positions.push([centre.x + t, height, centre.z + half]);
        positions.push([centre.x - half, height, centre.z + t]);
        positions.push([centre.x + half, height, centre.z + t]);
    }
    let normals = vec![[0.0, 1.0, 0.0]; positions.len()];
    Mesh::new(PrimitiveTopology::LineList, RenderAssetUsages::default())
        .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, positions)
        .with_inserted_attribute(Mesh::ATTRIBUTE_NORMAL, normals)
}

/// Replaces the model mesh when a new model arrives, puts the ground grid under it and frames
/// the camera on it.
pub fn show_model(
    workspace: Res<Workspace>,
    mut seen: Local<u64>,
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    model: Single<Entity, With<ModelView>>,
    grid: Single<Entity, With<GroundGrid>>,
    mut camera: Single<&mut PanOrbitCamera>,
) {
    if *seen == workspace.model_generation {
        return;
    }
    *seen = workspace.model_generation;
    let mesh = TriMesh {
        positions: workspace.points.clone(),
        faces: workspace.triangles.clone(),
    };
    if mesh.faces.is_empty() {
        commands.entity(*model).remove::<Mesh3d>();
    } else {
        commands
            .entity(*model)
            .insert(Mesh3d(meshes.add(flat_mesh(&mesh))));
    }
    if let Some(bbox) = Aabb::of(&workspace.points) {
        let centre = 0.5 * (bbox.min + bbox.max);
        // Grid lines at a round number of millimetres, about 20 cells across the model.
        let step = 10f32.powf((bbox.diagonal().max(1e-3) / 10.0).log10().floor());
        commands.entity(*grid).insert(Mesh3d(
            meshes.add(ground_grid(centre, bbox.min.y, step, 40)),
        ));
        camera.target_focus = centre;
        camera.target_radius = 1.4 * bbox.diagonal().max(1e-3);
        camera.target_yaw = 0.6;
        camera.target_pitch = 0.45;
        camera.force_update = true;
    }
}

/// How many times the model's size a new cover must be for the view to frame it instead.
const FRAME_COVER_ABOVE: f32 = 1.5;

/// Replaces the cover meshes when a new cover or new patches are ready: coloured by patch,
/// with the seams drawn, once segmented; frames a new cover much larger than its model.
#[expect(
    clippy::too_many_arguments,
    reason = "a Bevy system: one parameter per resource and entity it touches"
)]
pub fn show_cover(
    workspace: Res<Workspace>,
    mut seen: Local<(u64, u64, bool)>,
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    materials: Res<CoverMaterials>,
    surface: Single<Entity, With<CoverSurface>>,
    wireframe: Single<Entity, With<CoverWireframe>>,
    seam_lines: Single<Entity, With<SeamLines>>,
    mut camera: Single<&mut PanOrbitCamera>,
) {
    // The preview draws the cloth over these meshes; turning it off redraws C0.
    let now = (
        workspace.cover_generation,
        workspace.segmentation_generation,
        workspace.preview,
    );
    if *seen == now {
        return;
    }
    let new_cover = seen.0 != now.0;
    *seen = now;
    let Some(geometry) = &workspace.geometry else {
        for entity in [*surface, *wireframe, *seam_lines] {
            commands.entity(entity).remove::<Mesh3d>();
        }
        return;
    };
    let cover = &geometry.target;
    // A cover much larger than its model (a small object, or one read in the wrong unit,
    // under the play) would fill the view framed on the model: frame the cover instead.
    if let (true, Some(around), Some(model)) = (
        new_cover,
        Aabb::of(&cover.positions),
        Aabb::of(&workspace.points),
    ) && around.diagonal() > FRAME_COVER_ABOVE * model.diagonal()
    {
        camera.target_focus = 0.5 * (around.min + around.max);
        camera.target_radius = 1.4 * around.diagonal();
        camera.force_update = true;
    }
    commands
        .entity(*wireframe)
        .insert(Mesh3d(meshes.add(edge_lines(cover))));
    match &workspace.segmentation {
        Some(segmentation) => {
            commands.entity(*surface).insert((
                Mesh3d(meshes.add(patch_mesh(cover, segmentation.labels.iter().copied()))),
                MeshMaterial3d(materials.patches.clone()),
            ));
            let seams = crate::segment::seams(cover, segmentation);
            let edges: Vec<[u32; 2]> = seams.iter().flat_map(|s| s.edges.iter().copied()).collect();
            commands
                .entity(*seam_lines)
                .insert(Mesh3d(meshes.add(lines(cover, &edges))));
        }
        None => {
            commands.entity(*surface).insert((
                Mesh3d(meshes.add(smooth_mesh(cover))),
                MeshMaterial3d(materials.plain.clone()),
            ));
            commands.entity(*seam_lines).remove::<Mesh3d>();
        }
    }
}

/// A distinct colour for patch `index`, from a palette of twelve that stay apart.
pub fn patch_colour(index: u32) -> Color {
    const PALETTE: [(u8, u8, u8); 12] = [
        (230, 97, 92),
        (93, 173, 226),
        (120, 200, 120),
        (245, 190, 80),
        (175, 122, 197),
        (72, 201, 176),
        (240, 150, 190),
        (160, 160, 80),
        (110, 130, 220),
        (220, 140, 90),
        (150, 210, 230),
        (200, 200, 200),
    ];
    let (r, g, b) = PALETTE[index as usize % PALETTE.len()];
    Color::srgb_u8(r, g, b)
}

/// The cover flat-shaded with each face in its patch's colour.
pub fn patch_mesh(mesh: &TriMesh, labels: impl IntoIterator<Item = PatchId>) -> Mesh {
    let colours: Vec<[f32; 4]> = labels
        .into_iter()
        .flat_map(|label| [patch_colour(label.0).to_linear().to_f32_array(); 3])
        .collect();
    flat_mesh(mesh).with_inserted_attribute(Mesh::ATTRIBUTE_COLOR, colours)
}

/// The cloth as a flat-shaded mesh, each face coloured by its most stretched edge against its
/// rest triangle: white at rest (or slack), red at `limit` and past it.
pub fn strain_mesh(cloth: &crate::cloth::Cloth, limit: f32) -> Mesh {
    let white = LinearRgba::WHITE.to_f32_array();
    let red = LinearRgba::rgb(0.9, 0.05, 0.05).to_f32_array();
    let colours: Vec<[f32; 4]> = cloth
        .faces
        .iter()
        .zip(&cloth.rest)
        .flat_map(|(face, rest)| {
            let strain = (0..3)
                .map(|k| {
                    let [a, b] = [face[(k + 1) % 3], face[(k + 2) % 3]];
                    let length = cloth.positions[a as usize].distance(cloth.positions[b as usize]);
                    length
                        / rest[(k + 1) % 3]
                            .distance(rest[(k + 2) % 3])
                            .max(f32::MIN_POSITIVE)
                        - 1.0
                })
                .fold(0.0f32, f32::max);
            let t = (strain / limit.max(f32::MIN_POSITIVE)).clamp(0.0, 1.0);
            let colour: [f32; 4] = std::array::from_fn(|i| white[i] + (red[i] - white[i]) * t);
            [colour; 3]
        })
        .collect();
    flat_mesh(&cloth.mesh()).with_inserted_attribute(Mesh::ATTRIBUTE_COLOR, colours)
}

/// Shows or hides the model and the cover layers, sets the cover's opacity, and keeps the 3D
/// viewport to the right of the side panel.
#[expect(
    clippy::type_complexity,
    reason = "a Bevy system: the four layers' visibilities, one query each"
)]
pub fn apply_view_options(
    view: Res<ViewOptions>,
    panel: Option<Res<PanelWidth>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    cover_materials: Res<CoverMaterials>,
    mut layers: ParamSet<(
        Single<&mut Visibility, With<ModelView>>,
        Single<&mut Visibility, With<CoverSurface>>,
        Single<&mut Visibility, With<CoverWireframe>>,
        Single<&mut Visibility, With<SeamLines>>,
    )>,
    mut camera: Single<&mut Camera, With<PanOrbitCamera>>,
    window: Single<&Window, With<PrimaryWindow>>,
) {
    let shown = |on: bool| {
        if on {
            Visibility::Inherited
        } else {
            Visibility::Hidden
        }
    };
    **layers.p0() = shown(view.show_model);
    **layers.p1() = shown(view.cover_surface);
    **layers.p2() = shown(view.cover_wireframe);
    **layers.p3() = shown(view.show_patches);
    if view.is_changed() {
        for handle in [&cover_materials.plain, &cover_materials.patches] {
            if let Some(mut material) = materials.get_mut(handle) {
                material.base_color.set_alpha(view.cover_opacity);
            }
        }
    }
    let left = (panel.map_or(0.0, |p| p.0) * window.scale_factor()) as u32;
    let size = UVec2::new(
        window.physical_width().saturating_sub(left),
        window.physical_height(),
    );
    if size.x > 0 && size.y > 0 {
        camera.viewport = Some(Viewport {
            physical_position: UVec2::new(left, 0),
            physical_size: size,
            ..default()
        });
    }
}
