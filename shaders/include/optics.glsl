// The GLSL mirror of sylva_optics: the same functions, names, argument order, units and f32
// operation order as the Rust crate, so both renderers compute the same function. Each function
// is headed by the Rust item it mirrors; a change to one side lands with its mirror.
// crates/sylva-vk/tests/mirror.rs evaluates this file on the device and compares with Rust.
#ifndef SYLVA_OPTICS_GLSL
#define SYLVA_OPTICS_GLSL

#include "layout.glsl"

// Mirrors std::f32::consts::FRAC_1_PI.
#define INV_PI 0.31830987
// Mirrors std::f32::consts::TAU.
#define TAU 6.2831855
// Mirrors f32::INFINITY.
#define F32_INFINITY uintBitsToFloat(0x7f800000u)

// ---------------------------------------------------------------------------------------------
// rng

// Mirrors sylva_optics::rng::pcg_hash.
uint pcg_hash(uint v) {
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

// Mirrors sylva_optics::rng::seed_key (the 64-bit seed as low and high words).
uint seed_key(uint seed_lo, uint seed_hi) {
    return pcg_hash(seed_lo ^ pcg_hash(seed_hi));
}

// Mirrors sylva_optics::rng::Rng.
struct Rng {
    uint state;
};

// Mirrors sylva_optics::rng::Rng::new.
Rng rng_new(uint key, uint stream, uint pixel, uint sample_index) {
    uint h = pcg_hash(key);
    h = pcg_hash(h ^ stream);
    h = pcg_hash(h ^ pixel);
    h = pcg_hash(h ^ sample_index);
    return Rng(h);
}

// Mirrors sylva_optics::rng::Rng::next_u32.
uint rng_next_u32(inout Rng rng) {
    rng.state = rng.state * 747796405u + 2891336453u;
    uint s = rng.state;
    uint word = ((s >> ((s >> 28u) + 4u)) ^ s) * 277803737u;
    return (word >> 22u) ^ word;
}

// Mirrors sylva_optics::rng::Rng::next_f32.
float rng_next_f32(inout Rng rng) {
    return float(rng_next_u32(rng) >> 8u) * (1.0 / 16777216.0);
}

// ---------------------------------------------------------------------------------------------
// frame

// Mirrors sylva_optics::frame::dir.
vec3 dir(float theta, float phi) {
    float st = sin(theta);
    float ct = cos(theta);
    float sp = sin(phi);
    float cp = cos(phi);
    return vec3(st * sp, st * cp, ct);
}

// Mirrors sylva_optics::frame::basis (t in .t, b in .b; t × b = n).
void basis(vec3 n, out vec3 t, out vec3 b) {
    // 1.0f32.copysign(n.z): the sign bit decides, so -0.0 gives -1 as in Rust.
    float sign_ = (floatBitsToUint(n.z) & 0x80000000u) != 0u ? -1.0 : 1.0;
    float a = -1.0 / (sign_ + n.z);
    float bb = n.x * n.y * a;
    t = vec3(1.0 + sign_ * n.x * n.x * a, sign_ * bb, -sign_ * n.x);
    b = vec3(bb, sign_ + n.y * n.y * a, -n.y);
}

// ---------------------------------------------------------------------------------------------
// surface

// Mirrors sylva_optics::surface::Lobe (0 stands for None: the path ends).
#define LOBE_NONE 0u
#define LOBE_REFLECT 1u
#define LOBE_TRANSMIT 2u

// Mirrors sylva_optics::surface::reflect_probability.
float reflect_probability(float rho[MAX_BANDS], float tau[MAX_BANDS], uint n) {
    float sr = 0.0;
    float st = 0.0;
    for (uint b = 0u; b < MAX_BANDS; ++b) {
        if (b >= n) break;
        sr += rho[b];
        st += tau[b];
    }
    float total = sr + st;
    return total > 0.0 ? sr / total : 0.0;
}

// Mirrors sylva_optics::surface::choose_lobe.
uint choose_lobe(float rho[MAX_BANDS], float tau[MAX_BANDS], uint n, float u,
                 inout float beta[MAX_BANDS]) {
    float sr = 0.0;
    float st = 0.0;
    for (uint b = 0u; b < MAX_BANDS; ++b) {
        if (b >= n) break;
        sr += rho[b];
        st += tau[b];
    }
    float total = sr + st;
    if (total <= 0.0) {
        return LOBE_NONE;
    }
    float p = sr / total;
    if (u < p) {
        for (uint b = 0u; b < MAX_BANDS; ++b) {
            if (b >= n) break;
            beta[b] *= rho[b] / p;
        }
        return LOBE_REFLECT;
    }
    float q = 1.0 - p;
    for (uint b = 0u; b < MAX_BANDS; ++b) {
        if (b >= n) break;
        beta[b] *= tau[b] / q;
    }
    return LOBE_TRANSMIT;
}

// Mirrors sylva_optics::surface::sun_bsdf (returns |c|, the factors in f).
float sun_bsdf(float rho[MAX_BANDS], float tau[MAX_BANDS], uint n, float c,
               out float f[MAX_BANDS]) {
    for (uint b = 0u; b < MAX_BANDS; ++b) {
        f[b] = 0.0;
    }
    if (c > 0.0) {
        for (uint b = 0u; b < MAX_BANDS; ++b) {
            if (b >= n) break;
            f[b] = rho[b] * INV_PI;
        }
        return c;
    }
    for (uint b = 0u; b < MAX_BANDS; ++b) {
        if (b >= n) break;
        f[b] = tau[b] * INV_PI;
    }
    return -c;
}

// Mirrors sylva_optics::surface::sample_cosine.
vec3 sample_cosine(vec3 n, float u1, float u2) {
    float r = sqrt(u1);
    float phi = TAU * u2;
    float sp = sin(phi);
    float cp = cos(phi);
    float x = r * cp;
    float y = r * sp;
    float z = sqrt(max(1.0 - u1, 0.0));
    vec3 t;
    vec3 b;
    basis(n, t, b);
    return normalize(t * x + b * y + n * z);
}

// Mirrors sylva_optics::surface::OFFSET_SCALE.
#define OFFSET_SCALE 2e-6

// Mirrors sylva_optics::surface::offset_origin.
vec3 offset_origin(vec3 x, vec3 n) {
    float m = max(max(abs(x.x), abs(x.y)), abs(x.z));
    return x + n * (OFFSET_SCALE * (1.0 + m));
}

// Mirrors sylva_optics::surface::REFINE_RATIO.
#define REFINE_RATIO 2.0

// Mirrors sylva_optics::surface::refine_back (false stands for None): how far back along the ray
// a hit at x = o + d t is intersected again, when x is too coarse for offset_origin.
bool refine_back(vec3 o, float t, vec3 x, out float back) {
    float reach = max(max(abs(o.x), abs(o.y)), abs(o.z)) + t;
    back = 0.0;
    if (reach <= REFINE_RATIO * (1.0 + max(max(abs(x.x), abs(x.y)), abs(x.z)))) {
        return false;
    }
    back = OFFSET_SCALE * (1.0 + reach);
    return back < t;
}

// Mirrors sylva_optics::surface::facing_normal.
vec3 facing_normal(vec3 n_geom, vec3 d) {
    return dot(n_geom, d) > 0.0 ? -n_geom : n_geom;
}

// ---------------------------------------------------------------------------------------------
// estimator

// Mirrors sylva_optics::estimator::roulette.
bool roulette(inout float beta[MAX_BANDS], uint n, float u) {
    float q = 0.0;
    for (uint b = 0u; b < MAX_BANDS; ++b) {
        if (b >= n) break;
        q = max(q, beta[b]);
    }
    q = min(q, 1.0);
    if (q <= 0.0 || u >= q) {
        return false;
    }
    float inv = 1.0 / q;
    for (uint b = 0u; b < MAX_BANDS; ++b) {
        if (b >= n) break;
        beta[b] *= inv;
    }
    return true;
}

// Mirrors sylva_optics::estimator::next_segment: the step from a path vertex to the next
// segment of a backward path. Draws lobe, u1, u2, roulette in that
// order; false when the path ends (then o and d are left as they were).
bool next_segment(float rho[MAX_BANDS], float tau[MAX_BANDS], uint n, vec3 x, vec3 n_f,
                  uint depth, uint min_depth, uint max_depth, inout Rng rng,
                  inout float beta[MAX_BANDS], inout vec3 o, inout vec3 d) {
    if (depth + 1u == max_depth) {
        return false;
    }
    uint lobe = choose_lobe(rho, tau, n, rng_next_f32(rng), beta);
    if (lobe == LOBE_NONE) {
        return false;
    }
    vec3 n_out = lobe == LOBE_REFLECT ? n_f : -n_f;
    float u1 = rng_next_f32(rng);
    float u2 = rng_next_f32(rng);
    d = sample_cosine(n_out, u1, u2);
    o = offset_origin(x, n_out);
    if (depth + 1u >= min_depth && !roulette(beta, n, rng_next_f32(rng))) {
        return false;
    }
    return true;
}

// ---------------------------------------------------------------------------------------------
// boundary

// Mirrors sylva_optics::boundary::MAX_WRAPS.
#define MAX_WRAPS 4096u

// Mirrors sylva_optics::boundary::Prism.
struct Prism {
    vec2 x;
    vec2 y;
    vec2 z;
};

// Mirrors sylva_optics::boundary::Exit (kind: EXIT_TOP, EXIT_BOTTOM or EXIT_SIDE).
#define EXIT_TOP 0u
#define EXIT_BOTTOM 1u
#define EXIT_SIDE 2u
struct Exit {
    uint kind;
    float t;
    uint axis;
};

// Mirrors sylva_optics::boundary::face_distance.
float face_distance(float o, float d, vec2 faces) {
    if (d > 0.0) {
        return max((faces.y - o) / d, 0.0);
    } else if (d < 0.0) {
        return max((faces.x - o) / d, 0.0);
    }
    return F32_INFINITY;
}

// Mirrors sylva_optics::boundary::Prism::exit.
Exit prism_exit(Prism prism, vec3 o, vec3 d) {
    float tx = face_distance(o.x, d.x, prism.x);
    float ty = face_distance(o.y, d.y, prism.y);
    float tz = face_distance(o.z, d.z, prism.z);
    if (tz <= tx && tz <= ty) {
        return Exit(d.z > 0.0 ? EXIT_TOP : EXIT_BOTTOM, tz, 2u);
    } else if (tx <= ty) {
        return Exit(EXIT_SIDE, tx, 0u);
    }
    return Exit(EXIT_SIDE, ty, 1u);
}

// Mirrors sylva_optics::boundary::Prism::wrap_through.
vec3 prism_wrap_through(Prism prism, vec3 p, vec3 d, uint axis) {
    if (axis == 0u) {
        p.x = d.x > 0.0 ? prism.x.x : prism.x.y;
        p.y = clamp(p.y, prism.y.x, prism.y.y);
    } else {
        p.y = d.y > 0.0 ? prism.y.x : prism.y.y;
        p.x = clamp(p.x, prism.x.x, prism.x.y);
    }
    return p;
}

// Mirrors sylva_optics::boundary::wrap_coord. Rust's rem_euclid is an exact fmod; here the
// floor form, which is exact for points already inside one period and within rounding outside.
float wrap_coord(float v, float lo, float hi) {
    float w = hi - lo;
    float k = v - lo;
    float rem = k - w * floor(k / w);
    if (rem < 0.0) rem = 0.0;
    float r = lo + rem;
    return r >= hi ? lo : r;
}

// Mirrors sylva_optics::boundary::Prism::wrap_point.
vec3 prism_wrap_point(Prism prism, vec3 p) {
    return vec3(wrap_coord(p.x, prism.x.x, prism.x.y), wrap_coord(p.y, prism.y.x, prism.y.y), p.z);
}

// Mirrors sylva_optics::boundary::Prism::contains_xy.
bool prism_contains_xy(Prism prism, vec3 p) {
    return p.x >= prism.x.x && p.x <= prism.x.y && p.y >= prism.y.x && p.y <= prism.y.y;
}

// The faces of the prism's axis 0 (x), 1 (y) or 2 (z).
vec2 prism_faces(Prism prism, uint axis) {
    return axis == 0u ? prism.x : (axis == 1u ? prism.y : prism.z);
}

// Mirrors sylva_optics::boundary::Prism::slab_entry (false stands for None).
bool prism_slab_entry(Prism prism, vec3 o, vec3 d, uint axes, float t_max, out vec3 entry) {
    entry = o;
    float t_enter = 0.0;
    float t_leave = F32_INFINITY;
    for (uint axis = 0u; axis < axes; ++axis) {
        vec2 faces = prism_faces(prism, axis);
        float ov = o[axis];
        float dv = d[axis];
        if (dv == 0.0) {
            if (ov < faces.x || ov > faces.y) {
                return false;
            }
            continue;
        }
        float a = (faces.x - ov) / dv;
        float b = (faces.y - ov) / dv;
        t_enter = max(t_enter, min(a, b));
        t_leave = min(t_leave, max(a, b));
    }
    if (t_enter > t_leave || t_enter > t_max) {
        return false;
    }
    vec3 q = o + d * t_enter;
    for (uint axis = 0u; axis < axes; ++axis) {
        vec2 faces = prism_faces(prism, axis);
        q[axis] = clamp(q[axis], faces.x, faces.y);
    }
    entry = q;
    return true;
}

// ---------------------------------------------------------------------------------------------
// sensor

// Mirrors sylva_optics::sensor::OrthoGrid.
struct OrthoGrid {
    vec2 x;
    vec2 y;
    uint width;
    uint height;
    float z_ref;
};

// Mirrors sylva_optics::sensor::OrthoGrid::cell_point.
vec3 cell_point(OrthoGrid grid, uint col, uint row, float u, float v) {
    float cw = (grid.x.y - grid.x.x) / float(grid.width);
    float ch = (grid.y.y - grid.y.x) / float(grid.height);
    float x = grid.x.x + (float(col) + u) * cw;
    float y = grid.y.y - (float(row) + v) * ch;
    return vec3(x, y, grid.z_ref);
}

// Mirrors sylva_optics::sensor::ortho_start (false stands for None).
bool ortho_start(vec3 p, vec3 to_sensor, Prism prism, bool periodic, out vec3 start_out) {
    float t = (prism.z.y - p.z) / to_sensor.z;
    vec3 start = p + to_sensor * t;
    start_out = start;
    if (periodic) {
        start_out = prism_wrap_point(prism, start);
        return true;
    }
    if (prism_contains_xy(prism, start)) {
        return true;
    }
    vec3 q;
    if (!prism_slab_entry(prism, start, -to_sensor, 2u, t, q)) {
        return false;
    }
    start_out = q;
    return true;
}

// Mirrors sylva_optics::sensor::Pinhole (its fields; Pinhole::new runs on the host).
struct Pinhole {
    vec3 position;
    vec3 forward;
    vec3 right;
    vec3 up;
    float tan_half_x;
    float tan_half_y;
    uint width;
    uint height;
};

// Mirrors sylva_optics::sensor::Pinhole::ray_dir.
vec3 pinhole_ray_dir(Pinhole cam, uint col, uint row, float u, float v) {
    float sx = (2.0 * (float(col) + u) / float(cam.width) - 1.0) * cam.tan_half_x;
    float sy = (1.0 - 2.0 * (float(row) + v) / float(cam.height)) * cam.tan_half_y;
    return normalize(cam.forward + cam.right * sx + cam.up * sy);
}

// Mirrors sylva_optics::sensor::Fisheye.
struct Fisheye {
    vec3 position;
    bool looking_up;
    float half_fov;
    uint size;
};

// Mirrors sylva_optics::sensor::Fisheye::offset.
vec2 fisheye_offset(Fisheye f, uint col, uint row, float u, float v) {
    float n = float(f.size);
    float ex = 2.0 * (float(col) + u) / n - 1.0;
    float ey = 1.0 - 2.0 * (float(row) + v) / n;
    return vec2(ex, ey);
}

// Mirrors sylva_optics::sensor::Fisheye::ray_dir (false stands for None).
bool fisheye_ray_dir(Fisheye f, uint col, uint row, float u, float v, out vec3 d) {
    vec2 e = fisheye_offset(f, col, row, u, v);
    float r = sqrt(e.x * e.x + e.y * e.y);
    d = vec3(0.0);
    if (r > 1.0) {
        return false;
    }
    float theta = r * f.half_fov;
    float st = sin(theta);
    float ct = cos(theta);
    if (r == 0.0) {
        d = vec3(0.0, 0.0, f.looking_up ? 1.0 : -1.0);
        return true;
    }
    float hx = (f.looking_up ? -e.x : e.x) / r;
    float hy = e.y / r;
    float z = f.looking_up ? ct : -ct;
    d = vec3(st * hx, st * hy, z);
    return true;
}

// Mirrors sylva_optics::sensor::Fisheye::pixel_axis_angle (false stands for None).
bool fisheye_pixel_axis_angle(Fisheye f, uint col, uint row, out float angle) {
    vec2 e = fisheye_offset(f, col, row, 0.5, 0.5);
    float r = sqrt(e.x * e.x + e.y * e.y);
    angle = r * f.half_fov;
    return r <= 1.0;
}

// Mirrors sylva_optics::sensor::camera_start (false stands for None).
bool camera_start(vec3 position, vec3 d, Prism prism, bool periodic, out vec3 start) {
    vec3 o = position;
    start = o;
    if (o.z > prism.z.y) {
        if (d.z >= 0.0) {
            return false;
        }
        float t = (prism.z.y - o.z) / d.z;
        o += d * t;
        o.z = prism.z.y;
    }
    if (periodic) {
        start = prism_wrap_point(prism, o);
        return o.z >= prism.z.x;
    }
    if (prism_contains_xy(prism, o) && o.z >= prism.z.x) {
        start = o;
        return true;
    }
    // Slab entry into the box under the open boundary.
    vec3 q;
    if (!prism_slab_entry(prism, o, d, 3u, F32_INFINITY, q)) {
        return false;
    }
    start = q;
    return true;
}

#endif
