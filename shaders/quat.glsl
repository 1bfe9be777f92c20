// quat.glsl — vkrot's GLSL quaternion library in one include (GLSL 4.50, Vulkan or OpenGL): the
// algebra, rotation of vectors, Rodrigues, the library's arctangent and sinc, slerp and nlerp.
// It includes the files that hold each concern; include those directly to take only one:
//   quat_algebra.glsl    constants, identity, product, conjugate, inverse, normalise
//   quat_rotate.glsl     rotation of vectors (quat_rotate, quat_rotate_unit)
//   quat_rodrigues.glsl  Rodrigues' rotation and the quaternion of an axis–angle
//   quat_trig.glsl       atan2 and sinc without the driver's acos/atan
//   quat_slerp.glsl      slerp (from endpoints or a prepared arc) and nlerp
// Built on them (not included here): quat_convert.glsl (matrices, rotation vectors, axis–angle,
// Euler angles, angle between, rotation between vectors) and quat_trajectory.glsl (keyframes).
//
// Conventions: a quaternion is a vec4 (x, y, z, w): .xyz the vector part, .w the scalar — the
// memory order of glm::quat and Eigen::Quaternion; Hamilton product, quat_mul(a, b) applies b
// first; right-handed, counter-clockwise positive angles in radians; rotation by a non-unit q is
// rotation by q/|q|. Every function states its bound (float32 against a double reference on the
// same float inputs) and the builtins it relies on; docs/glsl-reference.md lists them with the
// errors `vkrot selftest` measured. A NaN or Inf input yields a non-finite output for that call.
// No function reads buffers or uniforms; copy the files as they are into other projects.

#ifndef VKROT_QUAT_GLSL
#define VKROT_QUAT_GLSL

#include "quat_algebra.glsl"
#include "quat_rotate.glsl"
#include "quat_rodrigues.glsl"
#include "quat_trig.glsl"
#include "quat_slerp.glsl"

#endif  // VKROT_QUAT_GLSL
