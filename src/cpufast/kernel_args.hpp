// The arguments of one kernel call, shared by the per-target code (Highway's foreach_target
// compiles it once per instruction set) and the dispatching wrappers.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cpufast/spline.hpp"

namespace vkrot::cpufast {

// Points: `stride` floats each (3: packed xyz, 4: xyzw).
struct PointArgs {
  const float* in;
  float* out;
  std::uint32_t stride;
};

struct RotateUnitArgs {
  PointArgs points;
  float qx, qy, qz, qw;
};

struct TransformRigidArgs {
  PointArgs points;
  float qx, qy, qz, qw;
  float tx, ty, tz;
};

// De-skew after the per-point rotations are known: p' = rotateUnit(quats[i], p) (+ t0 + tau[i] dt
// unless rotateOnly).
struct DeskewArgs {
  PointArgs points;
  const float* quats;  // unit, x, y, z, w per point
  const float* tau;
  float t0[3], dt[3];
  bool rotateOnly;
};

struct RotateEachArgs {
  PointArgs points;
  const float* quats;  // x, y, z, w per point
};

struct RodriguesArgs {
  PointArgs points;
  float kx, ky, kz, c, s, omc;
};

struct RodriguesEachArgs {
  PointArgs points;
  const float* axisAngles;  // axis x, y, z, angle per point
};

struct SlerpEachArgs {
  const float* q0;
  const float* q1;
  const float* t;
  float* out;
  bool shortest;
};

struct SlerpArcArgs {
  float a[4], b[4];  // unit endpoints, x y z w
  float omega;
  const float* t;
  float* out;
};

struct ComposeArgs {
  const float* a;
  const float* b;  // composeEach: one per element; composeRight: one quaternion
  float* out;
};

// One rotation-spline call on a ref::makeSplineTable table: its head (K times, K low parts,
// the clamp range) and its segments (16 floats each); 4 output floats a query for rotations,
// 3 for the angular velocity or acceleration.
struct SplineArgs {
  const float* times;
  const float* segments;
  std::uint32_t keyCount;
  const float* t;
  float* out;
  SplineOutput what;
};

// A spline de-skew on a ref::makeSplinePoseTable table (24 floats a segment): `stride` floats a
// point (3 or 4), in == out allowed.
struct DeskewSplineArgs {
  const float* times;
  const float* segments;
  std::uint32_t keyCount;
  const float* t;
  const float* in;
  float* out;
  std::uint32_t stride;
  bool rotateOnly;
};

}  // namespace vkrot::cpufast
