//! Acceleration structures: one compacted BLAS per unique mesh, one TLAS over the traced
//! instances (periodic ghosts included).

use crate::buffer::{Accel, Buffer, BufferDesc};
use crate::device::Context;
use crate::error::{vkr, Error, Result};
use ash::vk;
use sylva_scene::{Instance, Mesh};

/// The meshes' vertices and indices on the device, concatenated.
pub(crate) struct Geometry {
    pub vertices: Buffer,
    pub indices: Buffer,
    /// Per mesh: (first vertex, first index, triangle count).
    pub ranges: Vec<(u64, u64, u32)>,
}

/// Uploads every mesh's positions and triangles into two device-local buffers.
pub(crate) fn upload_geometry(ctx: &Context, meshes: &[Mesh]) -> Result<Geometry> {
    let mut positions: Vec<[f32; 3]> = Vec::new();
    let mut indices: Vec<u32> = Vec::new();
    let mut ranges = Vec::with_capacity(meshes.len());
    for m in meshes {
        if m.triangles.len() as u64 > ctx.limits.max_primitives {
            return Err(Error::Limit(format!(
                "mesh `{}` has {} triangles; the device allows {} per BLAS",
                m.name,
                m.triangles.len(),
                ctx.limits.max_primitives
            )));
        }
        ranges.push((
            positions.len() as u64,
            indices.len() as u64,
            m.triangles.len() as u32,
        ));
        positions.extend(m.positions.iter().map(|p| p.to_array()));
        indices.extend(m.triangles.iter().flatten());
    }
    let input = vk::BufferUsageFlags::ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_KHR;
    let vertices = ctx.upload_buffer("vertices", bytemuck::cast_slice(&positions), input)?;
    let indices = ctx.upload_buffer("indices", bytemuck::cast_slice(&indices), input)?;
    Ok(Geometry {
        vertices,
        indices,
        ranges,
    })
}

fn align_up(v: u64, a: u64) -> u64 {
    v.div_ceil(a.max(1)) * a.max(1)
}

/// A scratch buffer of at least `size` bytes whose returned address honours the device's
/// `minAccelerationStructureScratchOffsetAlignment` (VULKAN_NOTES.md: the allocator only honours
/// the memory requirement's alignment, so over-allocate and round up).
fn scratch(ctx: &Context, size: u64) -> Result<(Buffer, u64)> {
    let a = ctx.limits.scratch_alignment.max(1);
    let b = ctx.create_buffer(BufferDesc::gpu_only(
        "scratch",
        size + a,
        vk::BufferUsageFlags::STORAGE_BUFFER,
    ))?;
    let addr = align_up(b.address, a);
    Ok((b, addr))
}

fn build_barrier(ctx: &Context, cmd: vk::CommandBuffer) {
    let barrier = [vk::MemoryBarrier::default()
        .src_access_mask(vk::AccessFlags::ACCELERATION_STRUCTURE_WRITE_KHR)
        .dst_access_mask(
            vk::AccessFlags::ACCELERATION_STRUCTURE_READ_KHR
                | vk::AccessFlags::ACCELERATION_STRUCTURE_WRITE_KHR,
        )];
    // SAFETY: a plain memory barrier in a recording command buffer.
    unsafe {
        ctx.device.cmd_pipeline_barrier(
            cmd,
            vk::PipelineStageFlags::ACCELERATION_STRUCTURE_BUILD_KHR,
            vk::PipelineStageFlags::ACCELERATION_STRUCTURE_BUILD_KHR
                | vk::PipelineStageFlags::RAY_TRACING_SHADER_KHR,
            vk::DependencyFlags::empty(),
            &barrier,
            &[],
            &[],
        );
    }
}

/// Sizes of the built bottom-level structures.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct BlasSizes {
    pub uncompacted: u64,
    pub compacted: u64,
}

