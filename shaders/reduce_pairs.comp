#version 450
// Alignment, device part: one partial of the sums of align_vectors (Kabsch) and Umeyama per block
// of pc.params.blockSize pairs (interface.h: kReducePairsPartialFloats). Binding in0: points a;
// in1: points b (POINT_STRIDE floats each); in2: weights (read when kFlagReduceWeighted); out:
// the partials. a' = a - offsetA and b' = b - offsetB are rounded once (exact when within a
// factor 2 of the offset), each term is formed in float (relative to the exact term of the
// inputs: <= 4 eps for w a'_r b'_c, the two roundings of a' and b', w a' and the product; <= 6 eps
// for w |a'|^2, w |b'|^2 and w a'.b', three products and two additions more) and the block's
// terms are added with Kahan compensation (`precise`), so a partial entry is within
// (2 eps + O(B eps^2)) sum |term| of the float terms' exact sum; the host adds them in double:
// an entry is off by <= 6 eps sum |term| (cross-covariance; 8 eps for the three dot products;
// eps = 2^-24).
#extension GL_GOOGLE_include_directive : require
#define KERNEL_PARAMS ReducePairsParams
#include "kernel_common.glsl"

layout(std430, binding = kBindingIn0) readonly buffer A { float as_[]; };
layout(std430, binding = kBindingIn1) readonly buffer B { float bs[]; };
layout(std430, binding = kBindingIn2) readonly buffer W { float ws[]; };
layout(std430, binding = kBindingOut) writeonly buffer Out { float dst[]; };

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
  vec3 offA = pc.params.offsetA;
  vec3 offB = pc.params.offsetB;
  uint i = element_index();
  if (i >= end) return;
  precise vec4 s0 = vec4(0.0), s1 = vec4(0.0), s2 = vec4(0.0), s3 = vec4(0.0), s4 = vec4(0.0);
  precise vec4 c0 = vec4(0.0), c1 = vec4(0.0), c2 = vec4(0.0), c3 = vec4(0.0), c4 = vec4(0.0);
  uint first = i * blockSize;
  for (uint k = 0u; k < blockSize; ++k) {
    uint j = (first + k) * POINT_STRIDE;
    precise vec3 a = vec3(as_[j], as_[j + 1u], as_[j + 2u]) - offA;
    precise vec3 b = vec3(bs[j], bs[j + 1u], bs[j + 2u]) - offB;
    float w = weighted ? ws[first + k] : 1.0;
    precise vec3 wa = w * a;
    precise float aa = dot(wa, a);
    precise float bb = w * dot(b, b);
    bool good = w >= 0.0 && w <= 3.402823466e38 && abs(aa) <= 3.402823466e38 &&
                abs(bb) <= 3.402823466e38 && abs(wa.x * b.x + wa.y * b.y + wa.z * b.z) <= 3.402823466e38;
    if (!good) {
      kahan_add(s4, c4, vec4(0.0, 0.0, 1.0, 0.0));
      continue;
    }
    kahan_add(s0, c0, vec4(w, wa));
    kahan_add(s1, c1, vec4(w * b, aa));
    kahan_add(s2, c2, vec4(wa.x * b, wa.y * b.x));
    kahan_add(s3, c3, vec4(wa.y * b.y, wa.y * b.z, wa.z * b.x, wa.z * b.y));
    kahan_add(s4, c4, vec4(wa.z * b.z, bb, 0.0, 0.0));
  }
  uint o = i * kReducePairsPartialFloats;
  dst[o + 0u] = s0.x; dst[o + 1u] = s0.y; dst[o + 2u] = s0.z; dst[o + 3u] = s0.w;
  dst[o + 4u] = s1.x; dst[o + 5u] = s1.y; dst[o + 6u] = s1.z; dst[o + 7u] = s1.w;
  dst[o + 8u] = s2.x; dst[o + 9u] = s2.y; dst[o + 10u] = s2.z; dst[o + 11u] = s2.w;
  dst[o + 12u] = s3.x; dst[o + 13u] = s3.y; dst[o + 14u] = s3.z; dst[o + 15u] = s3.w;
  dst[o + 16u] = s4.x; dst[o + 17u] = s4.y; dst[o + 18u] = s4.z; dst[o + 19u] = s4.w;
}
