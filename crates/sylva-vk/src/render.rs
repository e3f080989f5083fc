//! The renderer: uploads a scene, builds the acceleration structures, launches the pipeline in
//! blocks of rows and samples, and reads the per-pixel sums back.

use crate::accel;
use crate::buffer::{Accel, Buffer, BufferDesc};
use crate::device::{fault, Context, DeviceSelector};
use crate::error::{Error, Result};
use crate::pipeline::{RtPipeline, COUNT_OUTSIDE, RAY_COUNTER_SLOTS};
use crate::pipeline_cache::{CacheDir, PipelineCache, PipelineCacheReport};
use ash::vk;
use std::time::Instant;
use sylva_optics::gpu::{
    GpuCamera, GpuLaunch, GpuMaterial, GpuPass, GpuTriangle, CAMERA_BRF, CAMERA_FISHEYE,
    CAMERA_ORTHO, CAMERA_PINHOLE,
};
use sylva_render::brf_moments::{direction_bands, moments};
use sylva_render::{
    rounds, BandImage, Pass, PassCamera, PassShape, Progress, Render, RenderSpec, Renderer, Timing,
    ViewImage,
};
use sylva_scene::Scene;

/// Samples per pixel accumulated in the device's `f32` sums before they are folded into the
/// host's `f64` sums (keeps the `f32` rounding of a sum of squares below about 1e-5 relative).
const FLUSH_SAMPLES: u32 = 64;

/// Largest sum buffer (bytes): one storage-buffer descriptor, indexed by 32-bit offsets.
const MAX_SUMS_BYTES: u64 = 1 << 31;

/// Paths per launch on a hardware GPU: a 1000 × 1000 image at 16 spp in one launch.
const HARDWARE_PATHS_PER_LAUNCH: u64 = 1 << 24;
/// Paths per launch on a CPU device (lavapipe), where a launch of leaf geometry takes seconds.
const CPU_PATHS_PER_LAUNCH: u64 = 1 << 14;

/// Largest sum buffer of the views traced in one launch (bytes): views are batched into one
/// launch only while their sums fit (one 1000 × 1000 five-band image takes 40 MB; the host
/// keeps twice as much in f64 and a readback copy). A launch of 64 MiB of sums has over a
/// million pixels, enough to fill a GPU.
const BATCH_SUMS_BYTES: u64 = 1 << 26;

/// Most views in one launch: the launch depth (Vulkan guarantees 65 535 × 64).
const MAX_LAUNCH_VIEWS: u64 = 65_535;

/// What the last render measured, beyond [`Render`]: device memory and structure sizes.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct RenderStats {
    /// Stage timings, as in [`Render::timings`]: `render_pipeline` (only when the pass's band
    /// count had no pipeline yet), `upload`, `blas_build`, `tlas_build`, `trace`, `readback`
    /// (seconds).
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
/// Created once per device. The pipelines (one per [`PassShape`]) and the last scene's device
/// geometry (its BLASes, TLAS and triangle table) are kept between [`Renderer::render`] calls:
/// a render whose scene has the same [`Scene::geometry_hash`] as the previous one (a sweep over
/// optics, temperatures, sun or views) reuses them and re-uploads only the pass constants and
/// the material table; any other geometry frees the old structures before building new ones.
/// [`VulkanRenderer::accel_builds`] counts the builds.
pub struct VulkanRenderer {
    // Field order is drop order: the cached structures and the pipelines before the pipeline
    // cache and the context that owns the device.
    cache: Option<SceneCache>,
    /// One pipeline per pass shape ([`pipeline_slot`]), created when first needed.
    pipelines: Vec<Option<RtPipeline>>,
    pipeline_cache: PipelineCache,
    ctx: Context,
    paths_per_launch: u64,
    max_views_per_launch: u32,
    stats: Option<RenderStats>,
    accel_builds: u64,
    setup_timings: Vec<Timing>,
}

/// How [`VulkanRenderer::with_options`] sets the renderer up.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct VulkanOptions {
    /// The pass shape whose pipeline is created with the renderer (a run's band count and
    /// whether it has a directional-BRF sensor), so that a broken driver fails at once and the
    /// render itself compiles nothing. Other shapes get theirs when first rendered.
    pub shape: PassShape,
    /// Where compiled pipelines persist between processes.
    pub pipeline_cache: CacheDir,
}

