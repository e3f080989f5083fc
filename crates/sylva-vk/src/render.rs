//! The renderer: uploads a scene, builds the acceleration structures, launches the pipeline in
//! blocks of rows and samples, and reads the per-pixel sums back.

use crate::accel;
use crate::buffer::{Accel, Buffer, BufferDesc};
use crate::device::{fault, Context, DeviceSelector};
use crate::error::{Error, Result};
use crate::pipeline::{RtPipeline, RAY_COUNTER_SLOTS};
use ash::vk;
use std::time::Instant;
use sylva_optics::gpu::{GpuLaunch, GpuMaterial, GpuPass, GpuTriangle};
use sylva_render::{BandImage, Pass, Progress, Render, RenderSpec, Renderer, Timing, ViewImage};
use sylva_scene::Scene;

/// Samples per pixel accumulated in the device's `f32` sums before they are folded into the
/// host's `f64` sums (keeps the `f32` rounding of a sum of squares below about 1e-5 relative).
const FLUSH_SAMPLES: u32 = 64;

/// Paths per launch on a hardware GPU: a 1000 × 1000 image at 16 spp in one launch.
const HARDWARE_PATHS_PER_LAUNCH: u64 = 1 << 24;
/// Paths per launch on a CPU device (lavapipe), where a launch of leaf geometry takes seconds.
const CPU_PATHS_PER_LAUNCH: u64 = 1 << 14;

/// What the last render measured, beyond [`Render`]: device memory and structure sizes.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct RenderStats {
    /// Stage timings, as in [`Render::timings`]: `upload`, `blas_build`, `tlas_build`, `trace`,
    /// `readback` (seconds).
    pub timings: Vec<Timing>,
    /// Most device-local memory alive at once during the render, as the sum of the allocations
    /// (bytes), including the pipeline's shader binding table.
    pub device_memory_peak_bytes: u64,
    /// Device-local memory alive while tracing (bytes): structures, scene tables, image sums.
    pub device_memory_trace_bytes: u64,
    /// Bottom-level structures after compaction (bytes).
    pub blas_bytes: u64,
    /// Bottom-level structures before compaction (bytes).
    pub blas_uncompacted_bytes: u64,
    /// The top-level structure (bytes).
    pub tlas_bytes: u64,
    /// Instances in the TLAS (periodic ghosts included, empty meshes excluded).
    pub tlas_instances: u64,
    /// Ray-tracing launches.
    pub launches: u64,
    /// Rays traced, as in [`Render::rays`] and on the CPU backend: one per trace call of the
    /// path loop (primary, continuation and shadow rays); the extra segments of a ray wrapped
    /// through the periodic prism's side faces do not count.
    pub rays: u64,
    /// Whether this render reused the previous render's acceleration structures (same
    /// [`Scene::geometry_hash`]); its `blas_build` and `tlas_build` timings are then 0.
    pub reused_structures: bool,
}

/// The device-side geometry of the last render, kept while the geometry stays the same.
struct SceneCache {
    /// [`Scene::geometry_hash`] of the scene these structures were built from.
    key: String,
    // Field order is drop order: the TLAS before the BLASes it references.
    tlas: Accel,
    /// Never read: kept alive because the TLAS references them by device address.
    _blases: Vec<Option<Accel>>,
    /// Per unique triangle: geometric normal and material index.
    triangles: Buffer,
    blas_bytes: u64,
    blas_uncompacted_bytes: u64,
    tlas_instances: u64,
}

/// The Vulkan ray-tracing renderer (PHYSICS.md on the GPU).
///
/// Created once per device. The pipelines (one per band count) and the last scene's device
/// geometry (its BLASes, TLAS and triangle table) are kept between [`Renderer::render`] calls:
/// a render whose scene has the same [`Scene::geometry_hash`] as the previous one (a sweep over
/// optics, temperatures, sun or views) reuses them and re-uploads only the pass constants and
/// the material table; any other geometry frees the old structures before building new ones.
/// [`VulkanRenderer::accel_builds`] counts the builds.
pub struct VulkanRenderer {
    // Field order is drop order: the cached structures and the pipelines before the context
    // that owns the device.
    cache: Option<SceneCache>,
    /// One pipeline per band count (index n − 1), created when first needed.
    pipelines: Vec<Option<RtPipeline>>,
    ctx: Context,
    paths_per_launch: u64,
    stats: Option<RenderStats>,
    accel_builds: u64,
}

