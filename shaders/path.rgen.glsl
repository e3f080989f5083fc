#version 460
// The ray-generation shader: one invocation per pixel of the launch's rows (per photon cell for
// a directional-BRF sensor), looping over the launch's samples and, per sample, over path
// vertices without recursion, exactly as docs/PHYSICS_CHOICES.md ("One sample", "Tracing inside
// the periodic prism") and ISSUE 9's sample semantics (cameras, forward photons). Every physical
// quantity comes from include/optics.glsl; this file only traces and keeps the books.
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
// pixel]. Directional BRF, per direction k and band b with i = k * N_BANDS + b: the sums over a
// cell's samples at [(2i) * cells + cell] and of their squares at [(2i + 1) * cells + cell],
// then the current sample's value at [2 * n_dirs * N_BANDS * cells + i * cells + cell].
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

// The path loop of PHYSICS_CHOICES.md "One sample" from o along d, drawing from `rng`. Returns
// TRACE_HIT when the depth-0 ray hit something (L then holds the sample's radiance); else the
// depth-0 ray's status (TRACE_ESCAPED or TRACE_LOST), with L = 0.
uint path_loop(vec3 o, vec3 d, inout Rng rng, Prism prism, bool periodic,
               out float L[MAX_BANDS]) {
    uint n = N_BANDS;
    float beta[MAX_BANDS];
    for (uint b = 0u; b < MAX_BANDS; ++b) {
        beta[b] = 1.0;
        L[b] = 0.0;
    }
    vec3 to_sun = g_pass.to_sun;
    for (uint depth = 0u; depth < g_pass.max_depth; ++depth) {
        vec3 seg_origin;
        uint status = trace_prism(o, d, prism, periodic, seg_origin);
        if (status != TRACE_HIT) {
            if (depth == 0u) {
                return status;
            }
            if (status == TRACE_ESCAPED) {
                for (uint b = 0u; b < MAX_BANDS; ++b) {
                    if (b >= n) break;
                    L[b] += beta[b] * g_pass.sky_radiance[b];
                }
            }
            break;
        }
        uint mi = hit.material;
        vec3 x = seg_origin + d * hit.t;
        vec3 n_f = facing_normal(hit.normal, d);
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
        if (!next_segment(rho, tau, n, x, n_f, depth, g_pass.min_depth, g_pass.max_depth, rng,
                          beta, o, d)) {
            break;
        }
    }
    return TRACE_HIT;
}

// One sample of pixel (col, row) of the launch's view (orthographic, pinhole or fisheye).
uint sample_pixel(GpuCamera cam, uint col, uint row, uint pixel, uint sample_index, Prism prism,
                  bool periodic, out float L[MAX_BANDS]) {
    for (uint b = 0u; b < MAX_BANDS; ++b) {
        L[b] = 0.0;
    }
    Rng rng = rng_new(g_pass.seed_key, launch.stream, pixel, sample_index);
    float ju = rng_next_f32(rng);
    float jv = rng_next_f32(rng);
    vec3 o;
    vec3 d;
    if (cam.kind == CAMERA_FISHEYE) {
        Fisheye f = Fisheye(cam.position, cam.looking_up != 0u, cam.half_fov, launch.width);
        // A jittered point outside the circle takes the pixel centre's direction (no draw).
        if (!fisheye_ray_dir(f, col, row, ju, jv, d)) {
            fisheye_ray_dir(f, col, row, 0.5, 0.5, d);
        }
        bool gap = !camera_start(cam.position, d, prism, periodic, o);
        if (!gap) {
            uint status = path_loop(o, d, rng, prism, periodic, L);
            if (status == TRACE_LOST) {
                return SAMPLE_OK; // L = 0: the ground's underside, not a gap
            }
            gap = status == TRACE_ESCAPED;
        }
        if (gap) {
            for (uint b = 0u; b < MAX_BANDS; ++b) {
                if (b >= N_BANDS) break;
                L[b] = g_pass.sky_radiance[b];
            }
            return SAMPLE_GAP;
        }
        return SAMPLE_OK;
    }
    if (cam.kind == CAMERA_PINHOLE) {
        Pinhole p = Pinhole(cam.position, cam.forward, cam.right, cam.up, cam.tan_half_x,
                            cam.tan_half_y, launch.width, launch.height);
        d = pinhole_ray_dir(p, col, row, ju, jv);
        if (!camera_start(cam.position, d, prism, periodic, o)) {
            return SAMPLE_NODATA;
        }
    } else {
        OrthoGrid grid =
            OrthoGrid(launch.grid_x, launch.grid_y, launch.width, launch.height, launch.z_ref);
        vec3 p = cell_point(grid, col, row, ju, jv);
        if (!ortho_start(p, launch.to_sensor, prism, periodic, o)) {
            return SAMPLE_NODATA;
        }
        d = -launch.to_sensor;
    }
    return path_loop(o, d, rng, prism, periodic, L) == TRACE_HIT ? SAMPLE_OK : SAMPLE_NODATA;
}

