#version 460
// The ray-generation shader: one invocation per pixel of the launch's rows (per start cell of
// a directional-BRF sensor), tracing the launch's samples as one loop over path segments
// without recursion (a finished path starts the next sample at once), exactly as
// docs/PHYSICS_CHOICES.md ("One sample", "Tracing inside the periodic prism") and ISSUE 9's
// sample semantics (cameras, directional BRF). Every physical quantity comes from
// include/optics.glsl; this file only traces and keeps the books.
#extension GL_EXT_ray_tracing : require
#extension GL_EXT_scalar_block_layout : require
#extension GL_GOOGLE_include_directive : require

#include "include/layout.glsl"
#include "include/optics.glsl"

layout(set = 0, binding = BINDING_TLAS) uniform accelerationStructureEXT tlas;
layout(set = 0, binding = BINDING_PASS, scalar) readonly buffer PassBuffer { GpuPass g_pass; };
layout(set = 0, binding = BINDING_MATERIALS, scalar) readonly buffer MaterialBuffer {
    GpuMaterial materials[];
};
// Images, per band b: the sums of L at [(2b) * pixels + pixel], of L² at [(2b + 1) * pixels +
// pixel]. Directional BRF, per direction k with M = 2 + 3 * N_BANDS moments (mirrors
// sylva_render::brf_moments): sum q of a cell's samples at [(k * M + q) * cells + cell] (q = 0:
// Σ B, 1: Σ B², 2 + 3b: Σ A_b, then Σ A_b², Σ A_b·B), then per-sample scratch at
// [n_dirs * M * cells + k * cells + cell] holding g_k while a sample is traced.
layout(set = 0, binding = BINDING_SUMS, scalar) buffer SumBuffer { float sums[]; };
// Per pixel: the no-data samples (orthographic, pinhole) or the gap samples (fisheye;
// COUNT_OUTSIDE for a pixel outside the image circle). Unused by the directional-BRF sensor.
layout(set = 0, binding = BINDING_COUNTS, scalar) buffer CountBuffer { uint counts[]; };
layout(set = 0, binding = BINDING_RAYS, scalar) buffer RayBuffer { uint ray_counters[]; };
layout(set = 0, binding = BINDING_CAMERAS, scalar) readonly buffer CameraBuffer {
    GpuCamera cameras[];
};
// The directions of the pass's directional-BRF sensors (unit, toward the viewer; w unused).
layout(set = 0, binding = BINDING_DIRECTIONS, scalar) readonly buffer DirectionBuffer {
    vec4 directions[];
};
layout(push_constant, scalar) uniform LaunchBlock { GpuLaunch launch; };

// The pass's band count, fixed when the pipeline is created (one pipeline per count), so that
// the driver unrolls every band loop to exactly the bands in use and keeps them in registers.
layout(constant_id = 0) const uint N_BANDS = MAX_BANDS;
// Whether the pass has a directional-BRF sensor, fixed with the pipeline: without one the
// driver drops brf_cell's code, and compiles the pipeline several times faster.
layout(constant_id = 1) const bool HAS_BRF = true;

layout(location = 0) rayPayloadEXT HitPayload hit;
layout(location = 1) rayPayloadEXT uint shadow_occluded;

#define TRACE_HIT 0u
#define TRACE_ESCAPED 1u
#define TRACE_LOST 2u

// PI as f32 (std::f32::consts::PI).
#define PI_F32 3.14159265

// What one camera sample gave.
#define SAMPLE_OK 0u
#define SAMPLE_NODATA 1u
#define SAMPLE_GAP 2u

// Rays traced by this invocation, as the CPU backend counts them: one per trace_prism or
// occluded call (primary, continuation and shadow rays); the extra segments of a ray wrapped
// through the prism's side faces are one ray, not several.
uint g_rays = 0u;