impl VulkanRenderer {
    /// Opens the device `selector` picks and creates the pipeline for two-band passes.
    ///
    /// # Errors
    /// [`Error::NoLoader`] without a Vulkan loader, [`Error::NoDevice`] when nothing matches
    /// (for [`DeviceSelector::Auto`]: no hardware ray-tracing GPU), [`Error::Unsupported`]
    /// naming what a selected device lacks, or a failed Vulkan call.
    pub fn new(selector: DeviceSelector) -> Result<VulkanRenderer> {
        let ctx = Context::new(&selector)?;
        // Red + NIR, the common pass, is created now so that a broken driver fails here.
        let mut pipelines: Vec<Option<RtPipeline>> =
            (0..sylva_optics::MAX_BANDS).map(|_| None).collect();
        pipelines[1] = Some(RtPipeline::new(&ctx, 2)?);
        let paths_per_launch = if ctx.info.device_type == crate::DeviceType::Cpu {
            CPU_PATHS_PER_LAUNCH
        } else {
            HARDWARE_PATHS_PER_LAUNCH
        };
        Ok(VulkanRenderer {
            cache: None,
            pipelines,
            ctx,
            paths_per_launch,
            stats: None,
            accel_builds: 0,
        })
    }

    /// The device in use.
    pub fn device_info(&self) -> &crate::DeviceInfo {
        &self.ctx.info
    }

    /// Paths (pixels × samples) per launch: smaller launches report progress more often and
    /// stay below driver timeouts; larger ones fill a big GPU. Defaults: 2^24 on a hardware GPU,
    /// 2^14 on a CPU device. Values below 1 are taken as 1.
    pub fn set_paths_per_launch(&mut self, paths: u64) {
        self.paths_per_launch = paths.max(1);
    }

    /// Paths per launch now (see [`VulkanRenderer::set_paths_per_launch`]).
    pub fn paths_per_launch(&self) -> u64 {
        self.paths_per_launch
    }

    /// What the last successful render measured; `None` before the first.
    pub fn last_stats(&self) -> Option<&RenderStats> {
        self.stats.as_ref()
    }

    /// How many times this renderer has built acceleration structures (BLASes and TLAS); a
    /// render of the same geometry as the previous render reuses them and does not count.
    pub fn accel_builds(&self) -> u64 {
        self.accel_builds
    }

    /// Frees the cached acceleration structures and triangle table now, so that the next
    /// render builds them again (a benchmark timing the builds; giving device memory back
    /// between sweeps).
    pub fn forget_structures(&mut self) {
        self.cache = None;
    }

    /// Makes `self.cache` hold the structures of `scene`'s geometry, building them unless the
    /// cached ones have the same geometry hash; returns (BLAS, TLAS) build timings, 0 on reuse.
    fn ensure_structures(&mut self, scene: &Scene) -> Result<(Timing, Timing, bool)> {
        let key = scene.geometry_hash();
        if self.cache.as_ref().is_some_and(|c| c.key == key) {
            let zero = |stage: &str| Timing {
                stage: stage.into(),
                seconds: 0.0,
            };
            return Ok((zero("blas_build"), zero("tlas_build"), true));
        }
        // Free the old structures first, so that two scenes are never on the device at once.
        self.cache = None;
        let ctx = &self.ctx;
        let mut first_triangle = Vec::with_capacity(scene.meshes.len());
        let mut triangles: Vec<GpuTriangle> = Vec::new();
        for mesh in &scene.meshes {
            if triangles.len() > u32::MAX as usize - mesh.triangles.len() {
                return Err(Error::Limit("more than 2^32 unique triangles".into()));
            }
            first_triangle.push(triangles.len() as u32);
            for (i, &material) in mesh.materials.iter().enumerate() {
                let [a, b, c] = mesh.triangle(i);
                let normal = (b - a).cross(c - a).normalize_or_zero();
                triangles.push(GpuTriangle {
                    normal: normal.to_array(),
                    material,
                });
            }
        }
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let tri_buf = ctx.upload_buffer("triangles", bytemuck::cast_slice(&triangles), storage)?;
        let geometry = accel::upload_geometry(ctx, &scene.meshes)?;

        let t0 = Instant::now();
        let (blases, sizes) = accel::build_blases(ctx, &geometry)?;
        // The structures hold their own copy of the geometry: the inputs can go.
        drop(geometry);
        // A build always reports a positive time, so that 0 s means "reused".
        let mut blas_t = timing("blas_build", t0);
        blas_t.seconds = blas_t.seconds.max(1e-9);

        let t0 = Instant::now();
        let traced = scene.traced_instances();
        let (tlas, count) = accel::build_tlas(ctx, &traced, &blases, &first_triangle)?;
        let mut tlas_t = timing("tlas_build", t0);
        tlas_t.seconds = tlas_t.seconds.max(1e-9);
        self.accel_builds += 1;
        self.cache = Some(SceneCache {
            key,
            tlas,
            _blases: blases,
            triangles: tri_buf,
            blas_bytes: sizes.compacted,
            blas_uncompacted_bytes: sizes.uncompacted,
            tlas_instances: count,
        });
        Ok((blas_t, tlas_t, false))
    }

