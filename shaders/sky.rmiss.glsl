#version 460
// The miss shader of path rays: no hit inside [0, tMax]; the ray generation shader decides from
// the prism exit whether the ray escaped, was lost or wraps.
#extension GL_EXT_ray_tracing : require
#extension GL_EXT_scalar_block_layout : require
#extension GL_GOOGLE_include_directive : require

#include "include/layout.glsl"

layout(location = 0) rayPayloadInEXT HitPayload hit;

void main() {
    hit.hit = 0u;
}
