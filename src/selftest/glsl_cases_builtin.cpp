// Cases of the driver builtins the library relies on (sin, cos, sqrt, inversesqrt, fma) and, for
// information, the two it avoids (acos, atan2). The bounds are what the library's own bounds
// assume of the driver.
#include <cmath>

#include "selftest/glsl_cases.hpp"
#include "selftest_interface.h"

namespace vkrot::selftest {
namespace {

using namespace selftest::iface;
using ref::LD;

void makeAngles(Gen& g, std::vector<Case>& c) {
  for (const float x : {0.0f, 1e-7f, 3.1415927f, -3.1415927f, 6.2831855f, 1.5707964f})
    c.push_back({{x, 0, 0, 0}, {}, {}, {}});
  for (std::size_t i = 0; i < g.count; ++i) c.push_back({{static_cast<float>(g.uniform(-2 * M_PI, 2 * M_PI)), 0, 0, 0}, {}, {}, {}});
}

void makePositive(Gen& g, std::vector<Case>& c) {
  for (const float x : {1.0f, 4.0f, 2.0f, 1e-30f, 1e30f}) c.push_back({{x, 0, 0, 0}, {}, {}, {}});
  for (std::size_t i = 0; i < g.count; ++i) c.push_back({{g.magnitude(-30, 30, false), 0, 0, 0}, {}, {}, {}});
}

void makeUnitInterval(Gen& g, std::vector<Case>& c) {
  for (const float x : {1.0f, -1.0f, 0.0f, 0.99999994f, 0.5f}) c.push_back({{x, 0, 0, 0}, {}, {}, {}});
  for (std::size_t i = 0; i < g.count; ++i) c.push_back({{static_cast<float>(g.uniform(-1, 1)), 0, 0, 0}, {}, {}, {}});
}

double absErr(float got, LD want) { return ref::absError(&got, &want, 1, 1); }

}  // namespace

std::vector<GlslTest> builtinTests() {
  std::vector<GlslTest> t = {
      {"sin", kStSin, "eps", 1, "", 0, false, makeAngles,
       [](const Case& in, const glm::vec4* out, Errors& e) { e.add(absErr(out[0].x, std::sin(static_cast<LD>(in[0].x)))); }},
      {"cos", kStCos, "eps", 1, "", 0, false, makeAngles,
       [](const Case& in, const glm::vec4* out, Errors& e) { e.add(absErr(out[0].x, std::cos(static_cast<LD>(in[0].x)))); }},
      {"sqrt", kStSqrt, "ulp", 3, "", 0, false, makePositive,
       [](const Case& in, const glm::vec4* out, Errors& e) { e.add(ref::ulpError(out[0].x, std::sqrt(static_cast<LD>(in[0].x)))); }},
      {"inversesqrt", kStInverseSqrt, "ulp", 2, "", 0, false, makePositive,
       [](const Case& in, const glm::vec4* out, Errors& e) { e.add(ref::ulpError(out[0].x, 1 / std::sqrt(static_cast<LD>(in[0].x)))); }},
      {"fma", kStFma, "eps(|ab|+|c|)", 1, "", 0, false,
       [](Gen& g, std::vector<Case>& c) {
         for (std::size_t i = 0; i < g.count; ++i) {
           const float a = g.magnitude(-3, 3), b = g.magnitude(-3, 3);
           const float cc = i % 2 == 0 ? -a * b * static_cast<float>(1 + g.uniform(-1e-6, 1e-6)) : g.magnitude(-3, 3);
           c.push_back({{a, b, cc, 0}, {}, {}, {}});
         }
       },
       [](const Case& in, const glm::vec4* out, Errors& e) {
         const LD ab = static_cast<LD>(in[0].x) * in[0].y, r = ab + in[0].z;
         e.add(ref::absError(&out[0].x, &r, 1, std::abs(ab) + std::abs(static_cast<LD>(in[0].z))));
       }},
      {"acos", kStAcos, "rad", 0, "", 0, true, makeUnitInterval,
       [](const Case& in, const glm::vec4* out, Errors& e) { e.add(absErr(out[0].x, std::acos(static_cast<LD>(in[0].x))) * ref::kEps); }},
      {"atan2", kStAtan2, "rad", 0, "", 0, true,
       [](Gen& g, std::vector<Case>& c) {
         for (std::size_t i = 0; i < g.count; ++i) c.push_back({{g.magnitude(-6, 6), g.magnitude(-6, 6), 0, 0}, {}, {}, {}});
       },
       [](const Case& in, const glm::vec4* out, Errors& e) {
         e.add(absErr(out[0].x, std::atan2(static_cast<LD>(in[0].x), static_cast<LD>(in[0].y))) * ref::kEps);
       }},
  };
  for (GlslTest& x : t) x.builtin = true;
  return t;
}

}  // namespace vkrot::selftest
