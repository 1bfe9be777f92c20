#version 450
// The consumer's own kernel on vkrot's GLSL library: out_points[i] = q[i] p[i] q[i]^-1 and
// out_quats[i] = slerp(q[i], q[i + 1 wrapped], 0.3) on the shortest path.
#extension GL_GOOGLE_include_directive : require
#include "vkrot/quat.glsl"

layout(local_size_x = 64) in;
layout(push_constant) uniform Push { uint count; } pc;
layout(std430, binding = 0) readonly buffer Quats { vec4 q[]; };
layout(std430, binding = 1) readonly buffer Points { vec4 p[]; };
layout(std430, binding = 2) writeonly buffer OutPoints { vec4 out_points[]; };
layout(std430, binding = 3) writeonly buffer OutQuats { vec4 out_quats[]; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.count) return;
  out_points[i] = vec4(quat_rotate(q[i], p[i].xyz), 0.0);
  out_quats[i] = quat_slerp(q[i], q[(i + 1u) % pc.count], 0.3, true);
}