// One forward photon of a directional-BRF sensor from o along d carrying horizontal irradiance
// E per band: at every vertex, connects to each of the sensor's directions and adds
// E · β · weight to the current sample's values (ISSUE 9 "Brf"; no sun NEE, emission or sky).
void photon_loop(vec3 o, vec3 d, inout Rng rng, float E[MAX_BANDS], GpuCamera cam, Prism prism,
                 bool periodic, uint cell, uint n_cells) {
    uint n = N_BANDS;
    uint scratch = 2u * cam.n_dirs * N_BANDS * n_cells;
    float beta[MAX_BANDS];
    for (uint b = 0u; b < MAX_BANDS; ++b) {
        beta[b] = 1.0;
    }
    for (uint depth = 0u; depth < g_pass.max_depth; ++depth) {
        vec3 seg_origin;
        if (trace_prism(o, d, prism, periodic, seg_origin) != TRACE_HIT) {
            break;
        }
        uint mi = hit.material;
        vec3 x = seg_origin + d * hit.t;
        vec3 n_f = facing_normal(hit.normal, d);
        float rho[MAX_BANDS] = materials[mi].reflectance;
        float tau[MAX_BANDS] = materials[mi].transmittance;
        for (uint k = 0u; k < cam.n_dirs; ++k) {
            vec3 v = directions[cam.dir0 + k].xyz;
            float w[MAX_BANDS];
            vec3 side;
            if (view_connection(rho, tau, n, n_f, v, w, side) &&
                !occluded(offset_origin(x, side), v, prism, periodic)) {
                for (uint b = 0u; b < MAX_BANDS; ++b) {
                    if (b >= n) break;
                    sums[scratch + (k * N_BANDS + b) * n_cells + cell] += E[b] * beta[b] * w[b];
                }
            }
        }
        if (!next_segment(rho, tau, n, x, n_f, depth, g_pass.min_depth, g_pass.max_depth, rng,
                          beta, o, d)) {
            break;
        }
    }
}

// The launch's samples of photon cell (col, row) of a directional-BRF sensor.
void brf_cell(GpuCamera cam, uint col, uint row, Prism prism, bool periodic) {
    uint cells = launch.width;
    uint cell = row * cells + col;
    uint n_cells = cells * launch.height;
    uint scratch = 2u * cam.n_dirs * N_BANDS * n_cells;
    OrthoGrid grid =
        OrthoGrid(launch.grid_x, launch.grid_y, launch.width, launch.height, launch.z_ref);
    float e_sun[MAX_BANDS] = g_pass.photon_sun;
    float e_sky[MAX_BANDS] = g_pass.photon_sky;
    for (uint s = 0u; s < launch.samples; ++s) {
        Rng rng = rng_new(g_pass.seed_key, launch.stream, cell, launch.sample0 + s);
        // The sun photon, then the sky photon, from the same stream.
        float u = rng_next_f32(rng);
        float v = rng_next_f32(rng);
        vec3 o = photon_start(grid, col, row, u, v, prism);
        photon_loop(o, -g_pass.to_sun, rng, e_sun, cam, prism, periodic, cell, n_cells);
        u = rng_next_f32(rng);
        v = rng_next_f32(rng);
        o = photon_start(grid, col, row, u, v, prism);
        float u1 = rng_next_f32(rng);
        float u2 = rng_next_f32(rng);
        vec3 d = sample_cosine(vec3(0.0, 0.0, -1.0), u1, u2);
        photon_loop(o, d, rng, e_sky, cam, prism, periodic, cell, n_cells);
        // The sample's value per direction and band, in radiance units (BRF = π · mean).
        for (uint k = 0u; k < cam.n_dirs; ++k) {
            for (uint b = 0u; b < MAX_BANDS; ++b) {
                if (b >= N_BANDS) break;
                uint i = k * N_BANDS + b;
                float value = sums[scratch + i * n_cells + cell] / PI_F32;
                sums[scratch + i * n_cells + cell] = 0.0;
                sums[(2u * i) * n_cells + cell] += value;
                sums[(2u * i + 1u) * n_cells + cell] += value * value;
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
    GpuCamera cam = cameras[launch.view];
    if (cam.kind == CAMERA_BRF) {
        brf_cell(cam, col, row, prism, periodic);
        atomicAdd(ray_counters[pixel % RAY_COUNTER_SLOTS], g_rays);
        return;
    }
    if (cam.kind == CAMERA_FISHEYE) {
        float angle;
        Fisheye f = Fisheye(cam.position, cam.looking_up != 0u, cam.half_fov, launch.width);
        if (!fisheye_pixel_axis_angle(f, col, row, angle)) {
            counts[pixel] = COUNT_OUTSIDE;
            return;
        }
    }
    float s1[MAX_BANDS];
    float s2[MAX_BANDS];
    for (uint b = 0u; b < MAX_BANDS; ++b) {
        s1[b] = 0.0;
        s2[b] = 0.0;
    }
    uint counted = 0u;
    for (uint k = 0u; k < launch.samples; ++k) {
        float L[MAX_BANDS];
        uint r = sample_pixel(cam, col, row, pixel, launch.sample0 + k, prism, periodic, L);
        if (r == SAMPLE_NODATA) {
            counted += 1u;
            continue;
        }
        if (r == SAMPLE_GAP) {
            counted += 1u;
        }
        for (uint b = 0u; b < MAX_BANDS; ++b) {
            if (b >= n) break;
            s1[b] += L[b];
            s2[b] += L[b] * L[b];
        }
    }
    uint pixels = launch.width * launch.height;
    for (uint b = 0u; b < MAX_BANDS; ++b) {
        if (b >= n) break;
        sums[(2u * b) * pixels + pixel] += s1[b];
        sums[(2u * b + 1u) * pixels + pixel] += s2[b];
    }
    counts[pixel] += counted;
    atomicAdd(ray_counters[pixel % RAY_COUNTER_SLOTS], g_rays);
}
