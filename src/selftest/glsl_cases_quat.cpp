// Cases of the library's algebra, rotation, Rodrigues, trig, slerp and keyframe functions.
#include <cmath>

#include "selftest/glsl_cases.hpp"
#include "selftest_interface.h"

namespace vkrot::selftest {
namespace {

using namespace selftest::iface;
using ref::LD;
using ref::Q;

glm::vec4 v4(glm::vec3 v, float w = 0) { return glm::vec4(v, w); }
using ref::widen3;

// Quaternions of the suite's edge cases: identity, 180° turns, tiny angles, huge and tiny norms.
std::vector<glm::vec4> edgeQuats() {
  return {{0, 0, 0, 1}, {0, 0, 0, -1}, {1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0},
          {0.5f, 0.5f, 0.5f, 0.5f}, {1e-7f, 0, 0, 1}, {0, 3e-8f, 0, 1}, {0.70710677f, 0, 0, 0.70710677f},
          {2e15f, 1e15f, 0, 3e15f}, {1e-20f, 2e-20f, -3e-20f, 1e-20f}, {1e-3f, 2e-3f, 0, 0}};
}

void makeOneQuat(Gen& g, std::vector<Case>& cases) {
  for (const glm::vec4& q : edgeQuats()) cases.push_back({q, {}, {}, {}});
  for (std::size_t i = 0; i < g.count; ++i) cases.push_back({g.quat(-3, 3), {}, {}, {}});
}

void makeTwoQuats(Gen& g, std::vector<Case>& cases) {
  for (const glm::vec4& a : edgeQuats()) {
    for (const glm::vec4& b : edgeQuats()) {
      // Products below the normal range lose more than the bound (subnormal rounding): excluded.
      if (glm::length(glm::dvec4(a)) * glm::length(glm::dvec4(b)) >= 1e-30) cases.push_back({a, b, {}, {}});
    }
  }
  for (std::size_t i = 0; i < g.count; ++i) cases.push_back({g.quat(-3, 3), g.quat(-3, 3), {}, {}});
}

// Points of every size, with the suite's axis-aligned and zero ones.
glm::vec3 point(Gen& g, std::size_t i) {
  static const glm::vec3 kEdge[] = {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}, {1e-30f, 0, 0}, {4e6f, -3e6f, 1e3f}};
  return i < 5 ? kEdge[i] : g.vec(-6, 6);
}

void makeQuatPoint(Gen& g, std::vector<Case>& cases) {
  std::size_t i = 0;
  for (const glm::vec4& q : edgeQuats()) cases.push_back({q, v4(point(g, i++ % 5)), {}, {}});
  for (std::size_t k = 0; k < g.count; ++k) cases.push_back({g.quat(-3, 3), v4(point(g, k)), {}, {}});
}

void makeUnitQuatPoint(Gen& g, std::vector<Case>& cases) {
  makeQuatPoint(g, cases);
  for (Case& c : cases) c[0] = glm::vec4(glm::normalize(glm::dvec4(c[0])));
}

void checkRotate(const Case& in, const glm::vec4* out, Errors& e) {
  const std::array<LD, 3> r = ref::rotate(ref::unit(ref::widen(in[0])), widen3(in[1]));
  const std::array<LD, 3> p = widen3(in[1]);
  e.add(ref::absError(ref::floats(out[0]), r.data(), 3, std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2])));
}

void checkExact(const glm::vec4& got, const glm::vec4& want, Errors& e) {
  for (int k = 0; k < 4; ++k) {
    if (!(ref::floats(got)[k] == ref::floats(want)[k])) e.e1 += 1;
  }
}

// A slerp-like output: sphere angle to `want` and | |q| - 1 | in eps.
void checkUnitQuat(const glm::vec4& got, const Q& want, Errors& e) {
  const Q g = ref::widen(got);
  if (!std::isfinite(static_cast<double>(ref::dot(g, g)))) {
    e.add(INFINITY);
    return;
  }
  e.add(static_cast<double>(ref::sphereAngle(g, want)));
  e.add2(static_cast<double>(std::abs(ref::norm(g) - 1) / ref::kEps));
}