    fn render_impl(
        &mut self,
        scene: &Scene,
        spec: &RenderSpec,
        progress: &dyn Progress,
    ) -> Result<Render> {
        let pass = Pass::new(scene, spec)?;
        let n = pass.n_bands;
        if self.pipelines[n - 1].is_none() {
            self.pipelines[n - 1] = Some(RtPipeline::new(&self.ctx, n as u32)?);
        }
        self.ctx.reset_memory_peak();
        let mut timings = Vec::new();
        let mut stats = RenderStats::default();

        // Upload: pass constants and materials (every render: they carry the optics and
        // emission), then the triangle table and geometry unless the cached ones fit.
        let t0 = Instant::now();
        let materials: Vec<GpuMaterial> = pass
            .materials
            .iter()
            .map(|m| GpuMaterial {
                reflectance: m.optics.map(|o| o.reflectance),
                transmittance: m.optics.map(|o| o.transmittance),
                emission_sunlit: m.emission_sunlit,
                emission_shaded: m.emission_shaded,
                thin: m.thin as u32,
                _pad: [0; 3],
            })
            .collect();
        let gpu_pass = GpuPass {
            sun_irradiance: pass.sun_irradiance,
            sky_radiance: pass.sky_radiance,
            to_sun: pass.to_sun.to_array(),
            n_bands: n as u32,
            prism_x: pass.prism.x,
            prism_y: pass.prism.y,
            prism_z: pass.prism.z,
            periodic: pass.periodic as u32,
            seed_key: pass.seed_key,
            min_depth: pass.min_depth,
            max_depth: pass.max_depth,
            n_materials: materials.len() as u32,
            _pad: 0,
        };
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let pass_buf = self
            .ctx
            .upload_buffer("pass", bytemuck::bytes_of(&gpu_pass), storage)?;
        let mat_buf =
            self.ctx
                .upload_buffer("materials", bytemuck::cast_slice(&materials), storage)?;
        let upload_t0 = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let (blas_t, tlas_t, reused) = self.ensure_structures(scene)?;
        // The structure builds are timed on their own; the rest of ensure_structures is upload.
        let upload_s =
            upload_t0 + (t1.elapsed().as_secs_f64() - blas_t.seconds - tlas_t.seconds).max(0.0);
        timings.push(Timing {
            stage: "upload".into(),
            seconds: upload_s,
        });
        timings.push(blas_t);
        timings.push(tlas_t);
        let cache = self.cache.as_ref().expect("ensure_structures filled it");
        stats.reused_structures = reused;
        stats.blas_bytes = cache.blas_bytes;
        stats.blas_uncompacted_bytes = cache.blas_uncompacted_bytes;
        stats.tlas_bytes = cache.tlas.buffer.size;
        stats.tlas_instances = cache.tlas_instances;
        let (tlas, tri_buf) = (&cache.tlas, &cache.triangles);
        let pipeline = self.pipelines[n - 1].as_ref().expect("created above");
        let ctx = &self.ctx;

        // Image buffers, sized for the largest view.
        let max_pixels = pass
            .views
            .iter()
            .map(|v| v.grid.width as u64 * v.grid.height as u64)
            .max()
            .unwrap_or(0)
            .max(1);
        let sums_bytes = 2 * n as u64 * max_pixels * 4;
        let nodata_bytes = max_pixels * 4;
        let rays_bytes = RAY_COUNTER_SLOTS * 4;
        let image_usage =
            storage | vk::BufferUsageFlags::TRANSFER_SRC | vk::BufferUsageFlags::TRANSFER_DST;
        let sums = ctx.create_buffer(BufferDesc::gpu_only("sums", sums_bytes, image_usage))?;
        let nodata =
            ctx.create_buffer(BufferDesc::gpu_only("nodata", nodata_bytes, image_usage))?;
        let rays = ctx.create_buffer(BufferDesc::gpu_only("rays", rays_bytes, image_usage))?;
        let readback = ctx.create_buffer(BufferDesc::readback(
            "readback",
            sums_bytes + nodata_bytes + rays_bytes,
        ))?;
        pipeline.write_descriptors(
            tlas.raw,
            [&pass_buf, &mat_buf, tri_buf, &sums, &nodata, &rays],
        );
        stats.device_memory_trace_bytes = ctx.memory().device;

        let total: u64 = pass
            .views
            .iter()
            .map(|v| v.grid.width as u64 * v.grid.height as u64 * v.spp as u64)
            .sum();
        progress.start("vulkan trace", total);
        let mut trace_s = 0.0f64;
        let mut readback_s = 0.0f64;
        let mut views = Vec::with_capacity(pass.views.len());
        let mut total_rays = 0u64;
        let bufs = ImageBuffers {
            sums: &sums,
            nodata: &nodata,
            rays: &rays,
            readback: &readback,
        };
        for pv in &pass.views {
            let (w, h) = (pv.grid.width, pv.grid.height);
            let pixels = w as u64 * h as u64;
            let per_pixel = (self.paths_per_launch / pixels).max(1);
            let k = per_pixel.min(pv.spp.min(FLUSH_SAMPLES) as u64) as u32;
            let max_rows = (self.paths_per_launch / w as u64)
                .min(ctx.limits.max_dispatch / w as u64)
                .max(1);
            let rows = if k == 1 {
                max_rows.min(h as u64) as u32
            } else {
                h
            };
            let used = 2 * n as u64 * pixels * 4;

            let t = Instant::now();
            self.clear(&bufs)?;
            readback_s += t.elapsed().as_secs_f64();

            let mut acc = vec![0.0f64; (2 * n as u64 * pixels) as usize];
            let mut nodata_flags = vec![false; pixels as usize];
            let mut in_buffer = 0u32;
            let mut s0 = 0u32;
            while s0 < pv.spp {
                let kk = k.min(pv.spp - s0);
                let mut row0 = 0u32;
                while row0 < h {
                    let nrows = rows.min(h - row0);
                    let launch = GpuLaunch {
                        grid_x: pv.grid.x,
                        grid_y: pv.grid.y,
                        to_sensor: pv.to_sensor.to_array(),
                        z_ref: pv.grid.z_ref,
                        width: w,
                        height: h,
                        stream: pv.stream,
                        row0,
                        sample0: s0,
                        samples: kk,
                        _pad: [0; 2],
                    };
                    let t = Instant::now();
                    self.launch(pipeline, &launch, w, nrows)?;
                    trace_s += t.elapsed().as_secs_f64();
                    stats.launches += 1;
                    progress.advance(w as u64 * nrows as u64 * kk as u64);
                    row0 += nrows;
                }
                s0 += kk;
                in_buffer += kk;
                let last = s0 == pv.spp;
                if last || in_buffer + k > FLUSH_SAMPLES {
                    let t = Instant::now();
                    let counted =
                        self.flush(&bufs, used, pixels, last, &mut acc, &mut nodata_flags)?;
                    total_rays += counted;
                    readback_s += t.elapsed().as_secs_f64();
                    in_buffer = 0;
                }
            }
            let t = Instant::now();
            let p = pixels as usize;
            let bands = (0..n)
                .map(|b| {
                    BandImage::from_sums(
                        &acc[2 * b * p..(2 * b + 1) * p],
                        &acc[(2 * b + 1) * p..(2 * b + 2) * p],
                        pv.spp,
                        &nodata_flags,
                    )
                })
                .collect();
            readback_s += t.elapsed().as_secs_f64();
            let sensor = &spec.sensors[pv.sensor];
            views.push(ViewImage {
                sensor: sensor.name.clone(),
                view: sensor.views[pv.view].clone(),
                width: w,
                height: h,
                spp: pv.spp,
                bands,
                nodata: nodata_flags.iter().filter(|&&f| f).count() as u64,
            });
        }
        progress.finish();
        timings.push(Timing {
            stage: "trace".into(),
            seconds: trace_s,
        });
        timings.push(Timing {
            stage: "readback".into(),
            seconds: readback_s,
        });
        stats.device_memory_peak_bytes = ctx.memory().device_peak;
        stats.rays = total_rays;
        stats.timings = timings.clone();
        drop((readback, rays, nodata, sums, mat_buf, pass_buf));
        self.stats = Some(stats);
        Ok(Render {
            backend: "vulkan".into(),
            device: self.ctx.info.description(),
            views,
            timings,
            rays: total_rays,
        })
    }

