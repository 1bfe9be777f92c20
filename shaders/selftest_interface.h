// The contract between `vkrot selftest` (src/selftest) and selftest_glsl.comp: bindings, the push
// constants and one id per GLSL library function or driver builtin under test. Included by GLSL
// and C++. Case i reads in[4 i .. 4 i + 3] (a, b, c, d) and writes out[3 i .. 3 i + 2].
#ifndef VKROT_SHADERS_SELFTEST_INTERFACE_H
#define VKROT_SHADERS_SELFTEST_INTERFACE_H

#ifdef __cplusplus
#include <cstdint>
namespace vkrot::selftest::iface {
using uint = std::uint32_t;
#define VKROT_ST_CONST constexpr
#else
#define VKROT_ST_CONST const
#endif

VKROT_ST_CONST uint kStBindingOut = 0;   // vec4 out[3 N]
VKROT_ST_CONST uint kStBindingIn = 1;    // vec4 in[4 N]
VKROT_ST_CONST uint kStBindingKeys = 2;  // vec2 keys[K]: keyframe times as float pairs (hi, lo)
VKROT_ST_CONST uint kStWorkgroupSize = 64;
VKROT_ST_CONST uint kStInputsPerCase = 4;
VKROT_ST_CONST uint kStOutputsPerCase = 3;

// Function ids (push constant `func`). The library's functions:
VKROT_ST_CONST uint kStQuatNan = 0;
VKROT_ST_CONST uint kStQuatIdentity = 1;
VKROT_ST_CONST uint kStQuatMul = 2;
VKROT_ST_CONST uint kStQuatConjugate = 3;
VKROT_ST_CONST uint kStQuatSafeScale = 4;
VKROT_ST_CONST uint kStQuatInverse = 5;
VKROT_ST_CONST uint kStQuatNormalize = 6;
VKROT_ST_CONST uint kStQuatRotateUnit = 7;
VKROT_ST_CONST uint kStQuatRotate = 8;
VKROT_ST_CONST uint kStRodriguesRotate = 9;
VKROT_ST_CONST uint kStRodriguesRotateAxisAngle = 10;
VKROT_ST_CONST uint kStQuatFromAxisAngle = 11;
VKROT_ST_CONST uint kStQuatAtanCore = 12;
VKROT_ST_CONST uint kStQuatAtan01 = 13;
VKROT_ST_CONST uint kStQuatAtan2Nonneg = 14;
VKROT_ST_CONST uint kStQuatSinc = 15;
VKROT_ST_CONST uint kStQuatSlerp = 16;
VKROT_ST_CONST uint kStQuatSlerpArc = 17;
VKROT_ST_CONST uint kStQuatNlerp = 18;
VKROT_ST_CONST uint kStQcAtan2 = 19;
VKROT_ST_CONST uint kStQcMaxAbs = 20;
VKROT_ST_CONST uint kStQcLength = 21;
VKROT_ST_CONST uint kStQcMatrixFromQuat = 22;
VKROT_ST_CONST uint kStQcQuatFromMatrix = 23;
VKROT_ST_CONST uint kStQcRotvecFromQuat = 24;
VKROT_ST_CONST uint kStQcQuatFromRotvec = 25;
VKROT_ST_CONST uint kStQcAxisAngleFromQuat = 26;
VKROT_ST_CONST uint kStQcElementary = 27;
VKROT_ST_CONST uint kStQcQuatFromEuler = 28;
VKROT_ST_CONST uint kStQcEulerFromQuat = 29;
VKROT_ST_CONST uint kStQcAngleBetween = 30;
VKROT_ST_CONST uint kStQcRotationBetween = 31;
VKROT_ST_CONST uint kStKeyframeBefore = 32;
VKROT_ST_CONST uint kStKeyframeSegment = 33;
VKROT_ST_CONST uint kStKeyframeFraction = 34;
VKROT_ST_CONST uint kStKeyframeSlerp = 35;
// The driver's builtins.
VKROT_ST_CONST uint kStSin = 64;
VKROT_ST_CONST uint kStCos = 65;
VKROT_ST_CONST uint kStSqrt = 66;
VKROT_ST_CONST uint kStInverseSqrt = 67;
VKROT_ST_CONST uint kStFma = 68;
VKROT_ST_CONST uint kStAcos = 69;
VKROT_ST_CONST uint kStAtan2 = 70;

#ifdef __cplusplus
// The push constants.
struct Push {
  uint func;
  uint count;     // cases
  uint keyCount;  // keyframes in kStBindingKeys
  uint pad;
};
static_assert(sizeof(Push) == 16);
}  // namespace vkrot::selftest::iface
#endif
#undef VKROT_ST_CONST
#endif  // VKROT_SHADERS_SELFTEST_INTERFACE_H