// trace(o, d) of PHYSICS_CHOICES.md: the closest hit inside the prism, wrapping through the side
// faces under the periodic boundary. On a hit, `seg_origin` is the origin of the segment that hit
// (so the hit point is seg_origin + d * hit.t).
uint trace_prism(vec3 o, vec3 d, Prism prism, bool periodic, out vec3 seg_origin) {
    seg_origin = o;
    g_rays += 1u;
    if (periodic) {
        o = prism_wrap_point(prism, o);
    }
    for (uint wraps = 0u; wraps < MAX_WRAPS; ++wraps) {
        Exit e = prism_exit(prism, o, d);
        hit.hit = 0u;
        traceRayEXT(tlas, gl_RayFlagsOpaqueEXT, 0xff, 0, 0, 0, o, 0.0, d, e.t, 0);
        if (hit.hit != 0u) {
            // Mirrors World::refined_hit (sylva-cpu trace.rs): a point o + d t too coarse for
            // offset_origin is intersected again from just before it; a miss keeps the first hit.
            float back;
            vec3 x = o + d * hit.t;
            if (refine_back(o, hit.t, x, back)) {
                HitPayload first = hit;
                vec3 o2 = x - d * back;
                hit.hit = 0u;
                traceRayEXT(tlas, gl_RayFlagsOpaqueEXT, 0xff, 0, 0, 0, o2, 0.0, d, 2.0 * back, 0);
                if (hit.hit != 0u) {
                    seg_origin = o2;
                    return TRACE_HIT;
                }
                hit = first;
            }
            seg_origin = o;
            return TRACE_HIT;
        }
        if (e.kind == EXIT_TOP) {
            return TRACE_ESCAPED;
        }
        if (e.kind == EXIT_BOTTOM) {
            return TRACE_LOST;
        }
        if (periodic) {
            o = prism_wrap_through(prism, o + d * e.t, d, e.axis);
            continue;
        }
        return d.z > 0.0 ? TRACE_ESCAPED : TRACE_LOST;
    }
    return d.z >= 0.0 ? TRACE_ESCAPED : TRACE_LOST;
}

// occluded(o, s) of PHYSICS_CHOICES.md: the same loop with any-hit; escaping means not occluded.
bool occluded(vec3 o, vec3 d, Prism prism, bool periodic) {
    g_rays += 1u;
    if (periodic) {
        o = prism_wrap_point(prism, o);
    }
    const uint flags = gl_RayFlagsOpaqueEXT | gl_RayFlagsTerminateOnFirstHitEXT |
                       gl_RayFlagsSkipClosestHitShaderEXT;
    for (uint wraps = 0u; wraps < MAX_WRAPS; ++wraps) {
        Exit e = prism_exit(prism, o, d);
        shadow_occluded = 1u;
        traceRayEXT(tlas, flags, 0xff, 0, 0, 1, o, 0.0, d, e.t, 1);
        if (shadow_occluded != 0u) {
            return true;
        }
        if (e.kind == EXIT_TOP) {
            return false;
        }
        if (e.kind == EXIT_BOTTOM) {
            return true;
        }
        if (periodic) {
            o = prism_wrap_through(prism, o + d * e.t, d, e.axis);
            continue;
        }
        return d.z <= 0.0;
    }
    return d.z < 0.0;
}

