// Cases of the conversions (quat_convert.glsl) and the keyframe search (quat_trajectory.glsl).
#include <cmath>

#include "selftest/glsl_cases.hpp"
#include "selftest_interface.h"
#include "vkrot/reference.hpp"

namespace vkrot::selftest {
namespace {

using namespace selftest::iface;
using ref::LD;
using ref::Q;


Q unitFromDouble(const glm::dquat& q) { return {q.x, q.y, q.z, q.w}; }

void makeQuats(Gen& g, std::vector<Case>& c) {
  for (const glm::vec4 q : {glm::vec4(0, 0, 0, 1), glm::vec4(1, 0, 0, 0), glm::vec4(0, 0, 1, 1e-7f),
                            glm::vec4(1e-7f, 0, 0, 1), glm::vec4(0.5f, -0.5f, 0.5f, -0.5f), glm::vec4(3e12f, 0, 1e12f, 0)})
    c.push_back({q, {}, {}, {}});
  for (std::size_t i = 0; i < g.count; ++i) c.push_back({g.quat(-3, 3), {}, {}, {}});
}

// Unit quaternions rounded to float (the bound of qc_matrix_from_quat is stated for them).
void makeUnitQuats(Gen& g, std::vector<Case>& c) {
  makeQuats(g, c);
  for (Case& k : c) k[0] = glm::vec4(glm::normalize(glm::dvec4(k[0])));
}

// The 12 sequences (6 Tait–Bryan, 6 proper Euler) in both kinds, as (axes..., intrinsic).
glm::vec4 sequence(std::size_t i) {
  static const int kSeq[12][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0},
                                  {0, 1, 0}, {0, 2, 0}, {1, 0, 1}, {1, 2, 1}, {2, 0, 2}, {2, 1, 2}};
  const int* s = kSeq[i % 12];
  return glm::vec4(s[0], s[1], s[2], (i / 12) % 2 == 0 ? 1.0f : 0.0f);
}

vkrot::ref::EulerSequence toSeq(const glm::vec4& s) {
  vkrot::ref::EulerSequence seq;
  seq.axes = {static_cast<int>(s.x), static_cast<int>(s.y), static_cast<int>(s.z)};
  seq.intrinsic = s.w != 0;
  return seq;
}

void makeMatrix(Gen& g, std::vector<Case>& c) {
  std::vector<Case> q;
  makeQuats(g, q);
  for (const Case& k : q) {
    const glm::dmat3 m = glm::mat3_cast(glm::normalize(glm::dquat(k[0].w, k[0].x, k[0].y, k[0].z)));
    // rows r(i, j) = m[j][i]
    c.push_back({glm::vec4(m[0][0], m[1][0], m[2][0], 0), glm::vec4(m[0][1], m[1][1], m[2][1], 0),
                 glm::vec4(m[0][2], m[1][2], m[2][2], 0), k[0]});
  }
}

LD length3(const glm::vec4& v) { return std::sqrt(static_cast<LD>(v.x) * v.x + static_cast<LD>(v.y) * v.y + static_cast<LD>(v.z) * v.z); }

Q positive(const Q& q) { return q.w < 0 ? ref::scale(q, -1) : q; }

std::vector<GlslTest> conversions() {
  return {
      {"qc_atan2", kStQcAtan2, "rad", 4 * 2.384185791015625e-7, "", 0, false,
       [](Gen& g, std::vector<Case>& c) {
         for (const float y : {0.0f, -0.0f, 1.0f, -1.0f})
           for (const float x : {0.0f, 1.0f, -1.0f}) c.push_back({{y, x, 0, 0}, {}, {}, {}});
         for (std::size_t i = 0; i < g.count; ++i) c.push_back({{g.magnitude(-6, 6), g.magnitude(-6, 6), 0, 0}, {}, {}, {}});
       },
       [](const Case& in, const glm::vec4* out, Errors& e) {
         // The library's convention: (-pi, pi], atan2(-0, x < 0) = pi.
         const LD y = in[0].x == 0 ? 0.0L : static_cast<LD>(in[0].x);
         const LD r = std::atan2(y, static_cast<LD>(in[0].y));
         e.add(ref::absError(&out[0].x, &r, 1, 1) * ref::kEps);
       }},
      {"qc_max_abs", kStQcMaxAbs, "mismatches", 0, "", 0, false, makeQuats,
       [](const Case& in, const glm::vec4* out, Errors& e) {
         e.e1 += out[0].x == std::max(std::abs(in[0].x), std::max(std::abs(in[0].y), std::abs(in[0].z))) ? 0 : 1;
       }},
      {"qc_length", kStQcLength, "eps|v|", 2, "", 0, false, makeQuats,
       [](const Case& in, const glm::vec4* out, Errors& e) {
         const LD r = length3(in[0]);
         e.add(ref::absError(&out[0].x, &r, 1, r));
       }},
      {"qc_matrix_from_quat", kStQcMatrixFromQuat, "eps", 5, "", 0, false, makeUnitQuats,
       [](const Case& in, const glm::vec4* out, Errors& e) {
         const Q q = ref::unit(ref::widen(in[0]));
         const LD x = q.x, y = q.y, z = q.z, w = q.w;
         const LD r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                             {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                             {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
         for (int row = 0; row < 3; ++row) e.add(ref::absError(ref::floats(out[row]), r[row], 3, 1));
       }},
      {"qc_quat_from_matrix", kStQcQuatFromMatrix, "rad", 1.2e-6, "", 0, false, makeMatrix,
       [](const Case& in, const glm::vec4* out, Errors& e) {
         e.add(static_cast<double>(ref::rotationAngle(ref::widen(out[0]), ref::widen(in[3]))));
       }},
      {"qc_rotvec_from_quat", kStQcRotvecFromQuat, "eps max(1,angle)", 4, "", 0, false, makeQuats,
       [](const Case& in, const glm::vec4* out, Errors& e) {
         const Q q = positive(ref::unit(ref::widen(in[0])));
         const LD s = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z), angle = 2 * std::atan2(s, q.w);
         const LD k = s > 0 ? angle / s : 2 / q.w;
         const LD r[3] = {q.x * k, q.y * k, q.z * k};
         e.add(ref::absError(ref::floats(out[0]), r, 3, std::max<LD>(1, angle)));
       }},
      {"qc_quat_from_rotvec", kStQcQuatFromRotvec, "rad", 1.2e-6, "", 0, false,
       [](Gen& g, std::vector<Case>& c) {
         for (const glm::vec3 r : {glm::vec3(0), glm::vec3(1e-8f, 0, 0), glm::vec3(0, 0, 3.1415927f), glm::vec3(0, 6.2831855f, 0)})
           c.push_back({glm::vec4(r, 0), {}, {}, {}});
         for (std::size_t i = 0; i < g.count; ++i) c.push_back({glm::vec4(g.vec(-4, std::log10(2 * M_PI)), 0), {}, {}, {}});
       },
       [](const Case& in, const glm::vec4* out, Errors& e) {
         const LD n = length3(in[0]), h = n / 2, k = n == 0 ? 0.5L : std::sin(h) / n;
         e.add(static_cast<double>(ref::rotationAngle(ref::widen(out[0]), Q{in[0].x * k, in[0].y * k, in[0].z * k, std::cos(h)})));
       }},
      {"qc_axis_angle_from_quat", kStQcAxisAngleFromQuat, "rad", 3 * ref::kEps * M_PI, "eps/sin(angle/2)", 2, false, makeQuats,
       [](const Case& in, const glm::vec4* out, Errors& e) {
         const Q q = positive(ref::unit(ref::widen(in[0])));
         const LD s = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z), angle = 2 * std::atan2(s, q.w);
         const LD ra = angle;
         e.add(ref::absError(&out[0].w, &ra, 1, 1) * ref::kEps);
         if (s > 0) {
           const LD axis[3] = {q.x / s, q.y / s, q.z / s};
           e.add2(ref::absError(ref::floats(out[0]), axis, 3, 1) * static_cast<double>(s));
         }
       }},
      {"qc_elementary", kStQcElementary, "eps", 2, "", 0, false,
       [](Gen& g, std::vector<Case>& c) {
         for (std::size_t i = 0; i < g.count; ++i) c.push_back({{static_cast<float>(i % 3), static_cast<float>(g.uniform(-2 * M_PI, 2 * M_PI)), 0, 0}, {}, {}, {}});
       },
       [](const Case& in, const glm::vec4* out, Errors& e) {
         LD r[4] = {0, 0, 0, std::cos(static_cast<LD>(in[0].y) / 2)};
         r[static_cast<int>(in[0].x)] = std::sin(static_cast<LD>(in[0].y) / 2);
         e.add(ref::absError(ref::floats(out[0]), r, 4, 1));
       }},
      {"qc_quat_from_euler", kStQcQuatFromEuler, "rad", 6e-7, "", 0, false,
       [](Gen& g, std::vector<Case>& c) {
         for (std::size_t i = 0; i < g.count; ++i) {
           const auto a = [&] { return static_cast<float>(g.uniform(-2 * M_PI, 2 * M_PI)); };
           c.push_back({{a(), a(), a(), 0}, sequence(i), {}, {}});
         }
       },
       [](const Case& in, const glm::vec4* out, Errors& e) {
         const glm::dquat r = vkrot::ref::fromEuler<double>(toSeq(in[1]), glm::dvec3(in[0]));
         e.add(static_cast<double>(ref::rotationAngle(ref::widen(out[0]), unitFromDouble(r))));
       }},
      {"qc_euler_from_quat", kStQcEulerFromQuat, "rad", 1.5e-6, "", 0, false,
       [](Gen& g, std::vector<Case>& c) {
         for (std::size_t i = 0; i < 24; ++i) {  // gimbal lock in every sequence
           const glm::vec4 s = sequence(i);
           const bool proper = s.x == s.z;
           for (const double middle : {proper ? 0.0 : M_PI / 2, proper ? M_PI : -M_PI / 2}) {
             const glm::dquat q = vkrot::ref::fromEuler<double>(toSeq(s), glm::dvec3(0.3, middle, -0.7));
             c.push_back({glm::vec4(q.x, q.y, q.z, q.w), s, {}, {}});
           }
         }
         for (std::size_t i = 0; i < g.count; ++i) c.push_back({g.quat(-2, 2), sequence(i), {}, {}});
       },
       [](const Case& in, const glm::vec4* out, Errors& e) {
         const glm::dquat back = vkrot::ref::fromEuler<double>(toSeq(in[1]), glm::dvec3(out[0]));
         e.add(static_cast<double>(ref::rotationAngle(unitFromDouble(back), ref::widen(in[0]))));
       }},
      {"qc_angle_between", kStQcAngleBetween, "eps", 8, "", 0, false,
       [](Gen& g, std::vector<Case>& c) {
         for (std::size_t i = 0; i < g.count; ++i) {
           const glm::vec4 a = g.quat(-2, 2);
           c.push_back({a, i % 3 == 0 ? -a : i % 3 == 1 ? g.quat(-2, 2) : glm::vec4(glm::normalize(glm::dvec4(a) + 1e-5 * glm::dvec4(g.unitQuat()))), {}, {}});
         }
       },
       [](const Case& in, const glm::vec4* out, Errors& e) {
         const LD r = ref::rotationAngle(ref::widen(in[0]), ref::widen(in[1]));
         e.add(ref::absError(&out[0].x, &r, 1, 1));
       }},
      {"qc_rotation_between", kStQcRotationBetween, "abs", 1e-6, "", 0, false,
       [](Gen& g, std::vector<Case>& c) {
         for (std::size_t i = 0; i < g.count + 3; ++i) {
           const glm::vec3 u = g.vec(-3, 3);
           const glm::vec3 v = i == 0 ? u * 2.0f : i == 1 ? -u : i == 2 ? glm::vec3(-u.x, -u.y, -u.z * (1 + 1e-7f)) : g.vec(-3, 3);
           c.push_back({glm::vec4(u, 0), glm::vec4(v, 0), {}, {}});
         }
       },
       [](const Case& in, const glm::vec4* out, Errors& e) {
         const LD nu = length3(in[0]), nv = length3(in[1]);
         const std::array<LD, 3> ru = ref::rotate(ref::unit(ref::widen(out[0])), {in[0].x / nu, in[0].y / nu, in[0].z / nu});
         const LD d[3] = {ru[0] - in[1].x / nv, ru[1] - in[1].y / nv, ru[2] - in[1].z / nv};
         if (!std::isfinite(static_cast<double>(d[0] + d[1] + d[2]))) e.add(INFINITY);
         else e.add(static_cast<double>(std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])));
       }},
  };
}

