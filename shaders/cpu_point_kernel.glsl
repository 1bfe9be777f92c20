// The body of every point kernel's CPU-device variant (*_cpu.comp), tuned for llvmpipe/lavapipe.
// The kernel file enables GL_EXT_shader_explicit_arithmetic_types_int64 and defines, before
// including this file:
//   void kernel_uniforms();             reads the push constants it needs into globals
//   vec3 kernel_point(vec3 p, uint i);  the result for point i (counted from the dispatch's first)
// and may declare more inputs (e.g. a texel buffer at kBindingTexelIn1 read at index i).
//
// Why this shape (DESIGN.md, "Facts about lavapipe"; measured with bench/vk_probe): llvmpipe
// compiles every SSBO load or store instruction into a loop over the 8 SIMD lanes that, per lane,
// re-reads the buffer's base and size and, per component, compares, branches and moves the value
// through the stack. The cost therefore follows the number of (instruction, component) pairs, not
// the bytes. So this body
//   * reads points through an RGBA32F uniform texel buffer (vectorised gathers, no branches);
//   * writes them as u64vec4: 32 bytes per store instruction in 4 components, instead of 8 floats;
//   * handles POINTS_PER_INVOCATION consecutive points per invocation, so that reads are whole
//     texels and writes whole 32-byte blocks: packed xyz in groups of 8 points (6 texels, 3
//     stores), xyzw in groups of 2 (2 texels, 1 store) — POINTS_PER_INVOCATION must be a multiple
//     of 8 resp. 2;
//   * reads the push constants before the divergent bounds check (after it they become gathers);
//   * has no tail code: llvmpipe does not branch around an `if`, it runs both sides under a lane
//     mask, so a per-point tail loop here would cost every invocation its lane loops. pc.head.end
//     must be a multiple of POINTS_PER_INVOCATION; the host gives the remaining points of a call
//     to the plain kernel in a second dispatch.
// The arithmetic is the plain kernel's; only FMA contraction may differ. A GPU wants the opposite
// (one element per lane, coalesced), which is why only devices of type CPU get these variants.
#ifndef VKROT_CPU_POINT_KERNEL_GLSL
#define VKROT_CPU_POINT_KERNEL_GLSL

layout(constant_id = kSpecPointsPerInvocation) const uint POINTS_PER_INVOCATION = 8;

layout(binding = kBindingTexelIn0) uniform samplerBuffer srcTexels;
layout(std430, binding = kBindingOut) writeonly buffer OutBlocks { u64vec4 dstBlocks[]; };

// Two floats as one 64-bit word (little endian: a in the low half), bits unchanged.
uint64_t cpu_pack2(float a, float b) { return pack64(floatBitsToUint(vec2(a, b))); }
u64vec4 cpu_pack8(vec4 a, vec4 b) {
  return u64vec4(cpu_pack2(a.x, a.y), cpu_pack2(a.z, a.w), cpu_pack2(b.x, b.y), cpu_pack2(b.z, b.w));
}

vec4 cpu_texel(uint t) { return texelFetch(srcTexels, int(t)); }

// Points first .. first + POINTS_PER_INVOCATION - 1, all present.
void cpu_full_block(uint first) {
  if (POINT_STRIDE == 4) {
    for (uint g = 0; g < POINTS_PER_INVOCATION; g += 2) {
      const uint i = first + g;
      vec4 a = cpu_texel(i);
      vec4 b = cpu_texel(i + 1);
      a.xyz = kernel_point(a.xyz, i);
      b.xyz = kernel_point(b.xyz, i + 1);
      dstBlocks[i / 2] = cpu_pack8(a, b);
    }
  } else {
    for (uint g = 0; g < POINTS_PER_INVOCATION; g += 8) {
      const uint i = first + g;
      const uint t = i / 4 * 3;  // 8 points = 96 bytes = 6 texels = 3 blocks; i is a multiple of 8
      const vec4 t0 = cpu_texel(t), t1 = cpu_texel(t + 1), t2 = cpu_texel(t + 2);
      const vec4 t3 = cpu_texel(t + 3), t4 = cpu_texel(t + 4), t5 = cpu_texel(t + 5);
      const vec3 p0 = kernel_point(t0.xyz, i);
      const vec3 p1 = kernel_point(vec3(t0.w, t1.xy), i + 1);
      const vec3 p2 = kernel_point(vec3(t1.zw, t2.x), i + 2);
      const vec3 p3 = kernel_point(t2.yzw, i + 3);
      const vec3 p4 = kernel_point(t3.xyz, i + 4);
      const vec3 p5 = kernel_point(vec3(t3.w, t4.xy), i + 5);
      const vec3 p6 = kernel_point(vec3(t4.zw, t5.x), i + 6);
      const vec3 p7 = kernel_point(t5.yzw, i + 7);
      const uint o = i / 8 * 3;
      dstBlocks[o] = cpu_pack8(vec4(p0, p1.x), vec4(p1.yz, p2.xy));
      dstBlocks[o + 1] = cpu_pack8(vec4(p2.z, p3), vec4(p4, p5.x));
      dstBlocks[o + 2] = cpu_pack8(vec4(p5.yz, p6.xy), vec4(p6.z, p7));
    }
  }
}

void main() {
  const uint count = pc.head.end;
  kernel_uniforms();
  const uint first = gl_GlobalInvocationID.x * POINTS_PER_INVOCATION;
  if (first + POINTS_PER_INVOCATION > count) return;
  cpu_full_block(first);
}

#endif  // VKROT_CPU_POINT_KERNEL_GLSL