// The work at path vertex x (material mi, facing normal n_f) of depth `depth`, as one iteration
// of PHYSICS_CHOICES.md "One sample": the sun through a shadow ray and the emission into L, then
// the step to the next segment. False when the path ends here; else (o, d) is the continuation
// ray.
bool vertex_step(vec3 x, vec3 n_f, uint mi, uint depth, inout Rng rng, Prism prism,
                 bool periodic, inout float beta[MAX_BANDS], inout float L[MAX_BANDS],
                 out vec3 o, out vec3 d) {
    uint n = N_BANDS;
    vec3 to_sun = g_pass.to_sun;
    float c = dot(n_f, to_sun);
    float rho[MAX_BANDS] = materials[mi].reflectance;
    float tau[MAX_BANDS] = materials[mi].transmittance;
    bool thin = materials[mi].thin != 0u;
    bool sunlit = false;
    if (c > 0.0 || thin) {
        vec3 s_org = offset_origin(x, c > 0.0 ? n_f : -n_f);
        sunlit = !occluded(s_org, to_sun, prism, periodic);
        if (sunlit) {
            float f[MAX_BANDS];
            float ac = sun_bsdf(rho, tau, n, c, f);
            for (uint b = 0u; b < MAX_BANDS; ++b) {
                if (b >= n) break;
                L[b] += beta[b] * f[b] * ac * g_pass.sun_irradiance[b];
            }
        }
    }
    for (uint b = 0u; b < MAX_BANDS; ++b) {
        if (b >= n) break;
        L[b] += beta[b] * (sunlit ? materials[mi].emission_sunlit[b]
                                  : materials[mi].emission_shaded[b]);
    }
    o = x;
    d = n_f;
    return next_segment(rho, tau, n, x, n_f, depth, g_pass.min_depth, g_pass.max_depth, rng,
                        beta, o, d);
}

// The radiance leaving the depth-0 vertex x (material mi) on the side of facing normal n_f:
// the path loop of PHYSICS_CHOICES.md "One sample" from its first vertex on, drawing from `rng`
// (mirrors radiance_from in crates/sylva-cpu/src/path.rs).
void radiance_from(vec3 x, vec3 n_f, uint mi, inout Rng rng, Prism prism, bool periodic,
                   out float L[MAX_BANDS]) {
    uint n = N_BANDS;
    float beta[MAX_BANDS];
    for (uint b = 0u; b < MAX_BANDS; ++b) {
        beta[b] = 1.0;
        L[b] = 0.0;
    }
    for (uint depth = 0u; depth < g_pass.max_depth; ++depth) {
        vec3 o;
        vec3 d;
        if (!vertex_step(x, n_f, mi, depth, rng, prism, periodic, beta, L, o, d)) {
            break;
        }
        vec3 seg_origin;
        uint status = trace_prism(o, d, prism, periodic, seg_origin);
        if (status != TRACE_HIT) {
            if (status == TRACE_ESCAPED) {
                for (uint b = 0u; b < MAX_BANDS; ++b) {
                    if (b >= n) break;
                    L[b] += beta[b] * g_pass.sky_radiance[b];
                }
            }
            break;
        }
        mi = hit.material;
        x = seg_origin + d * hit.t;
        n_f = facing_normal(hit.normal, d);
    }
}

// camera_ray's answer when the sample has a primary ray to trace (else SAMPLE_NODATA or
// SAMPLE_GAP: the ray never enters the prism).
#define SAMPLE_RAY 3u

// The primary ray of one sample of pixel (col, row) of view `view` (orthographic, pinhole or
// fisheye), drawing the pixel jitter from `rng` (the sample's first two draws).
uint camera_ray(GpuCamera cam, uint view, uint col, uint row, Prism prism, bool periodic,
                inout Rng rng, out vec3 o, out vec3 d) {
    float ju = rng_next_f32(rng);
    float jv = rng_next_f32(rng);
    o = cam.position;
    d = vec3(0.0, 0.0, -1.0);
    if (cam.kind == CAMERA_FISHEYE) {
        Fisheye f = Fisheye(cam.position, cam.looking_up != 0u, cam.half_fov, launch.width);
        // A jittered point outside the circle takes the pixel centre's direction (no draw).
        if (!fisheye_ray_dir(f, col, row, ju, jv, d)) {
            fisheye_ray_dir(f, col, row, 0.5, 0.5, d);
        }
        return camera_start(cam.position, d, prism, periodic, o) ? SAMPLE_RAY : SAMPLE_GAP;
    }
    if (cam.kind == CAMERA_PINHOLE) {
        Pinhole p = Pinhole(cam.position, cam.forward, cam.right, cam.up, cam.tan_half_x,
                            cam.tan_half_y, launch.width, launch.height);
        d = pinhole_ray_dir(p, col, row, ju, jv);
        return camera_start(cam.position, d, prism, periodic, o) ? SAMPLE_RAY : SAMPLE_NODATA;
    }
    OrthoGrid grid =
        OrthoGrid(launch.grid_x, launch.grid_y, launch.width, launch.height, launch.z_ref);
    vec3 p = cell_point(grid, col, row, ju, jv);
    vec3 to_sensor = directions[view].xyz;
    d = -to_sensor;
    return ortho_start(p, to_sensor, prism, periodic, o) ? SAMPLE_RAY : SAMPLE_NODATA;
}