void makeSlerp(Gen& g, std::vector<Case>& cases) {
  // The suite's hard pairs: tiny angles, near-antipodal, identical, opposite.
  const glm::vec4 a = g.unitQuat();
  for (const float angle : {0.0f, 1e-7f, 1e-5f, 0.3f, 1.5f, 3.1f, 3.1415925f}) {
    const glm::vec4 b(std::sin(angle / 2), 0, 0, std::cos(angle / 2));
    for (const float t : {-0.5f, 0.0f, 0.25f, 0.5f, 1.0f, 1.5f}) cases.push_back({{0, 0, 0, 1}, b, {t, 1, 0, 0}, {}});
  }
  cases.push_back({a, -a, {0.5f, 1, 0, 0}, {}});
  for (std::size_t i = 0; i < g.count; ++i) {
    glm::vec4 q0 = g.unitQuat(), q1 = g.unitQuat();
    const bool shortest = i % 4 != 0;
    if (!shortest && glm::dot(q0, q1) < 0) q1 = -q1;  // direct arcs up to pi/2 only
    if (i % 3 == 0) q1 = glm::vec4(glm::normalize(glm::dvec4(q0) + 1e-4 * glm::dvec4(q1)));
    cases.push_back({q0 * g.magnitude(-2, 2, false), q1, {static_cast<float>(g.uniform(-0.5, 1.5)), shortest ? 1.0f : 0.0f, 0, 0}, {}});
  }
}

Q shortestB(const Case& in) {
  const Q a = ref::unit(ref::widen(in[0]));
  Q b = ref::unit(ref::widen(in[1]));
  if (in[2].y != 0 && ref::dot(a, b) < 0) b = ref::scale(b, -1);
  return b;
}

void makeSlerpArc(Gen& g, std::vector<Case>& cases) {
  std::vector<Case> base;
  makeSlerp(g, base);
  for (const Case& c : base) {
    const Q a = ref::unit(ref::widen(c[0]));
    const Q b = shortestB(c);
    const LD omega = ref::sphereAngle(a, b);
    const LD sinc = omega == 0 ? 1 : std::sin(omega) / omega;
    const glm::vec4 fa(a.x, a.y, a.z, a.w), fb(b.x, b.y, b.z, b.w);
    cases.push_back({fa, fb, {static_cast<float>(omega), static_cast<float>(sinc), c[2].x, 0}, {}});
  }
}

void checkSlerpArc(const Case& in, const glm::vec4* out, Errors& e) {
  const Q a = ref::unit(ref::widen(in[0])), b = ref::unit(ref::widen(in[1]));
  checkUnitQuat(out[0], ref::slerp(a, b, in[2].z), e);
}

std::vector<GlslTest> algebra() {
  return {
      {"quat_nan", kStQuatNan, "mismatches", 0, "", 0, false,
       [](Gen&, std::vector<Case>& c) { c.push_back({}); },
       [](const Case&, const glm::vec4* out, Errors& e) { e.e1 += std::isnan(out[0].x) ? 0 : 1; }},
      {"quat_identity", kStQuatIdentity, "mismatches", 0, "", 0, false,
       [](Gen&, std::vector<Case>& c) { c.push_back({}); },
       [](const Case&, const glm::vec4* out, Errors& e) { checkExact(out[0], {0, 0, 0, 1}, e); }},
      {"quat_mul", kStQuatMul, "eps|a||b|", 4, "", 0, false, makeTwoQuats,
       [](const Case& in, const glm::vec4* out, Errors& e) {
         const Q r = ref::mul(ref::widen(in[0]), ref::widen(in[1]));
         const LD rr[4] = {r.x, r.y, r.z, r.w};
         e.add(ref::absError(ref::floats(out[0]), rr, 4, ref::norm(ref::widen(in[0])) * ref::norm(ref::widen(in[1]))));
       }},
      {"quat_conjugate", kStQuatConjugate, "mismatches", 0, "", 0, false, makeOneQuat,
       [](const Case& in, const glm::vec4* out, Errors& e) {
         checkExact(out[0], {-in[0].x, -in[0].y, -in[0].z, in[0].w}, e);
       }},
      {"quat_safe_scale", kStQuatSafeScale, "eps", 3, "", 0, false, makeOneQuat,
       [](const Case& in, const glm::vec4* out, Errors& e) {
         const Q q = ref::widen(in[0]);
         const LD n2 = ref::dot(q, q);
         const LD m = std::max(std::max(std::abs(q.x), std::abs(q.y)), std::max(std::abs(q.z), std::abs(q.w)));
         const LD r = n2 >= 1e-30L && n2 <= 1e30L ? 1 : 1 / m;
         e.add(static_cast<double>(std::abs(out[0].x - r) / (r * ref::kEps)));
       }},
      {"quat_inverse", kStQuatInverse, "eps/|q|", 4, "", 0, false, makeOneQuat,
       [](const Case& in, const glm::vec4* out, Errors& e) {
         const Q q = ref::widen(in[0]);
         const LD n2 = ref::dot(q, q);
         const LD r[4] = {-q.x / n2, -q.y / n2, -q.z / n2, q.w / n2};
         e.add(ref::absError(ref::floats(out[0]), r, 4, 1 / std::sqrt(n2)));
       }},
      {"quat_normalize", kStQuatNormalize, "eps", 3, "", 0, false, makeOneQuat,
       [](const Case& in, const glm::vec4* out, Errors& e) {
         const Q u = ref::unit(ref::widen(in[0]));
         const LD r[4] = {u.x, u.y, u.z, u.w};
         e.add(ref::absError(ref::floats(out[0]), r, 4, 1));
       }},
      {"quat_rotate_unit", kStQuatRotateUnit, "eps|p|", 8, "", 0, false, makeUnitQuatPoint, checkRotate},
      {"quat_rotate", kStQuatRotate, "eps|p|", 8, "", 0, false, makeQuatPoint, checkRotate},
  };
}

