#version 450
// GLM's squad along K keyframes: out[i] = the rotation at time ts[i], on the segment around it
// (quat_spline_segment), quat_squad with the segment's host-prepared controls and arcs.
// Binding in0: query times (float); in1: the squad table (KeyframeSlerpParams: at float
// pc.head.base * tableStride; layout of ref::makeSquadTable); out: unit quaternions.
#extension GL_GOOGLE_include_directive : require
#define KERNEL_PARAMS KeyframeSlerpParams
#include "kernel_common.glsl"

layout(std430, binding = kBindingIn0) readonly buffer T { float ts[]; };
layout(std430, binding = kBindingIn1) readonly buffer Table { float tab[]; };
layout(std430, binding = kBindingOut) writeonly buffer Out { vec4 dst[]; };

uint table_base;
float keyframe_time(uint i) { return tab[table_base + i]; }
float keyframe_time_lo(uint i) { return tab[table_base + pc.params.keyCount + i]; }

#include "quat_spline.glsl"

vec4 tab4(uint o) { return vec4(tab[o], tab[o + 1u], tab[o + 2u], tab[o + 3u]); }

void main() {
  uint end = pc.head.end;
  uint key_count = pc.params.keyCount;
  table_base = pc.head.base * pc.params.tableStride;
  uint i = element_index();
  if (i >= end) return;
  float t = min(max(ts[i], tab[table_base + 2u * key_count]), tab[table_base + 2u * key_count + 1u]);
  uint s = quat_spline_segment(key_count, t);
  // Segment s: 24 floats: q_s, q_(s+1), s_s, s_(s+1), then t_start, inv_dt, shift, Omega_q,
  // sinc Omega_q, Omega_s, sinc Omega_s, 0.
  uint o = table_base + ((2u * key_count + 5u) & ~3u) + 24u * s;
  float u = (t - tab[o + 16u]) * tab[o + 17u] + tab[o + 18u];
  dst[i] = quat_squad(tab4(o), tab4(o + 4u), tab[o + 19u], tab[o + 20u], tab4(o + 8u), tab4(o + 12u), tab[o + 21u],
                      tab[o + 22u], u);
}
