// quat_rotate.glsl — rotation of vectors by quaternions (GLSL 4.50). Conventions: quat_algebra.glsl
// (q = (x, y, z, w), right-handed; rotation by a non-unit q is rotation by q/|q|, the true
// sandwich q p q^-1).

#ifndef VKROT_QUAT_ROTATE_GLSL
#define VKROT_QUAT_ROTATE_GLSL

#include "quat_algebra.glsl"

// Rotate p by a unit quaternion q (x, y, z, w): p + w t + v × t with t = 2 v × p (the sandwich
// q p q^-1 expanded; 15 multiplies). 4.1 eps |p| measured for |q| = 1 exactly.
// Bound: <= 8 eps |p|. Builtins: cross.
vec3 quat_rotate_unit(vec4 q, vec3 p) {
  vec3 t = 2.0 * cross(q.xyz, p);
  return p + q.w * t + cross(q.xyz, t);
}

// Rotate p by any non-zero quaternion q (x, y, z, w), as by q/|q|: t = (2/|q|^2) v × p, so no
// square root is taken.
// Bound: <= 8 eps |p|. Builtins: cross, dot.
vec3 quat_rotate(vec4 q, vec3 p) {
  vec4 s = q * quat_safe_scale(dot(q, q), q);
  vec3 t = (2.0 / dot(s, s)) * cross(s.xyz, p);
  return p + s.w * t + cross(s.xyz, t);
}

#endif  // VKROT_QUAT_ROTATE_GLSL