/// Builds one BLAS per mesh (None for meshes without triangles), then compacts them all.
pub(crate) fn build_blases(
    ctx: &Context,
    geo: &Geometry,
) -> Result<(Vec<Option<Accel>>, BlasSizes)> {
    let mut sizes = BlasSizes::default();
    let mut built: Vec<Option<Accel>> = Vec::with_capacity(geo.ranges.len());
    // Describe each mesh's triangles and size its structure.
    let mut plans = Vec::new();
    for (mi, &(v0, i0, tris)) in geo.ranges.iter().enumerate() {
        if tris == 0 {
            continue;
        }
        let max_vertex = {
            // The vertex range of this mesh ends where the next nonempty one starts; the
            // exact count is not needed for correctness, only an upper bound.
            let next = geo
                .ranges
                .iter()
                .skip(mi + 1)
                .map(|r| r.0)
                .next()
                .unwrap_or(geo.vertices.size / 12);
            (next - v0).saturating_sub(1) as u32
        };
        let triangles = vk::AccelerationStructureGeometryTrianglesDataKHR::default()
            .vertex_format(vk::Format::R32G32B32_SFLOAT)
            .vertex_data(vk::DeviceOrHostAddressConstKHR {
                device_address: geo.vertices.address + v0 * 12,
            })
            .vertex_stride(12)
            .max_vertex(max_vertex)
            .index_type(vk::IndexType::UINT32)
            .index_data(vk::DeviceOrHostAddressConstKHR {
                device_address: geo.indices.address + i0 * 4,
            });
        let geometry = vk::AccelerationStructureGeometryKHR::default()
            .geometry_type(vk::GeometryTypeKHR::TRIANGLES)
            .geometry(vk::AccelerationStructureGeometryDataKHR { triangles })
            .flags(vk::GeometryFlagsKHR::OPAQUE);
        plans.push((mi, geometry, tris));
    }
    let flags = vk::BuildAccelerationStructureFlagsKHR::PREFER_FAST_TRACE
        | vk::BuildAccelerationStructureFlagsKHR::ALLOW_COMPACTION;
    let mut max_scratch = 0u64;
    let mut accels = Vec::with_capacity(plans.len());
    for (mi, geometry, tris) in &plans {
        let geoms = [*geometry];
        let info = vk::AccelerationStructureBuildGeometryInfoKHR::default()
            .ty(vk::AccelerationStructureTypeKHR::BOTTOM_LEVEL)
            .flags(flags)
            .mode(vk::BuildAccelerationStructureModeKHR::BUILD)
            .geometries(&geoms);
        let mut size = vk::AccelerationStructureBuildSizesInfoKHR::default();
        // SAFETY: `info` describes one triangle geometry of `tris` primitives.
        unsafe {
            ctx.accel.get_acceleration_structure_build_sizes(
                vk::AccelerationStructureBuildTypeKHR::DEVICE,
                &info,
                &[*tris],
                &mut size,
            )
        };
        max_scratch = max_scratch.max(size.build_scratch_size);
        sizes.uncompacted += size.acceleration_structure_size;
        let accel = ctx.create_accel(
            vk::AccelerationStructureTypeKHR::BOTTOM_LEVEL,
            size.acceleration_structure_size,
            "blas",
        )?;
        accels.push((*mi, accel));
    }
    if accels.is_empty() {
        return Ok(((0..geo.ranges.len()).map(|_| None).collect(), sizes));
    }
    let (scratch_buf, scratch_addr) = scratch(ctx, max_scratch)?;
    let query_info = vk::QueryPoolCreateInfo::default()
        .query_type(vk::QueryType::ACCELERATION_STRUCTURE_COMPACTED_SIZE_KHR)
        .query_count(accels.len() as u32);
    // SAFETY: a valid query pool create info.
    let queries = unsafe { ctx.device.create_query_pool(&query_info, None) }
        .map_err(vkr("vkCreateQueryPool"))?;
    let result = (|| -> Result<Vec<u64>> {
        ctx.submit_and_wait("BLAS build", |cmd| {
            // SAFETY: the pool has accels.len() queries; each build gets its own; one scratch
            // buffer is shared, so builds are separated by barriers.
            unsafe {
                ctx.device
                    .cmd_reset_query_pool(cmd, queries, 0, accels.len() as u32)
            };
            for ((_, geometry, tris), (_, accel)) in plans.iter().zip(&accels) {
                let geoms = [*geometry];
                let info = vk::AccelerationStructureBuildGeometryInfoKHR::default()
                    .ty(vk::AccelerationStructureTypeKHR::BOTTOM_LEVEL)
                    .flags(flags)
                    .mode(vk::BuildAccelerationStructureModeKHR::BUILD)
                    .dst_acceleration_structure(accel.raw)
                    .geometries(&geoms)
                    .scratch_data(vk::DeviceOrHostAddressKHR {
                        device_address: scratch_addr,
                    });
                let range = [
                    vk::AccelerationStructureBuildRangeInfoKHR::default().primitive_count(*tris)
                ];
                // SAFETY: inputs are device-local with BUILD_INPUT_READ_ONLY usage; the
                // destination was sized by vkGetAccelerationStructureBuildSizesKHR.
                unsafe {
                    ctx.accel
                        .cmd_build_acceleration_structures(cmd, &[info], &[&range])
                };
                build_barrier(ctx, cmd);
            }
            let raws: Vec<vk::AccelerationStructureKHR> = accels.iter().map(|a| a.1.raw).collect();
            // SAFETY: all builds completed before this point (barriers above).
            unsafe {
                ctx.accel.cmd_write_acceleration_structures_properties(
                    cmd,
                    &raws,
                    vk::QueryType::ACCELERATION_STRUCTURE_COMPACTED_SIZE_KHR,
                    queries,
                    0,
                )
            };
        })?;
        let mut compact = vec![0u64; accels.len()];
        // SAFETY: the queries were written by the finished submission above.
        unsafe {
            ctx.device.get_query_pool_results(
                queries,
                0,
                &mut compact,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .map_err(vkr("vkGetQueryPoolResults"))?;
        Ok(compact)
    })();
    // SAFETY: the submission using the pool has completed (or never ran).
    unsafe { ctx.device.destroy_query_pool(queries, None) };
    drop(scratch_buf);
    let compact = result?;
    let mut compacted = Vec::with_capacity(accels.len());
    for (&(mi, _), &size) in accels.iter().zip(&compact) {
        sizes.compacted += size;
        compacted.push((
            mi,
            ctx.create_accel(
                vk::AccelerationStructureTypeKHR::BOTTOM_LEVEL,
                size,
                "blas compacted",
            )?,
        ));
    }
    ctx.submit_and_wait("BLAS compaction", |cmd| {
        for ((_, src), (_, dst)) in accels.iter().zip(&compacted) {
            let info = vk::CopyAccelerationStructureInfoKHR::default()
                .src(src.raw)
                .dst(dst.raw)
                .mode(vk::CopyAccelerationStructureModeKHR::COMPACT);
            // SAFETY: `src` was built with ALLOW_COMPACTION; `dst` has the queried size.
            unsafe { ctx.accel.cmd_copy_acceleration_structure(cmd, &info) };
        }
        build_barrier(ctx, cmd);
    })?;
    drop(accels);
    for _ in 0..geo.ranges.len() {
        built.push(None);
    }
    for (mi, a) in compacted {
        built[mi] = Some(a);
    }
    Ok((built, sizes))
}

/// Row-major 3×4 matrix of an affine transform (VkTransformMatrixKHR).
fn transform_matrix(t: &glam::Affine3A) -> vk::TransformMatrixKHR {
    let m = t.matrix3;
    let c = t.translation;
    vk::TransformMatrixKHR {
        matrix: [
            m.x_axis.x, m.y_axis.x, m.z_axis.x, c.x, //
            m.x_axis.y, m.y_axis.y, m.z_axis.y, c.y, //
            m.x_axis.z, m.y_axis.z, m.z_axis.z, c.z,
        ],
    }
}

/// Builds the TLAS over `instances`; `first_triangle[mesh]` becomes each instance's custom index.
pub(crate) fn build_tlas(
    ctx: &Context,
    instances: &[Instance],
    blases: &[Option<Accel>],
    first_triangle: &[u32],
) -> Result<(Accel, u64)> {
    let mut records = Vec::with_capacity(instances.len());
    for inst in instances {
        let Some(blas) = blases[inst.mesh as usize].as_ref() else {
            continue;
        };
        let custom = first_triangle[inst.mesh as usize];
        if custom >= 1 << 24 {
            return Err(Error::Limit(format!(
                "unique meshes hold more than 2^24 triangles before mesh {}: the instance custom index has 24 bits",
                inst.mesh
            )));
        }
        records.push(vk::AccelerationStructureInstanceKHR {
            transform: transform_matrix(&inst.transform),
            instance_custom_index_and_mask: vk::Packed24_8::new(custom, 0xff),
            instance_shader_binding_table_record_offset_and_flags: vk::Packed24_8::new(
                0,
                (vk::GeometryInstanceFlagsKHR::TRIANGLE_FACING_CULL_DISABLE
                    | vk::GeometryInstanceFlagsKHR::FORCE_OPAQUE)
                    .as_raw() as u8,
            ),
            acceleration_structure_reference: vk::AccelerationStructureReferenceKHR {
                device_handle: blas.address,
            },
        });
    }
    if records.len() as u64 > ctx.limits.max_instances {
        return Err(Error::Limit(format!(
            "{} traced instances; the device allows {}",
            records.len(),
            ctx.limits.max_instances
        )));
    }
    let count = records.len() as u32;
    // SAFETY: AccelerationStructureInstanceKHR is a plain repr(C) struct of 64 bytes
    // (VULKAN_NOTES.md) with no padding; viewing it as bytes is sound.
    let bytes = unsafe {
        std::slice::from_raw_parts(
            records.as_ptr() as *const u8,
            records.len() * std::mem::size_of::<vk::AccelerationStructureInstanceKHR>(),
        )
    };
    let instance_buf = ctx.upload_buffer(
        "tlas instances",
        bytes,
        vk::BufferUsageFlags::ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_KHR,
    )?;
    let instances_data = vk::AccelerationStructureGeometryInstancesDataKHR::default()
        .array_of_pointers(false)
        .data(vk::DeviceOrHostAddressConstKHR {
            device_address: instance_buf.address,
        });
    let geoms = [vk::AccelerationStructureGeometryKHR::default()
        .geometry_type(vk::GeometryTypeKHR::INSTANCES)
        .geometry(vk::AccelerationStructureGeometryDataKHR {
            instances: instances_data,
        })
        .flags(vk::GeometryFlagsKHR::OPAQUE)];
    let flags = vk::BuildAccelerationStructureFlagsKHR::PREFER_FAST_TRACE;
    let info = vk::AccelerationStructureBuildGeometryInfoKHR::default()
        .ty(vk::AccelerationStructureTypeKHR::TOP_LEVEL)
        .flags(flags)
        .mode(vk::BuildAccelerationStructureModeKHR::BUILD)
        .geometries(&geoms);
    let mut size = vk::AccelerationStructureBuildSizesInfoKHR::default();
    // SAFETY: `info` describes one instance geometry of `count` instances.
    unsafe {
        ctx.accel.get_acceleration_structure_build_sizes(
            vk::AccelerationStructureBuildTypeKHR::DEVICE,
            &info,
            &[count],
            &mut size,
        )
    };
    let tlas = ctx.create_accel(
        vk::AccelerationStructureTypeKHR::TOP_LEVEL,
        size.acceleration_structure_size,
        "tlas",
    )?;
    let (scratch_buf, scratch_addr) = scratch(ctx, size.build_scratch_size)?;
    ctx.submit_and_wait("TLAS build", |cmd| {
        let info =
            info.dst_acceleration_structure(tlas.raw)
                .scratch_data(vk::DeviceOrHostAddressKHR {
                    device_address: scratch_addr,
                });
        let range = [vk::AccelerationStructureBuildRangeInfoKHR::default().primitive_count(count)];
        // SAFETY: the instance buffer is device-local and 16-byte aligned; destination and
        // scratch were sized by vkGetAccelerationStructureBuildSizesKHR.
        unsafe {
            ctx.accel
                .cmd_build_acceleration_structures(cmd, &[info], &[&range])
        };
        build_barrier(ctx, cmd);
    })?;
    drop(scratch_buf);
    drop(instance_buf);
    Ok((tlas, count as u64))
}
