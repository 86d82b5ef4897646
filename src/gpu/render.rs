//! Stage `render`: frames drawn by a render pass into an offscreen texture
//! (`shaders/render.wgsl`), read back and encoded by `image`. The frame's
//! shapes come from the same layout the CPU rasteriser fills
//! (`output::frames::layout`), so both give the same picture; the colour bar
//! and the time label are drawn over the read-back image.

use super::GpuContext;
use crate::error::{Error, Result};
use crate::output::frames::Layout;
use image::RgbImage;

/// One shape as the vertex shader reads it (24 bytes, instance step).
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ShapeVertex {
    /// One end, pixels.
    pub a: [f32; 2],
    /// The other end.
    pub b: [f32; 2],
    /// Radius.
    pub r: f32,
    /// RGBA8, red in the low byte (`unpack4x8unorm`).
    pub color: u32,
}

const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// A render pipeline and an offscreen target of one size.
pub struct FrameRenderer {
    ctx: GpuContext,
    pipeline: wgpu::RenderPipeline,
    bind: wgpu::BindGroup,
    target: wgpu::Texture,
    readback: wgpu::Buffer,
    size: (u32, u32),
    row_bytes: u32,
}

impl FrameRenderer {
    /// Build the pipeline and a `size` target on its own device.
    pub fn new(size: (u32, u32)) -> Result<FrameRenderer> {
        let ctx = GpuContext::new()?;
        let dev = &ctx.device;
        let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("rbc.render"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/render.wgsl").into()),
        });
        let bgl = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("rbc.render"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let layout = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("rbc.render"),
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });
        let attrs =
            wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x2, 2 => Float32, 3 => Uint32];
        let pipeline = dev.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("rbc.render"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<ShapeVertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Instance,
                    attributes: &attrs,
                })],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let view_buf = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("rbc.render.view"),
            size: 16,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("rbc.render"),
            layout: &bgl,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: view_buf.as_entire_binding(),
            }],
        });
        let target = dev.create_texture(&wgpu::TextureDescriptor {
            label: Some("rbc.render.target"),
            size: wgpu::Extent3d {
                width: size.0,
                height: size.1,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        // Rows of a texture copy are padded to 256 bytes.
        let row_bytes = (4 * size.0).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
            * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let readback = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("rbc.render.readback"),
            size: row_bytes as u64 * size.1 as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        ctx.queue.write_buffer(
            &view_buf,
            0,
            bytemuck::cast_slice(&[size.0 as f32, size.1 as f32, 0.0, 0.0]),
        );
        Ok(FrameRenderer {
            ctx,
            pipeline,
            bind,
            target,
            readback,
            size,
            row_bytes,
        })
    }

    /// The adapter it draws on.
    pub fn adapter(&self) -> &str {
        &self.ctx.adapter
    }

    /// Fill a layout's shapes on the GPU, onto white, and read the image back.
    pub fn rasterise(&self, l: &Layout) -> Result<RgbImage> {
        if l.size != self.size {
            return Err(Error::Backend(format!(
                "frame renderer built for {}x{}, asked for {}x{}",
                self.size.0, self.size.1, l.size.0, l.size.1
            )));
        }
        let dev = &self.ctx.device;
        let mut shapes: Vec<ShapeVertex> = l
            .shapes
            .iter()
            .map(|s| ShapeVertex {
                a: [s.a[0] as f32, s.a[1] as f32],
                b: [s.b[0] as f32, s.b[1] as f32],
                r: s.r as f32,
                color: u32::from_le_bytes([s.col[0], s.col[1], s.col[2], 255]),
            })
            .collect();
        let count = shapes.len() as u32;
        if shapes.is_empty() {
            // A vertex buffer may not be empty; nothing is drawn from it.
            shapes.push(<ShapeVertex as bytemuck::Zeroable>::zeroed());
        }
        let vb = wgpu::util::DeviceExt::create_buffer_init(
            dev,
            &wgpu::util::BufferInitDescriptor {
                label: Some("rbc.render.shapes"),
                contents: bytemuck::cast_slice(&shapes),
                usage: wgpu::BufferUsages::VERTEX,
            },
        );
        let view = self
            .target
            .create_view(&wgpu::TextureViewDescriptor::default());
        let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("rbc.render"),
        });
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("render"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &self.bind, &[]);
            pass.set_vertex_buffer(0, vb.slice(..));
            pass.draw(0..6, 0..count);
        }
        enc.copy_texture_to_buffer(
            self.target.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.row_bytes),
                    rows_per_image: Some(self.size.1),
                },
            },
            wgpu::Extent3d {
                width: self.size.0,
                height: self.size.1,
                depth_or_array_layers: 1,
            },
        );
        self.ctx.queue.submit(Some(enc.finish()));
        self.readback
            .slice(..)
            .map_async(wgpu::MapMode::Read, |_| {});
        let _ = dev.poll(wgpu::PollType::wait_indefinitely());
        let (w, h) = self.size;
        let mut img = RgbImage::new(w, h);
        {
            let data = self
                .readback
                .slice(..)
                .get_mapped_range()
                .map_err(|e| Error::Backend(format!("frame readback: {e}")))?;
            for y in 0..h {
                let row = &data[(y * self.row_bytes) as usize..];
                for x in 0..w {
                    let p = &row[(4 * x) as usize..(4 * x + 3) as usize];
                    img.put_pixel(x, y, image::Rgb([p[0], p[1], p[2]]));
                }
            }
        }
        self.readback.unmap();
        Ok(img)
    }
}
