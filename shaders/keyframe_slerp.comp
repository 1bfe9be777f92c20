#version 450
// Keyframe slerp (SciPy Slerp semantics): out[i] = the rotation at time ts[i] along K keyframes,
// slerp on the shortest path between the two keyframes around it. Each query clamps its time to
// [t_0, t_(K-1)] (the host has rejected times outside, unless the caller asked to clamp), finds
// its segment by binary search over the keyframe times, and evaluates that segment's arc.
// Binding in0: query times (float); in1: the keyframe table (KeyframeSlerpParams: at float
// pc.head.base * tableStride; layout of ref::KeyframeTable); out: unit quaternions.
#extension GL_GOOGLE_include_directive : require
#define KERNEL_PARAMS KeyframeSlerpParams
#include "kernel_common.glsl"

layout(std430, binding = kBindingIn0) readonly buffer T { float ts[]; };
layout(std430, binding = kBindingIn1) readonly buffer Table { float tab[]; };
layout(std430, binding = kBindingOut) writeonly buffer Out { vec4 dst[]; };

uint table_base;
float keyframe_time(uint i) { return tab[table_base + i]; }
float keyframe_time_lo(uint i) { return tab[table_base + pc.params.keyCount + i]; }

#include "quat_trajectory.glsl"

void main() {
  uint end = pc.head.end;
  uint key_count = pc.params.keyCount;
  table_base = pc.head.base * pc.params.tableStride;
  uint i = element_index();
  if (i >= end) return;
  // The clamp range: the float end times, or -Inf..Inf when the host checked the times.
  float t = min(max(ts[i], tab[table_base + 2u * key_count]), tab[table_base + 2u * key_count + 1u]);
  uint s = quat_keyframe_segment(key_count, t);
  // Segment s: 16 floats after the times (padded to a multiple of 4): a, b, then
  // (t_start, inv_dt, shift, omega), then (sinc_omega, 0, 0, 0).
  uint o = table_base + ((2u * key_count + 5u) & ~3u) + 16u * s;
  vec4 a = vec4(tab[o], tab[o + 1u], tab[o + 2u], tab[o + 3u]);
  vec4 b = vec4(tab[o + 4u], tab[o + 5u], tab[o + 6u], tab[o + 7u]);
  float u = quat_keyframe_fraction(t, tab[o + 8u], tab[o + 9u], tab[o + 10u]);
  dst[i] = quat_keyframe_slerp(a, b, tab[o + 11u], tab[o + 12u], u);
}