impl Default for VulkanOptions {
    /// Red + NIR images without a directional-BRF sensor, the common pass; the platform cache
    /// folder.
    fn default() -> Self {
        VulkanOptions {
            shape: PassShape::new(2, false),
            pipeline_cache: CacheDir::Platform,
        }
    }
}

/// The index of `shape`'s pipeline in [`VulkanRenderer`]'s table.
fn pipeline_slot(shape: PassShape) -> usize {
    2 * (shape.bands - 1) + usize::from(shape.brf)
}

impl VulkanRenderer {
    /// Opens the device `selector` picks and creates the pipeline for two-band passes, with the
    /// platform pipeline cache ([`VulkanOptions::default`]).
    ///
    /// # Errors
    /// [`Error::NoLoader`] without a Vulkan loader, [`Error::NoDevice`] when nothing matches
    /// (for [`DeviceSelector::Auto`]: no hardware ray-tracing GPU), [`Error::Unsupported`]
    /// naming what a selected device lacks, or a failed Vulkan call.
    pub fn new(selector: DeviceSelector) -> Result<VulkanRenderer> {
        Self::with_options(selector, &VulkanOptions::default())
    }

    /// Opens the device `selector` picks and creates the pipeline for `options.bands` bands
    /// through the persistent cache `options.pipeline_cache`.
    ///
    /// # Errors
    /// As [`VulkanRenderer::new`]; a problem of the cache file never is one.
    pub fn with_options(
        selector: DeviceSelector,
        options: &VulkanOptions,
    ) -> Result<VulkanRenderer> {
        let t0 = Instant::now();
        let ctx = Context::new(&selector)?;
        let device_t = timing("vulkan_instance_device", t0);
        let t0 = Instant::now();
        let mut pipeline_cache = PipelineCache::open(
            &ctx.device,
            &ctx.cache_key,
            options.pipeline_cache.resolve(),
        )?;
        let shape = PassShape::new(options.shape.bands, options.shape.brf);
        let mut pipelines: Vec<Option<RtPipeline>> =
            (0..2 * sylva_optics::MAX_BANDS).map(|_| None).collect();
        pipelines[pipeline_slot(shape)] = Some(RtPipeline::new(&ctx, shape, pipeline_cache.raw)?);
        pipeline_cache.save();
        let pipeline_t = timing("pipeline", t0);
        let paths_per_launch = if ctx.info.device_type == crate::DeviceType::Cpu {
            CPU_PATHS_PER_LAUNCH
        } else {
            HARDWARE_PATHS_PER_LAUNCH
        };
        Ok(VulkanRenderer {
            cache: None,
            pipelines,
            pipeline_cache,
            ctx,
            paths_per_launch,
            max_views_per_launch: u32::MAX,
            stats: None,
            accel_builds: 0,
            setup_timings: vec![device_t, pipeline_t],
        })
    }

    /// How long setting the renderer up took: `vulkan_instance_device` (loading Vulkan, the
    /// instance, choosing and creating the device) and `pipeline` (the pipeline cache file and
    /// the first pipeline), in seconds.
    pub fn setup_timings(&self) -> &[Timing] {
        &self.setup_timings
    }