std::vector<GlslTest> rodriguesAndTrig() {
  return {
      {"rodrigues_rotate", kStRodriguesRotate, "eps|p|", 8, "", 0, false,
       [](Gen& g, std::vector<Case>& c) {
         for (std::size_t i = 0; i < g.count + 5; ++i) {
           const glm::dvec3 k = glm::normalize(glm::dvec3(g.vec(0, 0)));
           const double angle = i == 0 ? 0 : i == 1 ? 1e-7 : i == 2 ? M_PI : g.uniform(-2 * M_PI, 2 * M_PI);
           const double h = std::sin(angle / 2);
           c.push_back({glm::vec4(glm::vec3(k), 0), glm::vec4(std::cos(angle), std::sin(angle), 2 * h * h, 0),
                        v4(point(g, i)), {}});
         }
       },
       [](const Case& in, const glm::vec4* out, Errors& e) {
         const LD k[3] = {in[0].x, in[0].y, in[0].z}, p[3] = {in[2].x, in[2].y, in[2].z};
         const LD c = in[1].x, s = in[1].y, omc = in[1].z, kp = k[0] * p[0] + k[1] * p[1] + k[2] * p[2];
         const LD x[3] = {k[1] * p[2] - k[2] * p[1], k[2] * p[0] - k[0] * p[2], k[0] * p[1] - k[1] * p[0]};
         LD r[3];
         for (int j = 0; j < 3; ++j) r[j] = p[j] * c + x[j] * s + k[j] * kp * omc;
         e.add(ref::absError(ref::floats(out[0]), r, 3, std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2])));
       }},
      {"rodrigues_rotate_axis_angle", kStRodriguesRotateAxisAngle, "eps|p|", 8, "", 0, false,
       [](Gen& g, std::vector<Case>& c) {
         for (std::size_t i = 0; i < g.count + 5; ++i) {
           const float angle = i == 0 ? 0 : i == 1 ? 1e-7f : static_cast<float>(g.uniform(-2 * M_PI, 2 * M_PI));
           c.push_back({glm::vec4(g.vec(-3, 3), angle), v4(point(g, i)), {}, {}});
         }
       },
       [](const Case& in, const glm::vec4* out, Errors& e) {
         const Q axis{in[0].x, in[0].y, in[0].z, 0};
         const LD n = ref::norm(axis), h = static_cast<LD>(in[0].w) / 2;
         const Q q{axis.x / n * std::sin(h), axis.y / n * std::sin(h), axis.z / n * std::sin(h), std::cos(h)};
         const std::array<LD, 3> r = ref::rotate(q, widen3(in[1])), p = widen3(in[1]);
         e.add(ref::absError(ref::floats(out[0]), r.data(), 3, std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2])));
       }},
      {"quat_from_axis_angle", kStQuatFromAxisAngle, "rad", 4e-7, "", 0, false,
       [](Gen& g, std::vector<Case>& c) {
         c.push_back({{0, 0, 1, 1e-7f}, {}, {}, {}});
         c.push_back({{1e-20f, 0, 0, 3.1415927f}, {}, {}, {}});
         for (std::size_t i = 0; i < g.count; ++i)
           c.push_back({glm::vec4(g.vec(-3, 3), static_cast<float>(g.uniform(-2 * M_PI, 2 * M_PI))), {}, {}, {}});
       },
       [](const Case& in, const glm::vec4* out, Errors& e) {
         const Q axis{in[0].x, in[0].y, in[0].z, 0};
         const LD n = ref::norm(axis), h = static_cast<LD>(in[0].w) / 2;
         const Q q{axis.x / n * std::sin(h), axis.y / n * std::sin(h), axis.z / n * std::sin(h), std::cos(h)};
         e.add(static_cast<double>(ref::rotationAngle(ref::widen(out[0]), q)));
       }},
      {"quat_atan_core", kStQuatAtanCore, "ulp", 2, "", 0, false,
       [](Gen& g, std::vector<Case>& c) {
         for (std::size_t i = 0; i < g.count; ++i) c.push_back({{static_cast<float>(g.uniform(-0.41421356, 0.41421356)), 0, 0, 0}, {}, {}, {}});
       },
       [](const Case& in, const glm::vec4* out, Errors& e) { e.add(ref::ulpError(out[0].x, std::atan(static_cast<LD>(in[0].x)))); }},
      {"quat_atan01", kStQuatAtan01, "ulp", 3.5, "", 0, false,
       [](Gen& g, std::vector<Case>& c) {
         for (const float z : {0.0f, 1.0f, 0.41421356f, 0.41421357f, 1e-30f}) c.push_back({{z, 0, 0, 0}, {}, {}, {}});
         for (std::size_t i = 0; i < g.count; ++i) c.push_back({{static_cast<float>(g.uniform(0, 1)), 0, 0, 0}, {}, {}, {}});
       },
       [](const Case& in, const glm::vec4* out, Errors& e) { e.add(ref::ulpError(out[0].x, std::atan(static_cast<LD>(in[0].x)))); }},
      {"quat_atan2_nonneg", kStQuatAtan2Nonneg, "ulp", 3.5, "", 0, false,
       [](Gen& g, std::vector<Case>& c) {
         for (const glm::vec2 yx : {glm::vec2(0, 0), glm::vec2(1, 0), glm::vec2(0, 1), glm::vec2(1, 1), glm::vec2(1e-30f, 1), glm::vec2(1, 1e-30f)})
           c.push_back({{yx.x, yx.y, 0, 0}, {}, {}, {}});
         for (std::size_t i = 0; i < g.count; ++i) c.push_back({{g.magnitude(-6, 6, false), g.magnitude(-6, 6, false), 0, 0}, {}, {}, {}});
       },
       [](const Case& in, const glm::vec4* out, Errors& e) {
         e.add(ref::ulpError(out[0].x, std::atan2(static_cast<LD>(in[0].x), static_cast<LD>(in[0].y))));
       }},
      {"quat_sinc", kStQuatSinc, "eps", 6, "", 0, false,
       [](Gen& g, std::vector<Case>& c) {
         for (const float x : {0.0f, 1e-20f, 0.2499999f, 0.25f, 3.1415927f}) c.push_back({{x, 0, 0, 0}, {}, {}, {}});
         for (std::size_t i = 0; i < g.count; ++i) c.push_back({{static_cast<float>(g.uniform(-M_PI, M_PI)), 0, 0, 0}, {}, {}, {}});
       },
       [](const Case& in, const glm::vec4* out, Errors& e) {
         const LD x = in[0].x, r = x == 0 ? 1 : std::sin(x) / x;
         e.add(ref::absError(&out[0].x, &r, 1, 1));
       }},
  };
}

