#version 450
// De-skew along a trajectory of K keyframe poses: point i at time ts[i] gets
// p' = R(t) p + T(t), R the keyframe slerp of keyframe_slerp.comp (clamped time, binary search,
// the segment's arc) and T(t) = T_s + u dT_s linear in time on the same segment s (T_s and
// dT_s = T_(s+1) - T_s from double). With pc.head.flags & kFlagRotateOnly only R(t) is applied.
// With kFlagDeskewSpline, R(t) is the cubic rotation spline's (rotation_spline.comp: its segment
// choice, q_s exp(v(u)) from the segment's cubic; table ref::makeSplinePoseTable) and T(t) is
// linear on that segment.
// Binding in0: points; in1: times (float); in2: the pose table (ref::makePoseTable: the keyframe
// table with 24 floats per segment, at float pc.head.base * tableStride); out: points (may be in0).
#extension GL_GOOGLE_include_directive : require
#define KERNEL_PARAMS KeyframeSlerpParams
#include "kernel_common.glsl"

layout(std430, binding = kBindingIn0) readonly buffer In { float src[]; };
layout(std430, binding = kBindingIn1) readonly buffer T { float ts[]; };
layout(std430, binding = kBindingIn2) readonly buffer Table { float tab[]; };
layout(std430, binding = kBindingOut) writeonly buffer Out { float dst[]; };

uint table_base;
float keyframe_time(uint i) { return tab[table_base + i]; }
float keyframe_time_lo(uint i) { return tab[table_base + pc.params.keyCount + i]; }

#include "quat_trajectory.glsl"
#include "quat_spline.glsl"

vec3 tab3(uint o) { return vec3(tab[o], tab[o + 1u], tab[o + 2u]); }

void main() {
  uint end = pc.head.end;
  uint key_count = pc.params.keyCount;
  table_base = pc.head.base * pc.params.tableStride;
  bool rotate_only = (pc.head.flags & kFlagRotateOnly) != 0u;
  bool spline = (pc.head.flags & kFlagDeskewSpline) != 0u;
  uint i = element_index();
  if (i >= end) return;
  // The clamp range: the float end times, or -Inf..Inf when the host checked the times.
  float t = min(max(ts[i], tab[table_base + 2u * key_count]), tab[table_base + 2u * key_count + 1u]);
  uint s = spline ? quat_spline_segment(key_count, t) : quat_keyframe_segment(key_count, t);
  uint o = table_base + ((2u * key_count + 5u) & ~3u) + 24u * s;
  vec4 r;
  float u;
  if (spline) {
    // Segment s: 24 floats after the times: q_s (4), A (3), t_start, B (3), inv_dt, C (3),
    // shift, (T_s, 0), (dT_s, 0).
    u = quat_keyframe_fraction(t, tab[o + 7u], tab[o + 11u], tab[o + 15u]);
    vec3 v = ((tab3(o + 12u) * u + tab3(o + 8u)) * u + tab3(o + 4u)) * u;
    vec4 q = vec4(tab[o], tab[o + 1u], tab[o + 2u], tab[o + 3u]);
    r = quat_normalize(quat_mul(q, quat_spline_exp(v)));
  } else {
    // Segment s: 24 floats after the times: a, b, (t_start, inv_dt, shift, omega),
    // (sinc_omega, 0, 0, 0), (T_s, 0), (dT_s, 0).
    vec4 a = vec4(tab[o], tab[o + 1u], tab[o + 2u], tab[o + 3u]);
    vec4 b = vec4(tab[o + 4u], tab[o + 5u], tab[o + 6u], tab[o + 7u]);
    u = quat_keyframe_fraction(t, tab[o + 8u], tab[o + 9u], tab[o + 10u]);
    r = quat_keyframe_slerp(a, b, tab[o + 11u], tab[o + 12u], u);
  }
  uint base = i * POINT_STRIDE;
  vec3 p = quat_rotate_unit(r, vec3(src[base], src[base + 1u], src[base + 2u]));
  if (!rotate_only) {
    vec3 t0 = vec3(tab[o + 16u], tab[o + 17u], tab[o + 18u]);
    vec3 dt = vec3(tab[o + 20u], tab[o + 21u], tab[o + 22u]);
    p = p + (t0 + u * dt);
  }
  dst[base] = p.x;
  dst[base + 1u] = p.y;
  dst[base + 2u] = p.z;
  if (POINT_STRIDE == 4u) dst[base + 3u] = src[base + 3u];
}