    /// What the persistent pipeline cache did: its file, the bytes it seeded the driver with,
    /// whether it was written, and its notes (at most one line per problem).
    pub fn pipeline_cache_report(&self) -> &PipelineCacheReport {
        self.pipeline_cache.report()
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

    /// Caps the image views traced together in one launch (at least 1; default: no cap).
    ///
    /// Consecutive views of one image sensor (the 31 views of a principal plane, say) share
    /// a launch while one view's pixels × samples are fewer than
    /// [`VulkanRenderer::paths_per_launch`]: a 100 × 100 view alone leaves most of a GPU idle.
    /// The views' random streams do not depend on the batching, so with the same samples per
    /// launch the images are the same bit for bit; 1 traces every view on its own.
    pub fn set_max_views_per_launch(&mut self, views: u32) {
        self.max_views_per_launch = views.max(1);
    }

    /// Image views of `group` (consecutive views of one image sensor) traced per launch.
    fn views_per_launch(&self, pass: &Pass, group: &std::ops::Range<usize>) -> usize {
        let pv = &pass.views[group.start];
        let pixels = (pv.grid.width as u64 * pv.grid.height as u64).max(1);
        let paths = pixels * u64::from(pv.spp.clamp(1, FLUSH_SAMPLES));
        let by_paths = self.paths_per_launch / paths;
        let by_memory = BATCH_SUMS_BYTES / (2 * pass.n_bands as u64 * pixels * 4);
        let by_dispatch = self.ctx.limits.max_dispatch / pixels;
        by_paths
            .min(by_memory)
            .min(by_dispatch)
            .min(MAX_LAUNCH_VIEWS)
            .min(u64::from(self.max_views_per_launch))
            .min(group.len() as u64)
            .max(1) as usize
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
        pass: &Pass,
        progress: &dyn Progress,
    ) -> Result<Render> {
        let n = pass.n_bands;
        let shape = pass.shape();
        let slot = pipeline_slot(shape);
        let mut timings = Vec::new();
        if self.pipelines[slot].is_none() {
            // A shape other than the one created with the renderer.
            let t0 = Instant::now();
            let raw = self.pipeline_cache.raw;
            self.pipelines[slot] = Some(RtPipeline::new(&self.ctx, shape, raw)?);
            self.pipeline_cache.save();
            timings.push(timing("render_pipeline", t0));
        }
        self.ctx.reset_memory_peak();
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
            surround_black: pass.surround_black as u32,
        };
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let pass_buf = self
            .ctx
            .upload_buffer("pass", bytemuck::bytes_of(&gpu_pass), storage)?;
        let mat_buf =
            self.ctx
                .upload_buffer("materials", bytemuck::cast_slice(&materials), storage)?;
        let groups = view_groups(pass);
        let (cameras, directions) = gpu_cameras(pass, &groups);
        let cam_buf = self
            .ctx
            .upload_buffer("cameras", bytemuck::cast_slice(&cameras), storage)?;
        let dir_buf =
            self.ctx
                .upload_buffer("directions", bytemuck::cast_slice(&directions), storage)?;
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
        let pipeline = self.pipelines[slot].as_ref().expect("created above");
        let ctx = &self.ctx;

        // Sum and count buffers, sized for the largest launch: an image's 2 × bands sums per
        // pixel per view traced together, or a directional-BRF sensor's (moments + 1) floats
        // per direction and cell (`sylva_render::brf_moments`, and the current sample's g_k).
        let mut sums_floats = 1u64;
        let mut max_pixels = 1u64;
        let mut batches = Vec::with_capacity(groups.len());
        for g in &groups {
            let pv = &pass.views[g.start];
            let cells = pv.grid.width as u64 * pv.grid.height as u64;
            let floats = if pv.camera == PassCamera::Brf {
                batches.push(1);
                (moments(n) as u64 + 1) * g.len() as u64 * cells
            } else {
                let views = self.views_per_launch(pass, g);
                batches.push(views);
                max_pixels = max_pixels.max(cells * views as u64);
                2 * n as u64 * cells * views as u64
            };
            sums_floats = sums_floats.max(floats);
        }
        let sums_bytes = sums_floats * 4;
        if sums_bytes > MAX_SUMS_BYTES {
            return Err(Error::Limit(format!(
                "the image sums need {sums_bytes} bytes, over the {MAX_SUMS_BYTES}-byte limit of one storage buffer (fewer pixels, brf cells or directions per sensor)"
            )));
        }
        let counts_bytes = max_pixels * 4;
        let rays_bytes = RAY_COUNTER_SLOTS * 4;
        let image_usage =
            storage | vk::BufferUsageFlags::TRANSFER_SRC | vk::BufferUsageFlags::TRANSFER_DST;
        let sums = ctx.create_buffer(BufferDesc::gpu_only("sums", sums_bytes, image_usage))?;
        let counts =
            ctx.create_buffer(BufferDesc::gpu_only("counts", counts_bytes, image_usage))?;
        let rays = ctx.create_buffer(BufferDesc::gpu_only("rays", rays_bytes, image_usage))?;
        let readback = ctx.create_buffer(BufferDesc::readback(
            "readback",
            sums_bytes + counts_bytes + rays_bytes,
        ))?;
        pipeline.write_descriptors(
            tlas.raw,
            [
                &pass_buf, &mat_buf, tri_buf, &sums, &counts, &rays, &cam_buf, &dir_buf,
            ],
        );
        stats.device_memory_trace_bytes = ctx.memory().device;

        let bufs = ImageBuffers {
            sums: &sums,
            counts: &counts,
            rays: &rays,
            readback: &readback,
        };
        let mut trace = Trace {
            r: self,
            p: pipeline,
            bufs,
            pass,
            spec: &pass.spec,
            progress,
            clock: Clock::default(),
        };
        let mut views = Vec::with_capacity(pass.views.len());
        for (g, &batch) in groups.iter().zip(&batches) {
            if pass.views[g.start].camera == PassCamera::Brf {
                views.extend(trace.render_brf(g.clone())?);
            } else {
                for start in g.clone().step_by(batch) {
                    views.extend(trace.render_images(start..(start + batch).min(g.end))?);
                }
            }
        }
        let clock = trace.clock;
        timings.push(Timing {
            stage: "trace".into(),
            seconds: clock.trace_s,
        });
        timings.push(Timing {
            stage: "readback".into(),
            seconds: clock.readback_s,
        });
        stats.device_memory_peak_bytes = ctx.memory().device_peak;
        stats.rays = clock.rays;
        stats.launches = clock.launches;
        stats.timings = timings.clone();
        drop((
            readback, rays, counts, sums, dir_buf, cam_buf, mat_buf, pass_buf,
        ));
        self.stats = Some(stats);
        Ok(Render {
            backend: "vulkan".into(),
            device: self.ctx.info.description(),
            views,
            timings,
            rays: clock.rays,
        })
    }

