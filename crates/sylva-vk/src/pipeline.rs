//! The ray-tracing pipeline, its descriptor layout and its shader binding table.

use crate::buffer::Buffer;
use crate::device::Context;
use crate::error::{vkr, Error, Result};
use crate::shaders;
use ash::vk;
use sylva_render::PassShape;

/// Binding numbers of set 0, as `shaders/include/layout.glsl` defines them.
pub(crate) mod binding {
    pub const TLAS: u32 = 0;
    pub const PASS: u32 = 1;
    pub const MATERIALS: u32 = 2;
    pub const TRIANGLES: u32 = 3;
    pub const SUMS: u32 = 4;
    pub const COUNTS: u32 = 5;
    pub const RAYS: u32 = 6;
    pub const CAMERAS: u32 = 7;
    pub const DIRECTIONS: u32 = 8;
}

/// Storage buffers of set 0, in the order [`RtPipeline::write_descriptors`] takes them: pass,
/// materials, triangles, sums, counts, rays, cameras, directions.
pub(crate) const STORAGE_BUFFERS: usize = 8;

/// A count of a fisheye pixel outside the image circle (`COUNT_OUTSIDE` in layout.glsl).
pub(crate) const COUNT_OUTSIDE: u32 = u32::MAX;

/// Slots of the ray counter buffer (`RAY_COUNTER_SLOTS` in layout.glsl).
pub(crate) const RAY_COUNTER_SLOTS: u64 = 1024;

/// The pipeline with everything needed to launch it.
pub(crate) struct RtPipeline {
    pub pipeline: vk::Pipeline,
    pub layout: vk::PipelineLayout,
    pub set_layout: vk::DescriptorSetLayout,
    pub pool: vk::DescriptorPool,
    pub set: vk::DescriptorSet,
    pub raygen: vk::StridedDeviceAddressRegionKHR,
    pub miss: vk::StridedDeviceAddressRegionKHR,
    pub hit: vk::StridedDeviceAddressRegionKHR,
    _sbt: Buffer,
    device: ash::Device,
}

fn module(device: &ash::Device, code: &[u32]) -> Result<vk::ShaderModule> {
    let info = vk::ShaderModuleCreateInfo::default().code(code);
    // SAFETY: `code` is SPIR-V validated by spirv-val when it was committed.
    unsafe { device.create_shader_module(&info, None) }.map_err(vkr("vkCreateShaderModule"))
}

fn align_up(v: u64, a: u64) -> u64 {
    v.div_ceil(a.max(1)) * a.max(1)
}

