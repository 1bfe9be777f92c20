// quat_trig.glsl — the library's own arctangent and sinc (GLSL 4.50): used instead of the
// driver's acos/atan, whose accuracy Vulkan does not bound tightly (lavapipe's acos was measured
// ~4200 ULP off, atan2 ~350 ULP). Angles in radians.

#ifndef VKROT_QUAT_TRIG_GLSL
#define VKROT_QUAT_TRIG_GLSL

#include "quat_algebra.glsl"

// atan(z) for |z| <= tan(pi/8): odd minimax polynomial. Coefficients of Cephes' atanf
// (S. L. Moshier, Cephes Math Library 2.2).
// Bound: <= 2 ULP. Builtins: none.
float quat_atan_core(float z) {
  float z2 = z * z;
  float p = ((8.05374449538e-2 * z2 - 1.38776856032e-1) * z2 + 1.99777106478e-1) * z2
            - 3.33329491539e-1;
  return z + z * z2 * p;
}

// atan(z) for z in [0, 1], radians: reduces z > tan(pi/8) by atan(z) = pi/4 + atan((z-1)/(z+1)).
// Bound: <= 3.5 ULP (3.1 measured; rounding pi/4 costs one). Builtins: none.
float quat_atan01(float z) {
  return z > 0.41421356237 ? QUAT_PI_4 + quat_atan_core((z - 1.0) / (z + 1.0)) : quat_atan_core(z);
}

// atan2(y, x) for y >= 0, x >= 0 (lengths), radians in [0, pi/2]; atan2(0, 0) = 0.
// Bound: <= 3.5 ULP. Builtins: none.
float quat_atan2_nonneg(float y, float x) {
  if (y <= x) return x == 0.0 ? 0.0 : quat_atan01(y / x);
  return QUAT_PI_2 - quat_atan01(x / y);
}

// sin(x)/x (x in radians), with sinc(0) = 1; Taylor series for |x| < 0.25 (truncation < 5e-11),
// else the driver's sin(x)/x.
// Bound: <= 6 eps absolute for |x| <= pi (2 eps + 4 times the driver's sin error, <= 1 eps). Builtins: sin, abs.
float quat_sinc(float x) {
  if (abs(x) < 0.25) {
    float x2 = x * x;
    return 1.0 - x2 * (1.0 / 6.0) * (1.0 - x2 * (1.0 / 20.0) * (1.0 - x2 * (1.0 / 42.0)));
  }
  return sin(x) / x;
}

#endif  // VKROT_QUAT_TRIG_GLSL