// Adds one finished sample (its radiance L, zero for a no-data sample, and what it gave, r) to
// the pixel's sums s1 (of L) and s2 (of L²) and to its count of no-data or gap samples. Under a
// black surround a no-data sample counts as radiance 0 instead.
void add_sample(uint r, float L[MAX_BANDS], inout float s1[MAX_BANDS],
                inout float s2[MAX_BANDS], inout uint counted) {
    if (r == SAMPLE_NODATA && g_pass.surround_black == 0u) {
        counted += 1u;
        return;
    }
    if (r == SAMPLE_GAP) {
        counted += 1u;
    }
    for (uint b = 0u; b < MAX_BANDS; ++b) {
        if (b >= N_BANDS) break;
        s1[b] += L[b];
        s2[b] += L[b] * L[b];
    }
}

// The launch's samples of cell (col, row) of a directional-BRF sensor (ISSUE 9 "Brf"; mirrors
// render_cell in crates/sylva-cpu/src/brf.rs): per sample, the primary ray of a random
// direction j; g_k = (n_f·v_k) / cos θ_k of its hit for every direction that sees it (signed by
// the side; 0 if hidden), kept in the scratch block while the sample is traced; one radiance
// estimate per side seen; each direction's weight w_k = K · |g_k| / Σ|g| and value w_k times
// its side's radiance.
void brf_cell(GpuCamera cam, uint col, uint row, Prism prism, bool periodic) {
    uint cells = launch.width;
    uint cell = row * cells + col;
    uint n_cells = cells * launch.height;
    uint k_dirs = cam.n_dirs;
    uint m = 2u + 3u * N_BANDS;
    uint scratch = k_dirs * m * n_cells;
    OrthoGrid grid =
        OrthoGrid(launch.grid_x, launch.grid_y, launch.width, launch.height, launch.z_ref);
    for (uint s = 0u; s < launch.samples; ++s) {
        Rng rng = rng_new(g_pass.seed_key, launch.stream, cell, launch.sample0 + s);
        uint j = min(uint(rng_next_f32(rng) * float(k_dirs)), k_dirs - 1u);
        float u = rng_next_f32(rng);
        float v = rng_next_f32(rng);
        vec3 v_j = directions[cam.dir0 + j].xyz;
        vec3 p = cell_point(grid, col, row, u, v);
        float front[MAX_BANDS];
        float back[MAX_BANDS];
        for (uint b = 0u; b < MAX_BANDS; ++b) {
            front[b] = 0.0;
            back[b] = 0.0;
        }
        float total = 0.0;
        bool seen = false;
        vec3 o;
        if (ortho_start(p, v_j, prism, periodic, o)) {
            vec3 seg_origin;
            if (trace_prism(o, -v_j, prism, periodic, seg_origin) == TRACE_HIT) {
                seen = true;
                uint mi = hit.material;
                vec3 x = seg_origin + (-v_j) * hit.t;
                vec3 n_f = facing_normal(hit.normal, -v_j);
                bool thin = materials[mi].thin != 0u;
                bool any_back = false;
                for (uint k = 0u; k < k_dirs; ++k) {
                    vec3 vk = directions[cam.dir0 + k].xyz;
                    float c = dot(n_f, vk);
                    bool visible = k == j;
                    if (!visible && (c > 0.0 || (c < 0.0 && thin))) {
                        vec3 side = c > 0.0 ? n_f : -n_f;
                        visible = !occluded(offset_origin(x, side), vk, prism, periodic);
                    }
                    float g = visible ? c / vk.z : 0.0;
                    sums[scratch + k * n_cells + cell] = g;
                    total += abs(g);
                    any_back = any_back || g < 0.0;
                }
                // The front's radiance, then the back's where a direction sees it: one
                // path loop in the code for both sides (the driver compiles it once).
                uint sides = any_back ? 2u : 1u;
                for (uint side = 0u; side < sides; ++side) {
                    float l[MAX_BANDS];
                    radiance_from(x, side == 0u ? n_f : -n_f, mi, rng, prism, periodic, l);
                    if (side == 0u) {
                        front = l;
                    } else {
                        back = l;
                    }
                }
            }
        }
        // The sample's weight and values per direction (A = w · L, a radiance: BRF = π · mean).
        for (uint k = 0u; k < k_dirs; ++k) {
            float g = seen ? sums[scratch + k * n_cells + cell] : 0.0;
            float w = total > 0.0 && g != 0.0 ? float(k_dirs) * abs(g) / total : 0.0;
            float wb = w - 1.0;
            uint base = k * m;
            sums[base * n_cells + cell] += wb;
            sums[(base + 1u) * n_cells + cell] += wb * wb;
            for (uint b = 0u; b < MAX_BANDS; ++b) {
                if (b >= N_BANDS) break;
                float a = (g > 0.0 ? front[b] : back[b]) * w;
                uint q = base + 2u + 3u * b;
                sums[q * n_cells + cell] += a;
                sums[(q + 1u) * n_cells + cell] += a * a;
                sums[(q + 2u) * n_cells + cell] += a * wb;
            }
        }
    }
}