impl RtPipeline {
    /// Creates the pipeline for passes of `shape` (the raygen shader's specialisation
    /// constants `N_BANDS` and `HAS_BRF`) from the embedded SPIR-V and fills its shader binding
    /// table. Compiled pipelines come from and go into `cache`.
    pub fn new(ctx: &Context, shape: PassShape, cache: vk::PipelineCache) -> Result<RtPipeline> {
        let d = &ctx.device;
        let rt_stages = vk::ShaderStageFlags::RAYGEN_KHR | vk::ShaderStageFlags::CLOSEST_HIT_KHR;
        let storage = |b: u32, stages: vk::ShaderStageFlags| {
            vk::DescriptorSetLayoutBinding::default()
                .binding(b)
                .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                .descriptor_count(1)
                .stage_flags(stages)
        };
        let bindings = [
            vk::DescriptorSetLayoutBinding::default()
                .binding(binding::TLAS)
                .descriptor_type(vk::DescriptorType::ACCELERATION_STRUCTURE_KHR)
                .descriptor_count(1)
                .stage_flags(vk::ShaderStageFlags::RAYGEN_KHR),
            storage(binding::PASS, vk::ShaderStageFlags::RAYGEN_KHR),
            storage(binding::MATERIALS, vk::ShaderStageFlags::RAYGEN_KHR),
            storage(binding::TRIANGLES, rt_stages),
            storage(binding::SUMS, vk::ShaderStageFlags::RAYGEN_KHR),
            storage(binding::COUNTS, vk::ShaderStageFlags::RAYGEN_KHR),
            storage(binding::RAYS, vk::ShaderStageFlags::RAYGEN_KHR),
            storage(binding::CAMERAS, vk::ShaderStageFlags::RAYGEN_KHR),
            storage(binding::DIRECTIONS, vk::ShaderStageFlags::RAYGEN_KHR),
        ];
        let set_layout_info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
        // SAFETY: valid create infos on this device; each object is destroyed in Drop.
        let set_layout = unsafe { d.create_descriptor_set_layout(&set_layout_info, None) }
            .map_err(vkr("vkCreateDescriptorSetLayout"))?;
        let push = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::RAYGEN_KHR)
            .offset(0)
            .size(std::mem::size_of::<sylva_optics::gpu::GpuLaunch>() as u32)];
        let set_layouts = [set_layout];
        let layout_info = vk::PipelineLayoutCreateInfo::default()
            .set_layouts(&set_layouts)
            .push_constant_ranges(&push);
        // SAFETY: as above.
        let layout = unsafe { d.create_pipeline_layout(&layout_info, None) }
            .map_err(vkr("vkCreatePipelineLayout"))?;
        let sizes = [
            vk::DescriptorPoolSize::default()
                .ty(vk::DescriptorType::ACCELERATION_STRUCTURE_KHR)
                .descriptor_count(1),
            vk::DescriptorPoolSize::default()
                .ty(vk::DescriptorType::STORAGE_BUFFER)
                .descriptor_count(STORAGE_BUFFERS as u32),
        ];
        let pool_info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(1)
            .pool_sizes(&sizes);
        // SAFETY: as above.
        let pool = unsafe { d.create_descriptor_pool(&pool_info, None) }
            .map_err(vkr("vkCreateDescriptorPool"))?;
        let alloc = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(pool)
            .set_layouts(&set_layouts);
        // SAFETY: the pool has room for this one set.
        let set = unsafe { d.allocate_descriptor_sets(&alloc) }
            .map_err(vkr("vkAllocateDescriptorSets"))?[0];

        let modules = [
            module(d, &shaders::spirv(shaders::PATH_RGEN))?,
            module(d, &shaders::spirv(shaders::SKY_RMISS))?,
            module(d, &shaders::spirv(shaders::SHADOW_RMISS))?,
            module(d, &shaders::spirv(shaders::HIT_RCHIT))?,
        ];
        let stage = |m: vk::ShaderModule, s: vk::ShaderStageFlags| {
            vk::PipelineShaderStageCreateInfo::default()
                .stage(s)
                .module(m)
                .name(c"main")
        };
        // constant_id 0: N_BANDS (uint), 1: HAS_BRF (bool, a VkBool32).
        let spec_entries = [0u32, 1].map(|id| {
            vk::SpecializationMapEntry::default()
                .constant_id(id)
                .offset(4 * id)
                .size(4)
        });
        let mut spec_data = [0u8; 8];
        spec_data[..4].copy_from_slice(&(shape.bands as u32).to_le_bytes());
        spec_data[4..].copy_from_slice(&vk::Bool32::from(shape.brf).to_le_bytes());
        let spec = vk::SpecializationInfo::default()
            .map_entries(&spec_entries)
            .data(&spec_data);
        let stages = [
            stage(modules[0], vk::ShaderStageFlags::RAYGEN_KHR).specialization_info(&spec),
            stage(modules[1], vk::ShaderStageFlags::MISS_KHR),
            stage(modules[2], vk::ShaderStageFlags::MISS_KHR),
            stage(modules[3], vk::ShaderStageFlags::CLOSEST_HIT_KHR),
        ];
        let general = |i: u32| {
            vk::RayTracingShaderGroupCreateInfoKHR::default()
                .ty(vk::RayTracingShaderGroupTypeKHR::GENERAL)
                .general_shader(i)
                .closest_hit_shader(vk::SHADER_UNUSED_KHR)
                .any_hit_shader(vk::SHADER_UNUSED_KHR)
                .intersection_shader(vk::SHADER_UNUSED_KHR)
        };
        let groups = [
            general(0),
            general(1),
            general(2),
            vk::RayTracingShaderGroupCreateInfoKHR::default()
                .ty(vk::RayTracingShaderGroupTypeKHR::TRIANGLES_HIT_GROUP)
                .general_shader(vk::SHADER_UNUSED_KHR)
                .closest_hit_shader(3)
                .any_hit_shader(vk::SHADER_UNUSED_KHR)
                .intersection_shader(vk::SHADER_UNUSED_KHR),
        ];
        let info = [vk::RayTracingPipelineCreateInfoKHR::default()
            .stages(&stages)
            .groups(&groups)
            .max_pipeline_ray_recursion_depth(1)
            .layout(layout)];
        // SAFETY: the stages' modules are alive; the layout matches the shaders' bindings.
        let created = unsafe {
            ctx.rt.create_ray_tracing_pipelines(
                vk::DeferredOperationKHR::null(),
                cache,
                &info,
                None,
            )
        };
        for m in modules {
            // SAFETY: modules may be destroyed once the pipeline is created.
            unsafe { d.destroy_shader_module(m, None) };
        }
        let pipeline = match created {
            Ok(p) => p[0],
            Err((_, r)) => {
                // SAFETY: nothing uses these objects yet.
                unsafe {
                    d.destroy_descriptor_pool(pool, None);
                    d.destroy_pipeline_layout(layout, None);
                    d.destroy_descriptor_set_layout(set_layout, None);
                }
                return Err(Error::vk("vkCreateRayTracingPipelinesKHR", r));
            }
        };

        // Shader binding table (VULKAN_NOTES.md): region addresses multiples of
        // shaderGroupBaseAlignment, strides multiples of shaderGroupHandleAlignment, and the
        // raygen region's size equal to its stride.
        let l = ctx.limits;
        let h = l.handle_size as u64;
        let stride = align_up(h, l.handle_alignment as u64);
        let base = l.base_alignment as u64;
        let raygen_off = 0u64;
        let miss_off = align_up(raygen_off + stride, base);
        let hit_off = align_up(miss_off + 2 * stride, base);
        let total = hit_off + stride;
        let n_groups = groups.len() as u32;
        // SAFETY: the pipeline has `n_groups` groups; the data size is n_groups × handle size.
        let handles = unsafe {
            ctx.rt.get_ray_tracing_shader_group_handles(
                pipeline,
                0,
                n_groups,
                (n_groups as u64 * h) as usize,
            )
        };
        let handles = match handles {
            Ok(hs) => hs,
            Err(r) => {
                // SAFETY: nothing uses these objects yet.
                unsafe {
                    d.destroy_pipeline(pipeline, None);
                    d.destroy_descriptor_pool(pool, None);
                    d.destroy_pipeline_layout(layout, None);
                    d.destroy_descriptor_set_layout(set_layout, None);
                }
                return Err(Error::vk("vkGetRayTracingShaderGroupHandlesKHR", r));
            }
        };
        let pipeline_guard = PipelineParts {
            pipeline,
            layout,
            set_layout,
            pool,
            device: d.clone(),
        };
        // The allocator honours only the buffer's memory alignment, so the table starts at the
        // first address in the buffer that is a multiple of shaderGroupBaseAlignment.
        let sbt = ctx.create_buffer(crate::buffer::BufferDesc::gpu_only(
            "sbt",
            total + base,
            vk::BufferUsageFlags::SHADER_BINDING_TABLE_KHR | vk::BufferUsageFlags::TRANSFER_DST,
        ))?;
        let start = align_up(sbt.address, base) - sbt.address;
        let mut table = vec![0u8; (total + base) as usize];
        for (off, group) in [
            (raygen_off, 0usize),
            (miss_off, 1),
            (miss_off + stride, 2),
            (hit_off, 3),
        ] {
            let at = (start + off) as usize;
            table[at..at + h as usize]
                .copy_from_slice(&handles[group * h as usize..(group + 1) * h as usize]);
        }
        let mut staging = ctx.create_buffer(crate::buffer::BufferDesc::upload(
            "sbt staging",
            table.len() as u64,
        ))?;
        staging.write(0, &table);
        ctx.submit_and_wait("SBT upload", |cmd| {
            let region = [vk::BufferCopy::default().size(table.len() as u64)];
            // SAFETY: both buffers are alive and large enough.
            unsafe { d.cmd_copy_buffer(cmd, staging.raw, sbt.raw, &region) };
        })?;
        let addr = sbt.address + start;
        let region = |off: u64, size: u64| {
            vk::StridedDeviceAddressRegionKHR::default()
                .device_address(addr + off)
                .stride(stride)
                .size(size)
        };
        let parts = pipeline_guard.into_inner();
        Ok(RtPipeline {
            pipeline: parts.0,
            layout: parts.1,
            set_layout: parts.2,
            pool: parts.3,
            set,
            raygen: region(raygen_off, stride),
            miss: region(miss_off, 2 * stride),
            hit: region(hit_off, stride),
            _sbt: sbt,
            device: d.clone(),
        })
    }

    /// Points the descriptor set at this render's resources.
    pub fn write_descriptors(
        &self,
        tlas: vk::AccelerationStructureKHR,
        buffers: [&Buffer; STORAGE_BUFFERS],
    ) {
        let tlases = [tlas];
        let mut as_write = vk::WriteDescriptorSetAccelerationStructureKHR::default()
            .acceleration_structures(&tlases);
        let infos: Vec<[vk::DescriptorBufferInfo; 1]> = buffers
            .iter()
            .map(|b| {
                [vk::DescriptorBufferInfo::default()
                    .buffer(b.raw)
                    .offset(0)
                    .range(vk::WHOLE_SIZE)]
            })
            .collect();
        let mut writes = vec![vk::WriteDescriptorSet::default()
            .dst_set(self.set)
            .dst_binding(binding::TLAS)
            .descriptor_type(vk::DescriptorType::ACCELERATION_STRUCTURE_KHR)
            // VULKAN_NOTES.md: ash derives the count only from buffer or image infos.
            .descriptor_count(1)
            .push_next(&mut as_write)];
        let order = [
            binding::PASS,
            binding::MATERIALS,
            binding::TRIANGLES,
            binding::SUMS,
            binding::COUNTS,
            binding::RAYS,
            binding::CAMERAS,
            binding::DIRECTIONS,
        ];
        for (b, info) in order.iter().zip(&infos) {
            writes.push(
                vk::WriteDescriptorSet::default()
                    .dst_set(self.set)
                    .dst_binding(*b)
                    .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                    .buffer_info(info),
            );
        }
        // SAFETY: the set is not in use by pending work (every submission is waited on); the
        // resources outlive the launches that use them.
        unsafe { self.device.update_descriptor_sets(&writes, &[]) };
    }
}