    /// Zeroes the sums, the ray counters and the no-data flags.
    fn clear(&self, b: &ImageBuffers<'_>) -> Result<()> {
        let d = &self.ctx.device;
        self.ctx.submit_and_wait("clearing the image sums", |cmd| {
            // SAFETY: the buffers are alive, have TRANSFER_DST usage and are idle.
            unsafe {
                d.cmd_fill_buffer(cmd, b.sums.raw, 0, vk::WHOLE_SIZE, 0);
                d.cmd_fill_buffer(cmd, b.rays.raw, 0, vk::WHOLE_SIZE, 0);
                d.cmd_fill_buffer(cmd, b.nodata.raw, 0, vk::WHOLE_SIZE, 0);
                memory_barrier(
                    d,
                    cmd,
                    vk::PipelineStageFlags::TRANSFER,
                    vk::AccessFlags::TRANSFER_WRITE,
                    vk::PipelineStageFlags::RAY_TRACING_SHADER_KHR,
                    vk::AccessFlags::SHADER_READ | vk::AccessFlags::SHADER_WRITE,
                );
            }
        })
    }

    /// One launch of `width` × `rows` invocations.
    fn launch(&self, p: &RtPipeline, launch: &GpuLaunch, width: u32, rows: u32) -> Result<()> {
        if fault("device_lost") {
            return Err(Error::DeviceLost(
                "trace (injected by SYLVA_VK_FAULT=device_lost)",
            ));
        }
        let d = &self.ctx.device;
        let callable = vk::StridedDeviceAddressRegionKHR::default();
        self.ctx.submit_and_wait("trace", |cmd| {
            // SAFETY: the pipeline, its layout and set are alive and the set points at live
            // buffers; launches that touch the same sums are ordered by the barrier.
            unsafe {
                memory_barrier(
                    d,
                    cmd,
                    vk::PipelineStageFlags::TRANSFER
                        | vk::PipelineStageFlags::RAY_TRACING_SHADER_KHR,
                    vk::AccessFlags::TRANSFER_WRITE | vk::AccessFlags::SHADER_WRITE,
                    vk::PipelineStageFlags::RAY_TRACING_SHADER_KHR,
                    vk::AccessFlags::SHADER_READ | vk::AccessFlags::SHADER_WRITE,
                );
                d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::RAY_TRACING_KHR, p.pipeline);
                d.cmd_bind_descriptor_sets(
                    cmd,
                    vk::PipelineBindPoint::RAY_TRACING_KHR,
                    p.layout,
                    0,
                    &[p.set],
                    &[],
                );
                d.cmd_push_constants(
                    cmd,
                    p.layout,
                    vk::ShaderStageFlags::RAYGEN_KHR,
                    0,
                    bytemuck::bytes_of(launch),
                );
                self.ctx
                    .rt
                    .cmd_trace_rays(cmd, &p.raygen, &p.miss, &p.hit, &callable, width, rows, 1);
            }
        })
    }

    /// Copies the sums (and, when `last`, the no-data flags) to the host, folds them into `acc`
    /// and zeroes the device sums; returns the rays counted since the last flush.
    fn flush(
        &self,
        b: &ImageBuffers<'_>,
        used: u64,
        pixels: u64,
        last: bool,
        acc: &mut [f64],
        nodata: &mut [bool],
    ) -> Result<u64> {
        let d = &self.ctx.device;
        let rays_at = used;
        let nodata_at = used + RAY_COUNTER_SLOTS * 4;
        self.ctx
            .submit_and_wait("reading back the image sums", |cmd| {
                // SAFETY: source and destination are alive and large enough; barriers order the
                // shader writes, the copies, the clears and the host read.
                unsafe {
                    memory_barrier(
                        d,
                        cmd,
                        vk::PipelineStageFlags::RAY_TRACING_SHADER_KHR,
                        vk::AccessFlags::SHADER_WRITE,
                        vk::PipelineStageFlags::TRANSFER,
                        vk::AccessFlags::TRANSFER_READ,
                    );
                    let mut regions = vec![(b.sums.raw, vk::BufferCopy::default().size(used))];
                    regions.push((
                        b.rays.raw,
                        vk::BufferCopy::default()
                            .dst_offset(rays_at)
                            .size(RAY_COUNTER_SLOTS * 4),
                    ));
                    if last {
                        regions.push((
                            b.nodata.raw,
                            vk::BufferCopy::default()
                                .dst_offset(nodata_at)
                                .size(pixels * 4),
                        ));
                    }
                    for (src, region) in regions {
                        d.cmd_copy_buffer(cmd, src, b.readback.raw, &[region]);
                    }
                    memory_barrier(
                        d,
                        cmd,
                        vk::PipelineStageFlags::TRANSFER,
                        vk::AccessFlags::TRANSFER_READ | vk::AccessFlags::TRANSFER_WRITE,
                        vk::PipelineStageFlags::TRANSFER | vk::PipelineStageFlags::HOST,
                        vk::AccessFlags::TRANSFER_WRITE | vk::AccessFlags::HOST_READ,
                    );
                    d.cmd_fill_buffer(cmd, b.sums.raw, 0, vk::WHOLE_SIZE, 0);
                    d.cmd_fill_buffer(cmd, b.rays.raw, 0, vk::WHOLE_SIZE, 0);
                }
            })?;
        let bytes = b.readback.read();
        let sums: &[f32] = bytemuck::cast_slice(&bytes[..used as usize]);
        for (a, &s) in acc.iter_mut().zip(sums) {
            *a += s as f64;
        }
        let counters: &[u32] = bytemuck::cast_slice(
            &bytes[rays_at as usize..(rays_at + RAY_COUNTER_SLOTS * 4) as usize],
        );
        let counted = counters.iter().map(|&c| c as u64).sum();
        if last {
            let flags: &[u32] =
                bytemuck::cast_slice(&bytes[nodata_at as usize..(nodata_at + pixels * 4) as usize]);
            for (n, &f) in nodata.iter_mut().zip(flags) {
                *n = f != 0;
            }
        }
        Ok(counted)
    }
}

