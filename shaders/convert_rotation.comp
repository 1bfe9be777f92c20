#version 450
// Batched rotation conversion: out[i] = in0[i] read in format pc.params.from, written in format
// pc.params.to (interface.h's kRot* formats, float[] addressing; kRotGimbalFlag writes one uint
// per element). Every input goes through a quaternion; quat_convert.glsl has the formulas and
// bounds. Options: degrees in/out, conjugate, inverse (kConv* bits).
#extension GL_GOOGLE_include_directive : require
#define KERNEL_PARAMS ConvertParams
#include "kernel_common.glsl"
#include "quat_convert.glsl"

layout(std430, binding = kBindingIn0) readonly buffer In { float src[]; };
layout(std430, binding = kBindingOut) writeonly buffer Out { float dst[]; };
layout(std430, binding = kBindingOut) writeonly buffer OutFlags { uint dst_flags[]; };

uint floats_of(uint format) {
  return format == kRotMatrix ? 9u : ((format == kRotRotVec || format == kRotEuler) ? 3u : 4u);
}

void main() {
  uint end = pc.head.end;
  uint from = pc.params.from, to = pc.params.to, options = pc.params.options, packed = pc.params.axes;
  uint i = element_index();
  if (i >= end) return;
  uvec3 axes = uvec3(packed & 15u, (packed >> 4) & 15u, (packed >> 8) & 15u);
  bool intrinsic = (packed & 4096u) != 0u;
  const float deg = 0.017453292519943295;
  float in_scale = (options & kConvDegreesIn) != 0u ? deg : 1.0;
  float out_scale = (options & kConvDegreesOut) != 0u ? 57.29577951308232 : 1.0;

  uint fi = floats_of(from) * i;
  vec4 q;
  if (from == kRotQuatXyzw) {
    q = vec4(src[fi], src[fi + 1u], src[fi + 2u], src[fi + 3u]);
  } else if (from == kRotQuatWxyz) {
    q = vec4(src[fi + 1u], src[fi + 2u], src[fi + 3u], src[fi]);
  } else if (from == kRotMatrix) {
    float m[9];
    for (uint k = 0u; k < 9u; ++k) m[k] = src[fi + k];
    q = qc_quat_from_matrix(m);
  } else if (from == kRotRotVec) {
    q = qc_quat_from_rotvec(vec3(src[fi], src[fi + 1u], src[fi + 2u]));
  } else if (from == kRotAxisAngle) {
    q = quat_normalize(quat_from_axis_angle(vec3(src[fi], src[fi + 1u], src[fi + 2u]), src[fi + 3u] * in_scale));
  } else {
    q = qc_quat_from_euler(axes, intrinsic, vec3(src[fi], src[fi + 1u], src[fi + 2u]) * in_scale);
  }

  if (to == kRotGimbalFlag) {
    bool locked;
    qc_euler_from_quat(axes, intrinsic, q, locked);
    dst_flags[i] = locked ? 1u : 0u;
    return;
  }
  uint fo = floats_of(to) * i;
  if (to == kRotQuatXyzw || to == kRotQuatWxyz) {
    if ((options & kConvInverse) != 0u) q = quat_inverse(q);
    else if ((options & kConvConjugate) != 0u) q = quat_conjugate(q);
    else q = quat_normalize(q);
    if (to == kRotQuatXyzw) {
      dst[fo] = q.x; dst[fo + 1u] = q.y; dst[fo + 2u] = q.z; dst[fo + 3u] = q.w;
    } else {
      dst[fo] = q.w; dst[fo + 1u] = q.x; dst[fo + 2u] = q.y; dst[fo + 3u] = q.z;
    }
  } else if (to == kRotMatrix) {
    float m[9];
    qc_matrix_from_quat(q, m);
    for (uint k = 0u; k < 9u; ++k) dst[fo + k] = m[k];
  } else if (to == kRotRotVec) {
    vec3 r = qc_rotvec_from_quat(q);
    dst[fo] = r.x; dst[fo + 1u] = r.y; dst[fo + 2u] = r.z;
  } else if (to == kRotAxisAngle) {
    vec4 aa = qc_axis_angle_from_quat(q);
    dst[fo] = aa.x; dst[fo + 1u] = aa.y; dst[fo + 2u] = aa.z; dst[fo + 3u] = aa.w * out_scale;
  } else {
    bool locked;
    vec3 e = qc_euler_from_quat(axes, intrinsic, q, locked) * out_scale;
    dst[fo] = e.x; dst[fo + 1u] = e.y; dst[fo + 2u] = e.z;
  }
}