std::vector<GlslTest> keyframes() {
  return {
      {"quat_keyframe_before", kStKeyframeBefore, "mismatches", 0, "", 0, false,
       [](Gen& g, std::vector<Case>& c) {
         for (std::size_t i = 0; i < g.count; ++i) {
           const double t = g.uniform(-100, 100);
           const float hi = static_cast<float>(t), lo = static_cast<float>(t - hi);
           const float q = i % 3 == 0 ? hi : static_cast<float>(g.uniform(-100, 100));
           c.push_back({{hi, lo, q, 0}, {}, {}, {}});
         }
       },
       [](const Case& in, const glm::vec4* out, Errors& e) {
         const bool before = static_cast<double>(in[0].x) + in[0].y < in[0].z;
         e.e1 += (out[0].x != 0) == before ? 0 : 1;
       }},
      {"quat_keyframe_segment", kStKeyframeSegment, "mismatches", 0, "", 0, false,
       [](Gen& g, std::vector<Case>& c) {
         for (std::size_t i = 0; i < g.count; ++i) {
           const float t = i % 5 == 0 ? static_cast<float>((i / 5) % 37) * 0.37f : static_cast<float>(g.uniform(-1, 14));
           c.push_back({{t, 0, 0, 0}, {}, {}, {}});
         }
       },
       [](const Case& in, const glm::vec4* out, Errors& e) {
         std::uint32_t want = 0;
         for (std::uint32_t k = 0; k + 1 < kSelftestKeyCount; ++k) {
           if (selftestKeyTime(k) < in[0].x) want = k;
         }
         e.e1 += out[0].x == static_cast<float>(want) ? 0 : 1;
       }},
      {"quat_keyframe_fraction", kStKeyframeFraction, "eps max(|u|,1)", 1.5, "", 0, false,
       [](Gen& g, std::vector<Case>& c) {
         for (std::size_t i = 0; i < g.count; ++i) {
           const double t0 = g.uniform(-1e4, 1e4), dt = std::pow(10.0, g.uniform(-3, 2));
           const float t0f = static_cast<float>(t0);
           const float t = static_cast<float>(t0 + g.uniform(-0.5, 1.5) * dt);
           c.push_back({{t, t0f, static_cast<float>(1 / dt), static_cast<float>((t0f - t0) / dt)}, {}, {}, {}});
         }
       },
       [](const Case& in, const glm::vec4* out, Errors& e) {
         // The exact value of the formula on the float inputs.
         const LD u = (static_cast<LD>(in[0].x) - in[0].y) * in[0].z + in[0].w;
         e.add(ref::absError(&out[0].x, &u, 1, std::max<LD>(1, std::abs(u))));
       }},
  };
}

}  // namespace

double selftestKeyTime(std::uint32_t k) { return 0.37 * k + 1e-9 * (k % 3); }

std::vector<GlslTest> convertTests() {
  std::vector<GlslTest> all = conversions();
  for (GlslTest& t : keyframes()) all.push_back(t);
  return all;
}

}  // namespace vkrot::selftest