void main() {
    uint col = gl_LaunchIDEXT.x;
    uint row = launch.row0 + gl_LaunchIDEXT.y;
    if (col >= launch.width || row >= launch.height) {
        return;
    }
    uint pixel = row * launch.width + col;
    uint n = N_BANDS;
    Prism prism = Prism(g_pass.prism_x, g_pass.prism_y, g_pass.prism_z);
    bool periodic = g_pass.periodic != 0u;
    // Launch depth z is the launch's view z (a directional-BRF sensor: always one).
    uint z = gl_LaunchIDEXT.z;
    uint view = launch.view + z;
    uint stream = launch.stream + z;
    uint pixels = launch.width * launch.height;
    GpuCamera cam = cameras[view];
    if (HAS_BRF && cam.kind == CAMERA_BRF) {
        brf_cell(cam, col, row, prism, periodic);
        atomicAdd(ray_counters[pixel % RAY_COUNTER_SLOTS], g_rays);
        return;
    }
    if (cam.kind == CAMERA_FISHEYE) {
        float angle;
        Fisheye f = Fisheye(cam.position, cam.looking_up != 0u, cam.half_fov, launch.width);
        if (!fisheye_pixel_axis_angle(f, col, row, angle)) {
            counts[z * pixels + pixel] = COUNT_OUTSIDE;
            return;
        }
    }
    float s1[MAX_BANDS];
    float s2[MAX_BANDS];
    float beta[MAX_BANDS];
    float L[MAX_BANDS];
    for (uint b = 0u; b < MAX_BANDS; ++b) {
        s1[b] = 0.0;
        s2[b] = 0.0;
        beta[b] = 1.0;
        L[b] = 0.0;
    }
    uint counted = 0u;
    // The launch's samples as one loop over path segments, one traced ray per iteration (after
    // a vertex's shadow ray): a lane whose path ends begins its next sample at once, so a
    // subgroup's lanes stay busy instead of waiting, sample by sample, for their longest path
    // (path regeneration). Each sample draws from its own stream in the order of a sample
    // traced alone and the samples are added in order, so the sums are those of one path loop
    // per sample.
    uint k = 0u;
    bool at_vertex = false;
    Rng rng = rng_new(g_pass.seed_key, stream, pixel, launch.sample0);
    vec3 x = vec3(0.0);
    vec3 n_f = vec3(0.0, 0.0, 1.0);
    uint mi = 0u;
    uint depth = 0u;
    bool is_fisheye = cam.kind == CAMERA_FISHEYE;
    while (true) {
        vec3 o = vec3(0.0);
        vec3 d = vec3(0.0, 0.0, -1.0);
        bool ray = false;
        bool primary = false;
        if (at_vertex) {
            ray = vertex_step(x, n_f, mi, depth, rng, prism, periodic, beta, L, o, d);
            if (!ray) {
                add_sample(SAMPLE_OK, L, s1, s2, counted);
                at_vertex = false;
            }
        }
        while (!ray && k < launch.samples) {
            rng = rng_new(g_pass.seed_key, stream, pixel, launch.sample0 + k);
            k += 1u;
            uint r = camera_ray(cam, view, col, row, prism, periodic, rng, o, d);
            if (r == SAMPLE_RAY) {
                ray = true;
                primary = true;
            } else {
                for (uint b = 0u; b < MAX_BANDS; ++b) {
                    L[b] = r == SAMPLE_GAP && b < n ? g_pass.sky_radiance[b] : 0.0;
                }
                add_sample(r, L, s1, s2, counted);
            }
        }
        if (!ray) {
            break;
        }
        vec3 seg_origin;
        uint status = trace_prism(o, d, prism, periodic, seg_origin);
        if (status == TRACE_HIT) {
            if (primary) {
                depth = 0u;
                for (uint b = 0u; b < MAX_BANDS; ++b) {
                    beta[b] = 1.0;
                    L[b] = 0.0;
                }
            } else {
                depth += 1u;
            }
            mi = hit.material;
            x = seg_origin + d * hit.t;
            n_f = facing_normal(hit.normal, d);
            at_vertex = depth < g_pass.max_depth;
            if (!at_vertex) {
                add_sample(SAMPLE_OK, L, s1, s2, counted);
            }
            continue;
        }
        // The ray met nothing: the sample ends here.
        at_vertex = false;
        uint r = SAMPLE_OK;
        if (primary) {
            // A fisheye's primary ray lost through the bottom sees the ground's underside
            // (radiance 0, not a gap); one that escapes is a gap, with the sky's radiance.
            bool gap = is_fisheye && status == TRACE_ESCAPED;
            r = is_fisheye ? (gap ? SAMPLE_GAP : SAMPLE_OK) : SAMPLE_NODATA;
            for (uint b = 0u; b < MAX_BANDS; ++b) {
                L[b] = gap && b < n ? g_pass.sky_radiance[b] : 0.0;
            }
        } else if (status == TRACE_ESCAPED) {
            for (uint b = 0u; b < MAX_BANDS; ++b) {
                if (b >= n) break;
                L[b] += beta[b] * g_pass.sky_radiance[b];
            }
        }
        add_sample(r, L, s1, s2, counted);
    }
    uint block = z * 2u * n * pixels;
    for (uint b = 0u; b < MAX_BANDS; ++b) {
        if (b >= n) break;
        sums[block + (2u * b) * pixels + pixel] += s1[b];
        sums[block + (2u * b + 1u) * pixels + pixel] += s2[b];
    }
    counts[z * pixels + pixel] += counted;
    atomicAdd(ray_counters[pixel % RAY_COUNTER_SLOTS], g_rays);
}
