#version 460
// The closest-hit shader: the hit's distance, world geometric normal and material. The instance's
// custom index is the offset of its mesh's first triangle in the triangle table.
#extension GL_EXT_ray_tracing : require
#extension GL_EXT_scalar_block_layout : require
#extension GL_GOOGLE_include_directive : require

#include "include/layout.glsl"

layout(set = 0, binding = BINDING_TRIANGLES, scalar) readonly buffer TriangleBuffer {
    GpuTriangle triangles[];
};

layout(location = 0) rayPayloadInEXT HitPayload hit;

void main() {
    GpuTriangle tri = triangles[uint(gl_InstanceCustomIndexEXT) + uint(gl_PrimitiveID)];
    // Normals transform by the inverse transpose: n_world = n_obj * mat3(world-to-object)
    // (VULKAN_NOTES.md; mat3(gl_WorldToObject3x4EXT) would be wrong for rotated instances).
    hit.normal = normalize(tri.normal * mat3(gl_WorldToObjectEXT));
    hit.t = gl_HitTEXT;
    hit.material = tri.material;
    hit.hit = 1u;
}
