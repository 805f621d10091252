//! The water's own textures, sized to the surface's resolution, and the
//! bind groups that read them and the caller's scene.

use onde_gpu::bindings;
use onde_gpu::render::render_texture;

use crate::pipelines::Layouts;
use crate::{FILTERED, NORMAL_FORMAT, SPLAT_DEPTH_FORMAT, SURFACE_FORMAT, THICKNESS_FORMAT};

/// The scene groups, and the views they were made from.
pub(crate) struct SceneGroups {
    pub color: wgpu::TextureView,
    pub depth: wgpu::TextureView,
    /// Group 1 of the splats: the scene's depth.
    pub splat: wgpu::BindGroup,
    /// Group 1 of the composite: the surface, normals, thickness, scene.
    pub composite: wgpu::BindGroup,
}

pub(crate) struct Targets {
    pub size: (u32, u32),
    /// Splatted distance, then filtered back and forth between the two.
    pub surface: [wgpu::TextureView; 2],
    pub normals_texture: wgpu::Texture,
    pub normals: wgpu::TextureView,
    pub thickness: wgpu::TextureView,
    pub depth: wgpu::TextureView,
    /// Each of `surface` as a source.
    pub source_groups: [wgpu::BindGroup; 2],
    /// Made again when the scene's views change.
    pub scene: Option<SceneGroups>,
}

impl Targets {
    pub fn new(device: &wgpu::Device, layouts: &Layouts, size: (u32, u32)) -> Self {
        let texture = |label, format, extra| {
            render_texture(device, label, size, format, 1, extra).create_view(&Default::default())
        };
        let sampled = wgpu::TextureUsages::TEXTURE_BINDING;
        let surface = [
            texture("water surface a", SURFACE_FORMAT, sampled),
            texture("water surface b", SURFACE_FORMAT, sampled),
        ];
        let normals_texture = render_texture(
            device,
            "water normals",
            size,
            NORMAL_FORMAT,
            1,
            sampled | wgpu::TextureUsages::COPY_SRC,
        );
        let normals = normals_texture.create_view(&Default::default());
        let thickness = texture("water thickness", THICKNESS_FORMAT, sampled);
        let depth = texture(
            "water depth",
            SPLAT_DEPTH_FORMAT,
            wgpu::TextureUsages::empty(),
        );
        let source = |view: &wgpu::TextureView| {
            let r = wgpu::BindingResource::TextureView(view);
            bindings::group(device, "water source", &layouts.texture, [r])
        };
        Self {
            size,
            source_groups: [source(&surface[0]), source(&surface[1])],
            surface,
            normals_texture,
            normals,
            thickness,
            depth,
            scene: None,
        }
    }

    /// The groups that read `color` and `depth` (`depth_stand_in` in place
    /// of the depth where shaders cannot load it), made again only when the
    /// views change.
    pub fn bind_scene(
        &mut self,
        device: &wgpu::Device,
        layouts: &Layouts,
        color: &wgpu::TextureView,
        depth: &wgpu::TextureView,
        depth_stand_in: Option<&wgpu::TextureView>,
    ) {
        if self
            .scene
            .as_ref()
            .is_some_and(|s| &s.color == color && &s.depth == depth)
        {
            return;
        }
        let view = wgpu::BindingResource::TextureView;
        let read_depth = depth_stand_in.unwrap_or(depth);
        let splat = bindings::group(
            device,
            "water scene depth",
            &layouts.scene,
            [view(read_depth)],
        );
        let composite = bindings::group(
            device,
            "water::composite inputs",
            &layouts.composite,
            [
                view(&self.surface[FILTERED]),
                view(&self.normals),
                view(&self.thickness),
                view(color),
                view(read_depth),
            ],
        );
        self.scene = Some(SceneGroups {
            color: color.clone(),
            depth: depth.clone(),
            splat,
            composite,
        });
    }
}
