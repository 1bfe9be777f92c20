// The self-test's cases for the GLSL library and the driver builtins: inputs (fixed seeds plus
// the test suite's edge cases) and the double-precision reference each output is measured
// against. One GlslTest per function; selftest_interface.h numbers them.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace vkrot::selftest {

// One case's inputs a, b, c, d (selftest_glsl.comp).
struct Case {
  std::array<glm::vec4, 4> v;
  Case(glm::vec4 a = glm::vec4(0), glm::vec4 b = glm::vec4(0), glm::vec4 c = glm::vec4(0),
       glm::vec4 d = glm::vec4(0))
      : v{a, b, c, d} {}
  const glm::vec4& operator[](std::size_t i) const { return v[i]; }
  glm::vec4& operator[](std::size_t i) { return v[i]; }
  const glm::vec4* begin() const { return v.data(); }
  const glm::vec4* end() const { return v.data() + v.size(); }
};

// The largest errors of the cases seen so far.
struct Errors {
  double e1 = 0;  // in the row's unit
  double e2 = 0;  // in its second unit, where it has one
  bool nonFinite = false;
  void add(double e) { e1 = std::isnan(e) ? INFINITY : std::max(e1, e); }
  void add2(double e) { e2 = std::isnan(e) ? INFINITY : std::max(e2, e); }
};

// Seeded inputs: a fixed generator and the number of random cases to make.
struct Gen {
  std::mt19937_64 rng;
  std::size_t count;
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
  double normal() { return std::normal_distribution<double>()(rng); }
  // A float uniformly distributed in log scale over [10^lo, 10^hi], either sign when `sign`.
  float magnitude(double lo, double hi, bool sign = true);
  glm::vec4 unitQuat();              // rounded to float from a double unit quaternion
  glm::vec4 quat(double lo, double hi);  // any length in [10^lo, 10^hi]
  glm::vec3 vec(double lo, double hi);   // a direction times a length in [10^lo, 10^hi]
};

struct GlslTest {
  const char* name;  // the GLSL function ("quat_slerp") or builtin ("sin")
  std::uint32_t func;
  const char* unit;
  double bound;
  const char* unit2 = "";
  double bound2 = 0;
  bool informational = false;
  void (*make)(Gen&, std::vector<Case>&) = nullptr;
  // Adds case `in`'s errors (its outputs out[0..2]) to `e`.
  void (*check)(const Case& in, const glm::vec4* out, Errors& e) = nullptr;
  bool builtin = false;
};

// The keyframe times every dispatch binds (quat_keyframe_segment's cases search them).
inline constexpr std::uint32_t kSelftestKeyCount = 37;
double selftestKeyTime(std::uint32_t k);

// The library's functions: algebra, rotation, Rodrigues, trig, slerp, trajectory.
std::vector<GlslTest> quatTests();
// Conversions (quat_convert.glsl).
std::vector<GlslTest> convertTests();
// The driver's builtins.
std::vector<GlslTest> builtinTests();

// Double and long-double helpers shared by the cases.
namespace ref {
using LD = long double;
inline constexpr double kEps = 1.1920928955078125e-7;
struct Q {
  LD x, y, z, w;
};
inline Q widen(const glm::vec4& v) { return {v.x, v.y, v.z, v.w}; }
inline Q widen(const glm::quat& q) { return {q.x, q.y, q.z, q.w}; }
inline Q widen(const glm::dquat& q) { return {q.x, q.y, q.z, q.w}; }
inline std::array<LD, 3> widen3(const glm::vec4& v) { return {v.x, v.y, v.z}; }
// The first of v's four floats, for absError.
inline const float* floats(const glm::vec4& v) { return &v.x; }
inline LD dot(const Q& a, const Q& b) { return a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w; }
inline LD norm(const Q& q) { return std::sqrt(dot(q, q)); }
inline Q scale(const Q& q, LD s) { return {q.x * s, q.y * s, q.z * s, q.w * s}; }
inline Q unit(const Q& q) { return scale(q, 1 / norm(q)); }
inline Q mul(const Q& a, const Q& b) {
  return {a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}
// Angle on the unit 3-sphere between the directions of a and b (half the 3-D rotation angle
// when b is not flipped).
LD sphereAngle(const Q& a, const Q& b);
// Angle of the 3-D rotation between a and b (q and -q the same rotation).
LD rotationAngle(const Q& a, const Q& b);
// Exact slerp of unit a, b at t on the arc between them (no flip).
Q slerp(const Q& a, const Q& b, LD t);
// Rotation of p by unit q: q p q^-1 in long double.
std::array<LD, 3> rotate(const Q& q, const std::array<LD, 3>& p);
// |g - r| / (eps * scale) over the components; non-finite g counts as infinite.
double absError(const float* g, const LD* r, int n, LD scale);
// |g - r| in units in the last place of r as a float (r == 0: 0 when g is 0, else infinite).
double ulpError(float g, LD r);
}  // namespace ref

}  // namespace vkrot::selftest
