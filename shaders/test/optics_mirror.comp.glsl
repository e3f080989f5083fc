#version 460
// Evaluates the GLSL mirror of sylva_optics (include/optics.glsl) over test cases so that
// crates/sylva-vk/tests/mirror.rs can compare every function with its Rust original.
// Each case is 32 words in and 128 words out (f32 values as their bits); the layout is documented
// on sylva_vk::mirror::evaluate_optics_mirror and must match it.
#extension GL_EXT_scalar_block_layout : require
#extension GL_GOOGLE_include_directive : require

#include "../include/optics.glsl"

layout(local_size_x = 64) in;
layout(set = 0, binding = 0, scalar) readonly buffer Cases { uint cases[]; };
layout(set = 0, binding = 1, scalar) writeonly buffer Results { uint results[]; };
layout(push_constant, scalar) uniform Count { uint n_cases; };

uint o_base;
void put_u(uint i, uint v) { results[o_base + i] = v; }
void put_f(uint i, float v) { results[o_base + i] = floatBitsToUint(v); }
void put_v(uint i, vec3 v) { put_f(i, v.x); put_f(i + 1u, v.y); put_f(i + 2u, v.z); }

void main() {
    uint id = gl_GlobalInvocationID.x;
    if (id >= n_cases) return;
    uint ib = id * 32u;
    o_base = id * 128u;
    for (uint i = 0u; i < 128u; ++i) results[o_base + i] = 0u;
    uint key = cases[ib + 0u];
    uint stream = cases[ib + 1u];
    uint pixel = cases[ib + 2u];
    uint sample_index = cases[ib + 3u];
    float u1 = uintBitsToFloat(cases[ib + 4u]);
    float u2 = uintBitsToFloat(cases[ib + 5u]);
    float u3 = uintBitsToFloat(cases[ib + 6u]);
    float u4 = uintBitsToFloat(cases[ib + 7u]);
    vec3 n = vec3(uintBitsToFloat(cases[ib + 8u]), uintBitsToFloat(cases[ib + 9u]),
                  uintBitsToFloat(cases[ib + 10u]));
    vec3 p = vec3(uintBitsToFloat(cases[ib + 11u]), uintBitsToFloat(cases[ib + 12u]),
                  uintBitsToFloat(cases[ib + 13u]));

    Rng rng = rng_new(key, stream, pixel, sample_index);
    for (uint i = 0u; i < 4u; ++i) put_u(i, rng_next_u32(rng));
    put_f(4u, rng_next_f32(rng));
    put_f(5u, rng_next_f32(rng));
    put_v(6u, sample_cosine(n, u1, u2));
    vec3 t;
    vec3 b;
    basis(n, t, b);
    put_v(9u, t);
    put_v(12u, b);
    put_v(15u, offset_origin(p, n));
    put_v(18u, facing_normal(n, normalize(p)));

    float rho[MAX_BANDS];
    float tau[MAX_BANDS];
    float beta[MAX_BANDS];
    for (uint k = 0u; k < MAX_BANDS; ++k) { rho[k] = 0.0; tau[k] = 0.0; beta[k] = 1.0; }
    rho[0] = u3 * 0.5; rho[1] = u4 * 0.5;
    tau[0] = u4 * 0.4; tau[1] = u3 * 0.3;
    put_u(21u, choose_lobe(rho, tau, 2u, u1, beta));
    put_f(22u, beta[0]);
    put_f(23u, beta[1]);
    put_f(24u, reflect_probability(rho, tau, 2u));
    beta[0] = u3; beta[1] = u4;
    put_u(25u, roulette(beta, 2u, u2) ? 1u : 0u);
    put_f(26u, beta[0]);
    put_f(27u, beta[1]);
    float f[MAX_BANDS];
    float ac = sun_bsdf(rho, tau, 2u, n.z, f);
    put_f(28u, f[0]);
    put_f(29u, f[1]);
    put_f(30u, ac);

    Prism prism = Prism(vec2(-5.0, 15.0), vec2(2.0, 12.0), vec2(-1.0, 10.0));
    vec3 w = prism_wrap_point(prism, p);
    put_v(31u, w);
    Exit e = prism_exit(prism, w, n);
    put_u(34u, e.kind);
    put_f(35u, e.t);
    put_u(36u, e.axis);
    if (e.kind == EXIT_SIDE) {
        put_v(37u, prism_wrap_through(prism, w + n * e.t, n, e.axis));
    }
    OrthoGrid grid = OrthoGrid(vec2(-5.0, 15.0), vec2(2.0, 12.0), 20u, 10u, 0.0);
    vec3 c = cell_point(grid, pixel % 20u, (pixel / 20u) % 10u, u1, u2);
    vec3 to_sensor = sample_cosine(vec3(0.0, 0.0, 1.0), u3, u4);
    vec3 s;
    put_u(43u, ortho_start(c, to_sensor, prism, true, s) ? 1u : 0u);
    put_v(40u, s);
    vec3 s2 = vec3(0.0);
    bool ok = ortho_start(c, to_sensor, prism, false, s2);
    put_u(47u, ok ? 1u : 0u);
    if (ok) put_v(44u, s2);
    put_v(48u, c);
    put_v(51u, dir(u1 * 1.5, u2 * 6.0));
    put_u(54u, seed_key(key, stream));

    // Cameras (sensor.rs): a pinhole of 40 x 20 pixels and a fisheye of 24 x 24 from the case.
    Pinhole cam;
    cam.position = vec3(uintBitsToFloat(cases[ib + 16u]), uintBitsToFloat(cases[ib + 17u]),
                        uintBitsToFloat(cases[ib + 18u]));
    cam.forward = vec3(uintBitsToFloat(cases[ib + 19u]), uintBitsToFloat(cases[ib + 20u]),
                       uintBitsToFloat(cases[ib + 21u]));
    cam.right = vec3(uintBitsToFloat(cases[ib + 22u]), uintBitsToFloat(cases[ib + 23u]),
                     uintBitsToFloat(cases[ib + 24u]));
    cam.up = vec3(uintBitsToFloat(cases[ib + 25u]), uintBitsToFloat(cases[ib + 26u]),
                  uintBitsToFloat(cases[ib + 27u]));
    cam.tan_half_x = uintBitsToFloat(cases[ib + 28u]);
    cam.tan_half_y = uintBitsToFloat(cases[ib + 29u]);
    cam.width = 40u;
    cam.height = 20u;
    vec3 dp = pinhole_ray_dir(cam, pixel % 40u, (pixel / 40u) % 20u, u1, u2);
    put_v(56u, dp);
    Fisheye fish = Fisheye(cam.position, (cases[ib + 31u] & 1u) != 0u,
                           uintBitsToFloat(cases[ib + 30u]), 24u);
    vec3 df;
    bool fok = fisheye_ray_dir(fish, pixel % 24u, (pixel / 7u) % 24u, u1, u2, df);
    put_v(59u, df);
    put_u(62u, fok ? 1u : 0u);
    float angle;
    bool aok = fisheye_pixel_axis_angle(fish, pixel % 24u, (pixel / 7u) % 24u, angle);
    put_f(63u, aok ? angle : 0.0);
    put_u(64u, aok ? 1u : 0u);
    vec3 cs;
    bool cok = camera_start(cam.position, dp, prism, true, cs);
    put_v(65u, cok ? cs : vec3(0.0));
    put_u(68u, cok ? 1u : 0u);
    cok = camera_start(cam.position, dp, prism, false, cs);
    put_v(69u, cok ? cs : vec3(0.0));
    put_u(72u, cok ? 1u : 0u);
    if (fok) {
        cok = camera_start(cam.position, df, prism, true, cs);
        put_v(73u, cok ? cs : vec3(0.0));
        put_u(76u, cok ? 1u : 0u);
        cok = camera_start(cam.position, df, prism, false, cs);
        put_v(77u, cok ? cs : vec3(0.0));
        put_u(80u, cok ? 1u : 0u);
    }
    float back;
    put_u(81u, refine_back(cam.position, 100.0 * u1, p, back) ? 1u : 0u);
    put_f(82u, back);
}
