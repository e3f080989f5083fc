#version 460
// The ray-generation shader: one invocation per pixel of the launch's rows, looping over the
// launch's samples and, per sample, over path vertices without recursion, exactly as
// docs/PHYSICS_CHOICES.md ("One sample", "Tracing inside the periodic prism"). Every physical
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
// Per band b: the sums of L at [(2b) * pixels + pixel], of L² at [(2b + 1) * pixels + pixel].
layout(set = 0, binding = BINDING_SUMS, scalar) buffer SumBuffer { float sums[]; };
layout(set = 0, binding = BINDING_NODATA, scalar) buffer NodataBuffer { uint nodata[]; };
layout(set = 0, binding = BINDING_RAYS, scalar) buffer RayBuffer { uint ray_counters[]; };
layout(push_constant, scalar) uniform LaunchBlock { GpuLaunch launch; };

// The pass's band count, fixed when the pipeline is created (one pipeline per count), so that
// the driver unrolls every band loop to exactly the bands in use and keeps them in registers.
layout(constant_id = 0) const uint N_BANDS = MAX_BANDS;

layout(location = 0) rayPayloadEXT HitPayload hit;
layout(location = 1) rayPayloadEXT uint shadow_occluded;

#define TRACE_HIT 0u
#define TRACE_ESCAPED 1u
#define TRACE_LOST 2u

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

// One sample of PHYSICS_CHOICES.md "One sample"; returns false for a no-data sample.
bool sample_path(uint col, uint row, uint pixel, uint sample_index, OrthoGrid grid, Prism prism,
                 bool periodic, out float L[MAX_BANDS]) {
    uint n = N_BANDS;
    float beta[MAX_BANDS];
    for (uint b = 0u; b < MAX_BANDS; ++b) {
        beta[b] = 1.0;
        L[b] = 0.0;
    }
    Rng rng = rng_new(g_pass.seed_key, launch.stream, pixel, sample_index);
    float ju = rng_next_f32(rng);
    float jv = rng_next_f32(rng);
    vec3 p = cell_point(grid, col, row, ju, jv);
    vec3 o;
    if (!ortho_start(p, launch.to_sensor, prism, periodic, o)) {
        return false;
    }
    vec3 d = -launch.to_sensor;
    vec3 to_sun = g_pass.to_sun;
    for (uint depth = 0u; depth < g_pass.max_depth; ++depth) {
        vec3 seg_origin;
        uint status = trace_prism(o, d, prism, periodic, seg_origin);
        if (status != TRACE_HIT) {
            if (depth == 0u) {
                return false;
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
        if (depth + 1u == g_pass.max_depth) {
            break;
        }
        uint lobe = choose_lobe(rho, tau, n, rng_next_f32(rng), beta);
        if (lobe == LOBE_NONE) {
            break;
        }
        vec3 n_out = lobe == LOBE_REFLECT ? n_f : -n_f;
        float u1 = rng_next_f32(rng);
        float u2 = rng_next_f32(rng);
        d = sample_cosine(n_out, u1, u2);
        o = offset_origin(x, n_out);
        if (depth + 1u >= g_pass.min_depth && !roulette(beta, n, rng_next_f32(rng))) {
            break;
        }
    }
    return true;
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
    OrthoGrid grid =
        OrthoGrid(launch.grid_x, launch.grid_y, launch.width, launch.height, launch.z_ref);
    float s1[MAX_BANDS];
    float s2[MAX_BANDS];
    for (uint b = 0u; b < MAX_BANDS; ++b) {
        s1[b] = 0.0;
        s2[b] = 0.0;
    }
    bool any_nodata = false;
    for (uint k = 0u; k < launch.samples; ++k) {
        float L[MAX_BANDS];
        if (!sample_path(col, row, pixel, launch.sample0 + k, grid, prism, periodic, L)) {
            any_nodata = true;
            continue;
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
    if (any_nodata) {
        nodata[pixel] = 1u;
    }
    atomicAdd(ray_counters[pixel % RAY_COUNTER_SLOTS], g_rays);
}