/// The per-view image buffers.
struct ImageBuffers<'a> {
    sums: &'a Buffer,
    nodata: &'a Buffer,
    rays: &'a Buffer,
    readback: &'a Buffer,
}

/// A global memory barrier.
///
/// # Safety
/// `cmd` must be in the recording state.
unsafe fn memory_barrier(
    d: &ash::Device,
    cmd: vk::CommandBuffer,
    src_stage: vk::PipelineStageFlags,
    src: vk::AccessFlags,
    dst_stage: vk::PipelineStageFlags,
    dst: vk::AccessFlags,
) {
    let barrier = [vk::MemoryBarrier::default()
        .src_access_mask(src)
        .dst_access_mask(dst)];
    d.cmd_pipeline_barrier(
        cmd,
        src_stage,
        dst_stage,
        vk::DependencyFlags::empty(),
        &barrier,
        &[],
        &[],
    );
}

fn timing(stage: &str, t0: Instant) -> Timing {
    Timing {
        stage: stage.into(),
        seconds: t0.elapsed().as_secs_f64(),
    }
}

impl Renderer for VulkanRenderer {
    fn backend(&self) -> &'static str {
        "vulkan"
    }

    fn device(&self) -> String {
        self.ctx.info.description()
    }

    fn render(
        &mut self,
        scene: &Scene,
        spec: &RenderSpec,
        progress: &dyn Progress,
    ) -> sylva_render::Result<Render> {
        let out = self.render_impl(scene, spec, progress);
        if out.is_err() {
            // After a failed render (a lost device, say) nothing on the device is trusted.
            self.cache = None;
        }
        out.map_err(Into::into)
    }
}
