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
    uint surround_black;             // 124
};

// Mirrors sylva_optics::gpu::GpuLaunch (48 bytes, the push constants). Launch depth z is view
// `view + z` (stream `stream + z`, direction `directions[view + z]`, sums block z).
struct GpuLaunch {
    vec2 grid_x;     // 0
    vec2 grid_y;     // 8
    float z_ref;     // 16
    uint width;      // 20
    uint height;     // 24
    uint stream;     // 28
    uint row0;       // 32
    uint sample0;    // 36
    uint samples;    // 40
    uint view;       // 44
};

// Mirrors sylva_optics::gpu::CAMERA_* (GpuCamera.kind).
#define CAMERA_ORTHO 0u
#define CAMERA_PINHOLE 1u
#define CAMERA_FISHEYE 2u
#define CAMERA_BRF 3u

// Mirrors sylva_optics::gpu::GpuCamera (80 bytes).
struct GpuCamera {
    vec3 position;    // 0
    uint kind;        // 12
    vec3 forward;     // 16
    float tan_half_x; // 28
    vec3 right;       // 32
    float tan_half_y; // 44
    vec3 up;          // 48
    float half_fov;   // 60
    uint looking_up;  // 64
    uint dir0;        // 68
    uint n_dirs;      // 72
    uint _pad;        // 76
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
#define BINDING_COUNTS 5
#define BINDING_RAYS 6
#define BINDING_CAMERAS 7
#define BINDING_DIRECTIONS 8

// A per-pixel count of a fisheye pixel outside the image circle (never traced, no-data).
#define COUNT_OUTSIDE 0xffffffffu

// Slots of the ray counter buffer (spread to avoid one contended atomic).
#define RAY_COUNTER_SLOTS 1024u

#endif