std::vector<GlslTest> interpolation() {
  return {
      {"quat_slerp", kStQuatSlerp, "rad", 4e-7, "eps", 4, false, makeSlerp,
       [](const Case& in, const glm::vec4* out, Errors& e) {
         checkUnitQuat(out[0], ref::slerp(ref::unit(ref::widen(in[0])), shortestB(in), in[2].x), e);
       }},
      {"quat_slerp_arc", kStQuatSlerpArc, "rad", 4e-7, "eps", 4, false, makeSlerpArc, checkSlerpArc},
      {"quat_nlerp", kStQuatNlerp, "eps cond", 4, "", 0, false, makeSlerp,
       [](const Case& in, const glm::vec4* out, Errors& e) {
         const Q a = ref::widen(in[0]);
         Q b = ref::widen(in[1]);
         if (in[2].y != 0 && ref::dot(a, b) < 0) b = ref::scale(b, -1);
         const LD t = in[2].x;
         const Q sum{(1 - t) * a.x + t * b.x, (1 - t) * a.y + t * b.y, (1 - t) * a.z + t * b.z, (1 - t) * a.w + t * b.w};
         const Q u = ref::unit(sum);
         const LD r[4] = {u.x, u.y, u.z, u.w};
         // cond = (|1-t||q0| + |t||q1|) / |(1-t) q0 + t q1|: the cancellation in the sum
         e.add(ref::absError(ref::floats(out[0]), r, 4, (std::abs(1 - t) * ref::norm(a) + std::abs(t) * ref::norm(b)) / ref::norm(sum)));
       }},
      {"quat_keyframe_slerp", kStKeyframeSlerp, "rad", 8e-7, "eps", 4, false, makeSlerpArc, checkSlerpArc},
  };
}

}  // namespace

std::vector<GlslTest> quatTests() {
  std::vector<GlslTest> all = algebra();
  for (auto* part : {rodriguesAndTrig, interpolation}) {
    for (GlslTest& t : part()) all.push_back(t);
  }
  return all;
}

}  // namespace vkrot::selftest
