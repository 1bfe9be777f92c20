#version 450
// `vkrot selftest`: one GLSL library function (or driver builtin) per dispatch, chosen by
// pc.func (selftest_interface.h), on case i's inputs a, b, c, d. Results go out unchanged: the
// host compares them with its double reference.
#extension GL_GOOGLE_include_directive : require
#include "selftest_interface.h"

layout(local_size_x = kStWorkgroupSize) in;
layout(push_constant) uniform Push { uint func; uint count; uint keyCount; uint pad; } pc;
layout(std430, binding = kStBindingOut) writeonly buffer Out { vec4 o[]; };
layout(std430, binding = kStBindingIn) readonly buffer In { vec4 v[]; };
layout(std430, binding = kStBindingKeys) readonly buffer Keys { vec2 keys[]; };

float keyframe_time(uint i) { return keys[i].x; }
float keyframe_time_lo(uint i) { return keys[i].y; }

#include "quat.glsl"
#include "quat_convert.glsl"
#include "quat_trajectory.glsl"

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.count) return;
  vec4 a = v[4u * i], b = v[4u * i + 1u], c = v[4u * i + 2u], d = v[4u * i + 3u];
  vec4 r0 = vec4(0.0), r1 = vec4(0.0), r2 = vec4(0.0);
  uint f = pc.func;
  if (f == kStQuatNan) r0.x = quat_nan();
  else if (f == kStQuatIdentity) r0 = quat_identity();
  else if (f == kStQuatMul) r0 = quat_mul(a, b);
  else if (f == kStQuatConjugate) r0 = quat_conjugate(a);
  else if (f == kStQuatSafeScale) r0.x = quat_safe_scale(dot(a, a), a);
  else if (f == kStQuatInverse) r0 = quat_inverse(a);
  else if (f == kStQuatNormalize) r0 = quat_normalize(a);
  else if (f == kStQuatRotateUnit) r0.xyz = quat_rotate_unit(a, b.xyz);
  else if (f == kStQuatRotate) r0.xyz = quat_rotate(a, b.xyz);
  else if (f == kStRodriguesRotate) r0.xyz = rodrigues_rotate(a.xyz, b.x, b.y, b.z, c.xyz);
  else if (f == kStRodriguesRotateAxisAngle) r0.xyz = rodrigues_rotate_axis_angle(a.xyz, a.w, b.xyz);
  else if (f == kStQuatFromAxisAngle) r0 = quat_from_axis_angle(a.xyz, a.w);
  else if (f == kStQuatAtanCore) r0.x = quat_atan_core(a.x);
  else if (f == kStQuatAtan01) r0.x = quat_atan01(a.x);
  else if (f == kStQuatAtan2Nonneg) r0.x = quat_atan2_nonneg(a.x, a.y);
  else if (f == kStQuatSinc) r0.x = quat_sinc(a.x);
  else if (f == kStQuatSlerp) r0 = quat_slerp(a, b, c.x, c.y != 0.0);
  else if (f == kStQuatSlerpArc) r0 = quat_slerp_arc(a, b, c.x, c.y, c.z);
  else if (f == kStQuatNlerp) r0 = quat_nlerp(a, b, c.x, c.y != 0.0);
  else if (f == kStQcAtan2) r0.x = qc_atan2(a.x, a.y);
  else if (f == kStQcMaxAbs) r0.x = qc_max_abs(a.xyz);
  else if (f == kStQcLength) r0.x = qc_length(a.xyz);
  else if (f == kStQcMatrixFromQuat) {
    float m[9];
    qc_matrix_from_quat(a, m);
    r0.xyz = vec3(m[0], m[1], m[2]); r1.xyz = vec3(m[3], m[4], m[5]); r2.xyz = vec3(m[6], m[7], m[8]);
  } else if (f == kStQcQuatFromMatrix) {
    float m[9] = float[9](a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z);
    r0 = qc_quat_from_matrix(m);
  } else if (f == kStQcRotvecFromQuat) r0.xyz = qc_rotvec_from_quat(a);
  else if (f == kStQcQuatFromRotvec) r0 = qc_quat_from_rotvec(a.xyz);
  else if (f == kStQcAxisAngleFromQuat) r0 = qc_axis_angle_from_quat(a);
  else if (f == kStQcElementary) r0 = qc_elementary(uint(a.x), a.y);
  else if (f == kStQcQuatFromEuler) r0 = qc_quat_from_euler(uvec3(b.xyz), b.w != 0.0, a.xyz);
  else if (f == kStQcEulerFromQuat) {
    bool locked;
    r0.xyz = qc_euler_from_quat(uvec3(b.xyz), b.w != 0.0, a, locked);
    r0.w = locked ? 1.0 : 0.0;
  } else if (f == kStQcAngleBetween) r0.x = qc_angle_between(a, b);
  else if (f == kStQcRotationBetween) r0 = qc_rotation_between(a.xyz, b.xyz);
  else if (f == kStKeyframeBefore) r0.x = quat_keyframe_before(a.x, a.y, a.z) ? 1.0 : 0.0;
  else if (f == kStKeyframeSegment) r0.x = float(quat_keyframe_segment(pc.keyCount, a.x));
  else if (f == kStKeyframeFraction) r0.x = quat_keyframe_fraction(a.x, a.y, a.z, a.w);
  else if (f == kStKeyframeSlerp) r0 = quat_keyframe_slerp(a, b, c.x, c.y, c.z);
  else if (f == kStSin) r0.x = sin(a.x);
  else if (f == kStCos) r0.x = cos(a.x);
  else if (f == kStSqrt) r0.x = sqrt(a.x);
  else if (f == kStInverseSqrt) r0.x = inversesqrt(a.x);
  else if (f == kStFma) r0.x = fma(a.x, a.y, a.z);
  else if (f == kStAcos) r0.x = acos(a.x);
  else if (f == kStAtan2) r0.x = atan(a.x, a.y);
  o[3u * i] = r0;
  o[3u * i + 1u] = r1;
  o[3u * i + 2u] = r2;
}