/// Pipeline objects destroyed on early return, released into RtPipeline on success.
struct PipelineParts {
    pipeline: vk::Pipeline,
    layout: vk::PipelineLayout,
    set_layout: vk::DescriptorSetLayout,
    pool: vk::DescriptorPool,
    device: ash::Device,
}

impl PipelineParts {
    fn into_inner(
        self,
    ) -> (
        vk::Pipeline,
        vk::PipelineLayout,
        vk::DescriptorSetLayout,
        vk::DescriptorPool,
    ) {
        let parts = (self.pipeline, self.layout, self.set_layout, self.pool);
        std::mem::forget(self);
        parts
    }
}

impl Drop for PipelineParts {
    fn drop(&mut self) {
        // SAFETY: reached only when pipeline creation failed part-way; nothing uses them.
        unsafe {
            self.device.destroy_pipeline(self.pipeline, None);
            self.device.destroy_descriptor_pool(self.pool, None);
            self.device.destroy_pipeline_layout(self.layout, None);
            self.device
                .destroy_descriptor_set_layout(self.set_layout, None);
        }
    }
}

impl Drop for RtPipeline {
    fn drop(&mut self) {
        // SAFETY: the renderer waits for all work before dropping; the SBT buffer goes after.
        unsafe {
            self.device.destroy_pipeline(self.pipeline, None);
            self.device.destroy_descriptor_pool(self.pool, None);
            self.device.destroy_pipeline_layout(self.layout, None);
            self.device
                .destroy_descriptor_set_layout(self.set_layout, None);
        }
    }
}
