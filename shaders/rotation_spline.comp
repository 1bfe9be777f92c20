#version 450
// The cubic rotation spline (SciPy RotationSpline's definition) at query times: out[i] is, by
// pc.head.flags, the rotation (none: unit quaternion, 4 floats), the angular velocity
// (kFlagSplineVelocity: 3 floats) or the angular acceleration (kFlagSplineAcceleration: 3
// floats) at time ts[i]. Each query clamps its time to the table's clamp range (the host has
// rejected times outside unless the caller asked to clamp), finds its segment by binary search
// (quat_spline_segment) and evaluates that segment's cubic (quat_spline.glsl).
// Binding in0: query times (float); in1: the spline table (KeyframeSlerpParams: at float
// pc.head.base * tableStride; layout of ref::makeSplineTable); out: floats, packed.
#extension GL_GOOGLE_include_directive : require
#define KERNEL_PARAMS KeyframeSlerpParams
#include "kernel_common.glsl"

layout(std430, binding = kBindingIn0) readonly buffer T { float ts[]; };
layout(std430, binding = kBindingIn1) readonly buffer Table { float tab[]; };
layout(std430, binding = kBindingOut) writeonly buffer Out { float dst[]; };

uint table_base;
float keyframe_time(uint i) { return tab[table_base + i]; }
float keyframe_time_lo(uint i) { return tab[table_base + pc.params.keyCount + i]; }

#include "quat_spline.glsl"

vec3 tab3(uint o) { return vec3(tab[o], tab[o + 1u], tab[o + 2u]); }

void main() {
  uint end = pc.head.end;
  uint flags = pc.head.flags;
  uint key_count = pc.params.keyCount;
  table_base = pc.head.base * pc.params.tableStride;
  uint i = element_index();
  if (i >= end) return;
  float t = min(max(ts[i], tab[table_base + 2u * key_count]), tab[table_base + 2u * key_count + 1u]);
  uint s = quat_spline_segment(key_count, t);
  // Segment s: 16 floats after the times: q_s (4), A (3), t_start, B (3), inv_dt, C (3), shift.
  uint o = table_base + ((2u * key_count + 5u) & ~3u) + 16u * s;
  float inv_dt = tab[o + 11u];
  float u = (t - tab[o + 7u]) * inv_dt + tab[o + 15u];
  vec3 v, vd, vdd;
  quat_spline_cubic(tab3(o + 4u), tab3(o + 8u), tab3(o + 12u), inv_dt, u, v, vd, vdd);
  if ((flags & (kFlagSplineVelocity | kFlagSplineAcceleration)) == 0u) {
    vec4 q = vec4(tab[o], tab[o + 1u], tab[o + 2u], tab[o + 3u]);
    vec4 r = quat_normalize(quat_mul(q, quat_spline_exp(v)));
    dst[4u * i] = r.x;
    dst[4u * i + 1u] = r.y;
    dst[4u * i + 2u] = r.z;
    dst[4u * i + 3u] = r.w;
    return;
  }
  vec4 k = quat_spline_coefficients(length(v));
  vec3 w = (flags & kFlagSplineVelocity) != 0u ? quat_spline_rate(v, vd, k)
                                               : quat_spline_rate(v, vdd, k) + quat_spline_nonlinear(v, vd, k);
  dst[3u * i] = w.x;
  dst[3u * i + 1u] = w.y;
  dst[3u * i + 2u] = w.z;
}
