//! Evaluates the GLSL mirror of `sylva_optics` (`shaders/include/optics.glsl`) on a device, so
//! that a test can compare every mirrored function with its Rust original.
//!
//! The compute shader `shaders/test/optics_mirror.comp.glsl` reads 32 words per case and writes
//! 128. Inputs (f32 values as bits): 0–3 `seed_key, stream, pixel, sample` of an `Rng`; 4–7
//! uniforms `u1..u4`; 8–10 a unit direction `n`; 11–13 a point `p`; 16–29 a `Pinhole`'s
//! position, forward, right, up, tan_half_x, tan_half_y (40 × 20 pixels); 30 a `Fisheye`'s
//! half_fov and 31 bit 0 its looking_up (same position, 24 × 24 pixels). Outputs: 0–3 the stream's
//! first four `next_u32`; 4–5 the next two `next_f32`; 6–8 `sample_cosine(n, u1, u2)`; 9–11 and
//! 12–14 `basis(n)`; 15–17 `offset_origin(p, n)`; 18–20 `facing_normal(n, normalize(p))`;
//! 21–23 `choose_lobe` with ρ = (u3/2, u4/2), τ = (0.4 u4, 0.3 u3), u = u1 (lobe 0 none, 1
//! reflect, 2 transmit; then β0, β1); 24 `reflect_probability`; 25–27 `roulette` of β = (u3,
//! u4) with u = u2 (survived, β0, β1); 28–30 `sun_bsdf(c = n.z)` (f0, f1, |c|); with the prism
//! x ∈ [−5, 15], y ∈ [2, 12], z ∈ [−1, 10]: 31–33 `wrap_point(p)` = w; 34–36 `exit(w, n)`
//! (kind 0 top, 1 bottom, 2 side; t; axis); 37–39 `wrap_through` at a side exit; with the grid of
//! 20 × 10 cells over the prism's footprint at z = 0 and c = `cell_point(pixel % 20,
//! (pixel / 20) % 10, u1, u2)`, v = `sample_cosine(+z, u3, u4)`: 40–43 periodic
//! `ortho_start(c, v)` (point, ok), 44–47 open (point, ok); 48–50 c; 51–53 `dir(1.5 u1,
//! 6 u2)`; 54 `seed_key` of the 64-bit seed (stream << 32 | seed_key word); 56–58 dp =
//! `Pinhole::ray_dir(pixel % 40, (pixel / 40) % 20, u1, u2)`; 59–62 df = `Fisheye::ray_dir(pixel
//! % 24, (pixel / 7) % 24, u1, u2)` (direction, ok); 63–64 `pixel_axis_angle` of that pixel
//! (angle, ok); 65–68 periodic and 69–72 open `camera_start(position, dp)` (point, ok); when df
//! exists, 73–76 periodic and 77–80 open `camera_start(position, df)`; 81–82
//! `refine_back(position, 100 u1, p)` (refined, back). Points and directions of a `None` are 0.

use crate::buffer::BufferDesc;
use crate::device::{Context, DeviceSelector};
use crate::error::{vkr, Error, Result};
use crate::shaders;
use ash::vk;
use gpu_allocator::MemoryLocation;

/// Words per input case.
pub const CASE_WORDS: usize = 32;
/// Words per output case.
pub const RESULT_WORDS: usize = 128;

