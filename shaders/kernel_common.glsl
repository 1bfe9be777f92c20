// Shared by vkrot's kernels (not part of the copyable quat.glsl): the interface, the
// specialization constants, and point access for both layouts.
#ifndef VKROT_KERNEL_COMMON_GLSL
#define VKROT_KERNEL_COMMON_GLSL

#include "interface.h"
#include "quat.glsl"

layout(local_size_x_id = kSpecWorkgroupSize) in;
// Floats per point: 3 for packed xyz (PLY/XYZ files, glm::vec3 arrays; std430 would give vec3[]
// a 16-byte stride, so points are addressed as float[]), 4 for xyzw (w copied through).
layout(constant_id = kSpecPointStride) const uint POINT_STRIDE = 4;

// The element this invocation handles. pc.count is read before any divergence so it stays a
// uniform scalar load.
uint element_index() { return gl_GlobalInvocationID.x; }

#endif  // VKROT_KERNEL_COMMON_GLSL
