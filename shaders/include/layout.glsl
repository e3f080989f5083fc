// Mirrors sylva_optics::gpu: the structs shared with Rust, in scalar block layout
// (GL_EXT_scalar_block_layout). Byte offsets are given in comments; Rust tests in
// crates/sylva-optics/src/gpu.rs pin the same offsets and sizes.
#ifndef SYLVA_LAYOUT_GLSL
#define SYLVA_LAYOUT_GLSL

// Mirrors sylva_optics::MAX_BANDS.
#define MAX_BANDS 8

// Mirrors sylva_optics::gpu::GpuPass (128 bytes).
struct GpuPass {
    float sun_irradiance[MAX_BANDS]; // 0
    float sky_radiance[MAX_BANDS];   // 32
    vec3 to_sun;                     // 64
    uint n_bands;                    // 76
    vec2 prism_x;                    // 80
    vec2 prism_y;                    // 88
    vec2 prism_z;                    // 96
    uint periodic;                   // 104
    uint seed_key;                   // 108
    uint min_depth;                  // 112
    uint max_depth;                  // 116
    uint n_materials;                // 120
    uint _pad;                       // 124
};

// Mirrors sylva_optics::gpu::GpuLaunch (64 bytes, the push constants).
struct GpuLaunch {
    vec2 grid_x;     // 0
    vec2 grid_y;     // 8
    vec3 to_sensor;  // 16
    float z_ref;     // 28
    uint width;      // 32
    uint height;     // 36
    uint stream;     // 40
    uint row0;       // 44
    uint sample0;    // 48
    uint samples;    // 52
    uvec2 _pad;      // 56
};

// Mirrors sylva_optics::gpu::GpuMaterial (144 bytes).
struct GpuMaterial {
    float reflectance[MAX_BANDS];     // 0
    float transmittance[MAX_BANDS];   // 32
    float emission_sunlit[MAX_BANDS]; // 64
    float emission_shaded[MAX_BANDS]; // 96
    uint thin;                        // 128
    uint _pad0;                       // 132
    uint _pad1;                       // 136
    uint _pad2;                       // 140
};

// Mirrors sylva_optics::gpu::GpuTriangle (16 bytes).
struct GpuTriangle {
    vec3 normal;   // 0
    uint material; // 12
};

// The closest-hit payload (location 0): not shared with Rust.
struct HitPayload {
    vec3 normal;   // world geometric normal, unit
    float t;       // distance along the ray
    uint material; // index into the material buffer
    uint hit;      // 1 on a hit, 0 from the miss shader
};

// Descriptor bindings of set 0 (crates/sylva-vk/src/pipeline.rs creates the same layout).
#define BINDING_TLAS 0
#define BINDING_PASS 1
#define BINDING_MATERIALS 2
#define BINDING_TRIANGLES 3
#define BINDING_SUMS 4
#define BINDING_NODATA 5
#define BINDING_RAYS 6

// Slots of the ray counter buffer (spread to avoid one contended atomic).
#define RAY_COUNTER_SLOTS 1024u

#endif
