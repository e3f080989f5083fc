#version 460
// The miss shader of shadow rays: nothing blocks the segment up to its prism exit.
#extension GL_EXT_ray_tracing : require

layout(location = 1) rayPayloadInEXT uint shadow_occluded;

void main() {
    shadow_occluded = 0u;
}