/// Runs the mirror shader over `cases` on the device `selector` picks (layout in the module
/// documentation).
///
/// # Errors
/// Device selection errors as for [`crate::VulkanRenderer::new`]; a failed Vulkan call.
pub fn evaluate_optics_mirror(
    selector: &DeviceSelector,
    cases: &[[u32; CASE_WORDS]],
) -> Result<Vec<[u32; RESULT_WORDS]>> {
    let ctx = Context::new(selector)?;
    let d = &ctx.device;
    let n = cases.len();
    let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
    let mut input = ctx.create_buffer(BufferDesc {
        name: "mirror cases",
        size: (n * CASE_WORDS * 4) as u64,
        usage: storage,
        location: MemoryLocation::CpuToGpu,
    })?;
    let output = ctx.create_buffer(BufferDesc {
        name: "mirror results",
        size: (n * RESULT_WORDS * 4) as u64,
        usage: storage,
        location: MemoryLocation::GpuToCpu,
    })?;
    input.write(0, bytemuck::cast_slice(cases));

    let bindings = [0u32, 1].map(|b| {
        vk::DescriptorSetLayoutBinding::default()
            .binding(b)
            .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
            .descriptor_count(1)
            .stage_flags(vk::ShaderStageFlags::COMPUTE)
    });
    let mut objects = Objects {
        device: Some(d.clone()),
        ..Objects::default()
    };
    // SAFETY: valid create infos on this device; `objects` destroys everything on return.
    unsafe {
        objects.set_layout = d
            .create_descriptor_set_layout(
                &vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings),
                None,
            )
            .map_err(vkr("vkCreateDescriptorSetLayout"))?;
        let set_layouts = [objects.set_layout];
        let push = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::COMPUTE)
            .size(4)];
        objects.layout = d
            .create_pipeline_layout(
                &vk::PipelineLayoutCreateInfo::default()
                    .set_layouts(&set_layouts)
                    .push_constant_ranges(&push),
                None,
            )
            .map_err(vkr("vkCreatePipelineLayout"))?;
        let code = shaders::spirv(shaders::OPTICS_MIRROR_COMP);
        objects.module = d
            .create_shader_module(&vk::ShaderModuleCreateInfo::default().code(&code), None)
            .map_err(vkr("vkCreateShaderModule"))?;
        let stage = vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::COMPUTE)
            .module(objects.module)
            .name(c"main");
        let info = [vk::ComputePipelineCreateInfo::default()
            .stage(stage)
            .layout(objects.layout)];
        objects.pipeline = d
            .create_compute_pipelines(vk::PipelineCache::null(), &info, None)
            .map_err(|(_, r)| Error::vk("vkCreateComputePipelines", r))?[0];
        let sizes = [vk::DescriptorPoolSize::default()
            .ty(vk::DescriptorType::STORAGE_BUFFER)
            .descriptor_count(2)];
        objects.pool = d
            .create_descriptor_pool(
                &vk::DescriptorPoolCreateInfo::default()
                    .max_sets(1)
                    .pool_sizes(&sizes),
                None,
            )
            .map_err(vkr("vkCreateDescriptorPool"))?;
        let set = d
            .allocate_descriptor_sets(
                &vk::DescriptorSetAllocateInfo::default()
                    .descriptor_pool(objects.pool)
                    .set_layouts(&set_layouts),
            )
            .map_err(vkr("vkAllocateDescriptorSets"))?[0];
        let infos = [&input, &output].map(|b| {
            [vk::DescriptorBufferInfo::default()
                .buffer(b.raw)
                .range(vk::WHOLE_SIZE)]
        });
        let writes = [0usize, 1].map(|i| {
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(i as u32)
                .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                .buffer_info(&infos[i])
        });
        d.update_descriptor_sets(&writes, &[]);
        let count = n as u32;
        ctx.submit_and_wait("optics mirror", |cmd| {
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, objects.pipeline);
            d.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::COMPUTE,
                objects.layout,
                0,
                &[set],
                &[],
            );
            d.cmd_push_constants(
                cmd,
                objects.layout,
                vk::ShaderStageFlags::COMPUTE,
                0,
                &count.to_le_bytes(),
            );
            d.cmd_dispatch(cmd, count.div_ceil(64), 1, 1);
            let barrier = [vk::MemoryBarrier::default()
                .src_access_mask(vk::AccessFlags::SHADER_WRITE)
                .dst_access_mask(vk::AccessFlags::HOST_READ)];
            d.cmd_pipeline_barrier(
                cmd,
                vk::PipelineStageFlags::COMPUTE_SHADER,
                vk::PipelineStageFlags::HOST,
                vk::DependencyFlags::empty(),
                &barrier,
                &[],
                &[],
            );
        })?;
    }
    let words: &[u32] = bytemuck::cast_slice(&output.read()[..n * RESULT_WORDS * 4]);
    let out = words
        .chunks_exact(RESULT_WORDS)
        .map(|c| c.try_into().expect("chunks of RESULT_WORDS"))
        .collect();
    drop(objects);
    drop((input, output));
    Ok(out)
}

/// The compute objects, destroyed in Drop (null handles are ignored by Vulkan).
#[derive(Default)]
struct Objects {
    device: Option<ash::Device>,
    set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    module: vk::ShaderModule,
    pipeline: vk::Pipeline,
    pool: vk::DescriptorPool,
}

impl Drop for Objects {
    fn drop(&mut self) {
        if let Some(d) = &self.device {
            // SAFETY: the only submission using these objects was waited on; destroying a
            // null handle is a no-op.
            unsafe {
                d.destroy_pipeline(self.pipeline, None);
                d.destroy_shader_module(self.module, None);
                d.destroy_descriptor_pool(self.pool, None);
                d.destroy_pipeline_layout(self.layout, None);
                d.destroy_descriptor_set_layout(self.set_layout, None);
            }
        }
    }
}
