#version 450
// Mean rotation, device part: one partial of M = sum w q q^T / |q|^2 per block of
// pc.params.blockSize quaternions (interface.h: kReduceMeanPartialFloats). Binding in0: q (xyzw);
// in1: weights (read when kFlagReduceWeighted); out: the partials.
// Each term is formed in float (relative error <= 11 eps: |q|^2 a sum of four squares, 4 eps;
// w / |q|^2, Vulkan's division within 2.5 ULP <= 5 eps; then two products) and the block's terms
// are added with Kahan compensation (`precise`: no reassociation, no contraction), so each
// partial entry is within (2 eps + O(B eps^2)) sum |term| of the float terms' exact sum. The host
// adds the partials in double: an entry of M is off by <= 13 eps sum w (eps = 2^-24; 9 eps on
// the CPU paths, whose division is correctly rounded).
#extension GL_GOOGLE_include_directive : require
#define KERNEL_PARAMS ReduceMeanParams
#include "kernel_common.glsl"

layout(std430, binding = kBindingIn0) readonly buffer Q { vec4 qs[]; };
layout(std430, binding = kBindingIn1) readonly buffer W { float ws[]; };
layout(std430, binding = kBindingOut) writeonly buffer Out { float dst[]; };

// Kahan step: s += t with compensation c.
void kahan_add(inout precise vec4 s, inout precise vec4 c, vec4 t) {
  precise vec4 y = t - c;
  precise vec4 u = s + y;
  c = (u - s) - y;
  s = u;
}

void main() {
  uint end = pc.head.end;
  bool weighted = (pc.head.flags & kFlagReduceWeighted) != 0u;
  uint blockSize = pc.params.blockSize;
  uint i = element_index();
  if (i >= end) return;
  precise vec4 s0 = vec4(0.0), s1 = vec4(0.0), s2 = vec4(0.0);
  precise vec4 c0 = vec4(0.0), c1 = vec4(0.0), c2 = vec4(0.0);
  uint first = i * blockSize;
  for (uint k = 0u; k < blockSize; ++k) {
    vec4 q = qs[first + k];
    float w = weighted ? ws[first + k] : 1.0;
    precise float n2 = dot(q, q);
    precise float f = w / n2;
    // Left out (and counted): a zero or non-finite q, a negative or non-finite weight.
    bool good = n2 > 0.0 && n2 <= 3.402823466e38 && w >= 0.0 && w <= 3.402823466e38 &&
                abs(f) <= 3.402823466e38;
    if (!good) {
      kahan_add(s2, c2, vec4(0.0, 0.0, 0.0, 1.0));
      continue;
    }
    precise vec4 fx = (f * q.x) * q;
    precise vec4 fy = (f * q.y) * vec4(q.y, q.z, q.w, 0.0);
    precise float fz = f * q.z;
    kahan_add(s0, c0, fx);
    kahan_add(s1, c1, vec4(fy.xyz, fz * q.z));
    kahan_add(s2, c2, vec4(fz * q.w, (f * q.w) * q.w, w, 0.0));
  }
  uint o = i * kReduceMeanPartialFloats;
  dst[o + 0u] = s0.x; dst[o + 1u] = s0.y; dst[o + 2u] = s0.z; dst[o + 3u] = s0.w;
  dst[o + 4u] = s1.x; dst[o + 5u] = s1.y; dst[o + 6u] = s1.z; dst[o + 7u] = s1.w;
  dst[o + 8u] = s2.x; dst[o + 9u] = s2.y; dst[o + 10u] = s2.z; dst[o + 11u] = s2.w;
}