    /// Zeroes the sums, the ray counters and the per-pixel counts.
    fn clear(&self, b: &ImageBuffers<'_>) -> Result<()> {
        let d = &self.ctx.device;
        self.ctx.submit_and_wait("clearing the image sums", |cmd| {
            // SAFETY: the buffers are alive, have TRANSFER_DST usage and are idle.
            unsafe {
                d.cmd_fill_buffer(cmd, b.sums.raw, 0, vk::WHOLE_SIZE, 0);
                d.cmd_fill_buffer(cmd, b.rays.raw, 0, vk::WHOLE_SIZE, 0);
                d.cmd_fill_buffer(cmd, b.counts.raw, 0, vk::WHOLE_SIZE, 0);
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

    /// One launch of `width` × `rows` × `views` invocations.
    fn launch(
        &self,
        p: &RtPipeline,
        launch: &GpuLaunch,
        width: u32,
        rows: u32,
        views: u32,
    ) -> Result<()> {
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
                self.ctx.rt.cmd_trace_rays(
                    cmd, &p.raygen, &p.miss, &p.hit, &callable, width, rows, views,
                );
            }
        })
    }

    /// Copies the first `acc.len()` sums, the ray counters and the first `counts.len()`
    /// per-pixel counts to the host, folds them into `acc` and `counts` (a count of
    /// [`COUNT_OUTSIDE`] marks the pixel for good) and zeroes the device's copies; returns the
    /// rays counted since the last flush.
    fn flush(&self, b: &ImageBuffers<'_>, acc: &mut [f64], counts: &mut [u32]) -> Result<u64> {
        let d = &self.ctx.device;
        let used = acc.len() as u64 * 4;
        let rays_at = used;
        let counts_at = used + RAY_COUNTER_SLOTS * 4;
        let counts_bytes = counts.len() as u64 * 4;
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
                    if counts_bytes > 0 {
                        regions.push((
                            b.counts.raw,
                            vk::BufferCopy::default()
                                .dst_offset(counts_at)
                                .size(counts_bytes),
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
                    d.cmd_fill_buffer(cmd, b.counts.raw, 0, vk::WHOLE_SIZE, 0);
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
        let flags: &[u32] =
            bytemuck::cast_slice(&bytes[counts_at as usize..(counts_at + counts_bytes) as usize]);
        for (c, &f) in counts.iter_mut().zip(flags) {
            *c = if f == COUNT_OUTSIDE || *c == COUNT_OUTSIDE {
                COUNT_OUTSIDE
            } else {
                c.saturating_add(f).min(COUNT_OUTSIDE - 1)
            };
        }
        Ok(counted)
    }
}

/// One render's tracing: the renderer, its pipeline and buffers, what is rendered, and what
/// the launches add up to.
struct Trace<'a> {
    r: &'a VulkanRenderer,
    p: &'a RtPipeline,
    bufs: ImageBuffers<'a>,
    pass: &'a Pass,
    spec: &'a RenderSpec,
    progress: &'a dyn Progress,
    clock: Clock,
}

impl Trace<'_> {
    /// Renders the image views `batch` of the pass (consecutive views of one orthographic,
    /// pinhole or fisheye sensor on one grid): their first round together, each launch tracing
    /// every view of the batch, then each view on its own in rounds while its target asks for
    /// more samples.
    fn render_images(&mut self, batch: std::ops::Range<usize>) -> Result<Vec<ViewImage>> {
        let (pass, spec) = (self.pass, self.spec);
        let pv = &pass.views[batch.start];
        let pixels = pv.grid.width as usize * pv.grid.height as usize;
        let block = 2 * pass.n_bands * pixels;
        let n_views = batch.len();
        let mut acc = vec![0.0f64; n_views * block];
        let mut counts = vec![0u32; n_views * pixels];
        let t = Instant::now();
        self.r.clear(&self.bufs)?;
        self.clock.readback_s += t.elapsed().as_secs_f64();
        self.progress.start(
            &format!("vulkan {}", spec.sensors[pv.sensor].name),
            (n_views * pixels) as u64 * pv.spp as u64,
        );
        self.trace_range(
            &image_launch(pass, batch.start),
            1,
            n_views as u32,
            0..pv.spp,
            &mut acc,
            &mut counts,
        )?;
        self.progress.finish();
        batch
            .enumerate()
            .map(|(z, vi)| {
                let acc = acc[z * block..(z + 1) * block].to_vec();
                let counts = counts[z * pixels..(z + 1) * pixels].to_vec();
                self.finish_image(vi, acc, counts)
            })
            .collect()
    }

    /// Image view `vi` from the sums `acc` and counts of its first round: more rounds, the
    /// view alone, while its target asks for more samples.
    fn finish_image(
        &mut self,
        vi: usize,
        mut acc: Vec<f64>,
        mut counts: Vec<u32>,
    ) -> Result<ViewImage> {
        let (pass, spec) = (self.pass, self.spec);
        let pv = &pass.views[vi];
        let n = pass.n_bands;
        let (w, h) = (pv.grid.width, pv.grid.height);
        let pixels = w as usize * h as usize;
        let sensor = &spec.sensors[pv.sensor];
        let mut done = pv.spp;
        loop {
            let t = Instant::now();
            let fisheye = matches!(pv.camera, PassCamera::Fisheye(_));
            let nodata: Vec<bool> = counts
                .iter()
                .map(|&c| if fisheye { c == COUNT_OUTSIDE } else { c > 0 })
                .collect();
            let bands: Vec<BandImage> = (0..n)
                .map(|b| {
                    BandImage::from_sums(
                        &acc[2 * b * pixels..(2 * b + 1) * pixels],
                        &acc[(2 * b + 1) * pixels..(2 * b + 2) * pixels],
                        done,
                        &nodata,
                    )
                })
                .collect();
            let gap = fisheye.then(|| {
                // A gap indicator's square is itself.
                let g: Vec<f64> = counts
                    .iter()
                    .map(|&c| if c == COUNT_OUTSIDE { 0.0 } else { c as f64 })
                    .collect();
                BandImage::from_sums(&g, &g, done, &nodata)
            });
            self.clock.readback_s += t.elapsed().as_secs_f64();
            let Some(total) = rounds::next_round(pass, pv, &bands, done) else {
                return Ok(ViewImage {
                    sensor: sensor.name.clone(),
                    view: sensor.views[pv.view].clone(),
                    width: w,
                    height: h,
                    spp: done,
                    bands,
                    nodata: nodata.iter().filter(|&&f| f).count() as u64,
                    gap,
                });
            };
            // The device sums are zero after the last flush.
            self.progress.start(
                &format!("vulkan {}", sensor.name),
                pixels as u64 * (total - done) as u64,
            );
            self.trace_range(
                &image_launch(pass, vi),
                1,
                1,
                done..total,
                &mut acc,
                &mut counts,
            )?;
            self.progress.finish();
            done = total;
        }
    }

    /// Renders the directions `group` of one directional-BRF sensor from one set of shared
    /// samples: 1 × 1 images of each direction's cell-mean radiance (BRF = π · mean) and its
    /// standard error, in rounds while any direction's target asks for more samples.
    fn render_brf(&mut self, group: std::ops::Range<usize>) -> Result<Vec<ViewImage>> {
        let (pass, spec) = (self.pass, self.spec);
        let pv0 = &pass.views[group.start];
        let n = pass.n_bands;
        let k_dirs = group.len();
        let cells = pv0.grid.width as usize * pv0.grid.height as usize;
        let base = GpuLaunch {
            grid_x: pv0.grid.x,
            grid_y: pv0.grid.y,
            z_ref: pv0.grid.z_ref,
            width: pv0.grid.width,
            height: pv0.grid.height,
            stream: pv0.stream,
            view: group.start as u32,
            ..GpuLaunch::default()
        };
        let sensor = &spec.sensors[pv0.sensor];
        let mut acc = vec![0.0f64; k_dirs * moments(n) * cells];
        let t = Instant::now();
        self.r.clear(&self.bufs)?;
        self.clock.readback_s += t.elapsed().as_secs_f64();
        // A sample traces a primary ray, up to one (cheaper, any-hit) shadow ray per direction
        // and one or two image-like paths: launches are shortened by about that ratio.
        let cost = 1 + k_dirs as u64 / 2;
        let mut done = 0u32;
        let mut total = pv0.spp;
        loop {
            self.progress.start(
                &format!("vulkan {}", sensor.name),
                cells as u64 * (total - done) as u64,
            );
            self.trace_range(&base, cost, 1, done..total, &mut acc, &mut [])?;
            self.progress.finish();
            done = total;
            let m = moments(n);
            let images: Vec<Vec<BandImage>> = (0..k_dirs)
                .map(|k| direction_bands(n, cells, done, |c, q| acc[(k * m + q) * cells + c]))
                .collect();
            let next = group
                .clone()
                .zip(&images)
                .filter_map(|(vi, bands)| rounds::next_round(pass, &pass.views[vi], bands, done))
                .max();
            if let Some(next) = next {
                total = next;
                continue;
            }
            return Ok(group
                .zip(images)
                .map(|(vi, bands)| ViewImage {
                    sensor: sensor.name.clone(),
                    view: sensor.views[pass.views[vi].view].clone(),
                    width: 1,
                    height: 1,
                    spp: done,
                    bands,
                    nodata: 0,
                    gap: None,
                })
                .collect());
        }
    }

    /// Traces `samples` over the `base.width` × `base.height` invocations of
    /// `base` in launches of at most [`VulkanRenderer::paths_per_launch`] / `cost` paths (rows
    /// of the grid, blocks of samples), folding the device sums into `acc` (the first
    /// `acc.len()` floats of the sum buffer) and the per-pixel counts into `counts` (none for a
    /// directional-BRF sensor) at least every [`FLUSH_SAMPLES`] samples and at the end.
    fn trace_range(
        &mut self,
        base: &GpuLaunch,
        cost: u64,
        views: u32,
        samples: std::ops::Range<u32>,
        acc: &mut [f64],
        counts: &mut [u32],
    ) -> Result<()> {
        let (s_begin, s_end) = (samples.start, samples.end);
        let (w, h) = (base.width, base.height);
        let row_paths = w as u64 * views as u64;
        let pixels = row_paths * h as u64;
        let budget = (self.r.paths_per_launch / cost.max(1)).max(1);
        let per_pixel = (budget / pixels).max(1);
        let k = per_pixel.min(FLUSH_SAMPLES as u64) as u32;
        let max_rows = (budget / row_paths)
            .min(self.r.ctx.limits.max_dispatch / row_paths)
            .max(1);
        let rows = if k == 1 {
            max_rows.min(h as u64) as u32
        } else {
            h
        };
        let mut in_buffer = 0u32;
        let mut s0 = s_begin;
        while s0 < s_end {
            let kk = k.min(s_end - s0);
            let mut row0 = 0u32;
            while row0 < h {
                let nrows = rows.min(h - row0);
                let launch = GpuLaunch {
                    row0,
                    sample0: s0,
                    samples: kk,
                    ..*base
                };
                if self.progress.cancelled() {
                    return Err(Error::Render(sylva_render::Error::Cancelled));
                }
                let t = Instant::now();
                self.r.launch(self.p, &launch, w, nrows, views)?;
                self.clock.trace_s += t.elapsed().as_secs_f64();
                self.clock.launches += 1;
                self.progress.advance(row_paths * nrows as u64 * kk as u64);
                row0 += nrows;
            }
            s0 += kk;
            in_buffer += kk;
            if s0 == s_end || in_buffer + k > FLUSH_SAMPLES {
                let t = Instant::now();
                self.clock.rays += self.r.flush(&self.bufs, acc, counts)?;
                self.clock.readback_s += t.elapsed().as_secs_f64();
                in_buffer = 0;
            }
        }
        Ok(())
    }
}

/// The per-render sum and count buffers.
struct ImageBuffers<'a> {
    sums: &'a Buffer,
    counts: &'a Buffer,
    rays: &'a Buffer,
    readback: &'a Buffer,
}

/// What the launches of a render add up to.
#[derive(Default)]
struct Clock {
    trace_s: f64,
    readback_s: f64,
    launches: u64,
    rays: u64,
}

/// The pass's views in render order, grouped: the consecutive directions of one
/// directional-BRF sensor (they share their samples), and the consecutive views of one image
/// sensor of one kind on one grid, with consecutive streams and the same first-round spp
/// (they can share launches, [`VulkanRenderer::set_max_views_per_launch`]).
fn view_groups(pass: &Pass) -> Vec<std::ops::Range<usize>> {
    let mut groups: Vec<std::ops::Range<usize>> = Vec::new();
    for (i, pv) in pass.views.iter().enumerate() {
        if let Some(last) = groups.last_mut() {
            let first = &pass.views[last.start];
            let together = if pv.camera == PassCamera::Brf {
                first.camera == PassCamera::Brf
            } else {
                std::mem::discriminant(&pv.camera) == std::mem::discriminant(&first.camera)
                    && pv.grid == first.grid
                    && pv.spp == first.spp
                    && u64::from(pv.stream) == u64::from(first.stream) + (i - last.start) as u64
            };
            if together && first.sensor == pv.sensor {
                last.end = i + 1;
                continue;
            }
        }
        groups.push(i..i + 1);
    }
    groups
}

/// The launch constants of image view `vi` (its first launch; a launch of several views takes
/// the first one's).
fn image_launch(pass: &Pass, vi: usize) -> GpuLaunch {
    let pv = &pass.views[vi];
    GpuLaunch {
        grid_x: pv.grid.x,
        grid_y: pv.grid.y,
        z_ref: pv.grid.z_ref,
        width: pv.grid.width,
        height: pv.grid.height,
        stream: pv.stream,
        view: vi as u32,
        ..GpuLaunch::default()
    }
}

/// One [`GpuCamera`] per pass view and the direction buffer (every view's `to_sensor`, so that
/// a directional-BRF group's directions start at its first view's index).
fn gpu_cameras(pass: &Pass, groups: &[std::ops::Range<usize>]) -> (Vec<GpuCamera>, Vec<[f32; 4]>) {
    let mut cameras: Vec<GpuCamera> = pass
        .views
        .iter()
        .map(|pv| match pv.camera {
            PassCamera::Ortho => GpuCamera {
                kind: CAMERA_ORTHO,
                ..GpuCamera::default()
            },
            PassCamera::Pinhole(c) => GpuCamera {
                position: c.position.to_array(),
                kind: CAMERA_PINHOLE,
                forward: c.forward.to_array(),
                tan_half_x: c.tan_half_x,
                right: c.right.to_array(),
                tan_half_y: c.tan_half_y,
                up: c.up.to_array(),
                ..GpuCamera::default()
            },
            PassCamera::Fisheye(f) => GpuCamera {
                position: f.position.to_array(),
                kind: CAMERA_FISHEYE,
                half_fov: f.half_fov,
                looking_up: f.looking_up as u32,
                ..GpuCamera::default()
            },
            PassCamera::Brf => GpuCamera {
                kind: CAMERA_BRF,
                ..GpuCamera::default()
            },
        })
        .collect();
    for g in groups {
        if pass.views[g.start].camera == PassCamera::Brf {
            cameras[g.start].dir0 = g.start as u32;
            cameras[g.start].n_dirs = g.len() as u32;
        }
    }
    let directions = pass
        .views
        .iter()
        .map(|pv| {
            let v = pv.to_sensor;
            [v.x, v.y, v.z, 0.0]
        })
        .collect();
    (cameras, directions)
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
        pass: &Pass,
        progress: &dyn Progress,
    ) -> sylva_render::Result<Render> {
        let out = self.render_impl(scene, pass, progress);
        if out.is_err() {
            // After a failed render (a lost device, say) nothing on the device is trusted.
            self.cache = None;
        }
        out.map_err(Into::into)
    }
}
