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

// `pc`: this call's header (pc.head) and, where the kernel defines KERNEL_PARAMS (one of
// interface.h's parameter structs), its parameters (pc.params). Single calls push them; the
// multi-call variants read them from the call table, the record of this workgroup's call.
#ifdef KERNEL_PARAMS
#define VKROT_CALL_MEMBERS \
  CallHeader head;         \
  KERNEL_PARAMS params;
#else
#define VKROT_CALL_MEMBERS CallHeader head;
#endif

#ifdef VKROT_MULTI_CALL
struct Call {
  VKROT_CALL_MEMBERS
};
layout(std430, binding = kBindingCalls) readonly buffer Calls { Call calls[]; };
layout(std430, binding = kBindingGroupCalls) readonly buffer GroupCalls { uint group_call[]; };
#define pc calls[group_call[gl_WorkGroupID.x]]
#else
layout(push_constant, std430) uniform Push {
  VKROT_CALL_MEMBERS
} pc;
#endif

// The element this invocation handles: counted from the dispatch's first for a single call;
// for a multi-call one, from the call's first workgroup, placed at the call's first element.
// Kernels read pc.head.end before any divergence so that it stays a uniform scalar load.
uint element_index() {
#ifdef VKROT_MULTI_CALL
  return pc.head.base + (gl_GlobalInvocationID.x - pc.head.baseGroup * gl_WorkGroupSize.x);
#else
  return gl_GlobalInvocationID.x;
#endif
}

#endif  // VKROT_KERNEL_COMMON_GLSL
