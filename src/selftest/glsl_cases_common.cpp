// Gen's generators and the long-double helpers the GLSL cases share.
#include <cmath>

#include "selftest/glsl_cases.hpp"

namespace vkrot::selftest {

float Gen::magnitude(double lo, double hi, bool sign) {
  const double m = std::pow(10.0, uniform(lo, hi));
  return static_cast<float>(sign && uniform(0, 1) < 0.5 ? -m : m);
}

glm::vec4 Gen::unitQuat() {
  double c[4];
  double n2 = 0;
  for (double& x : c) {
    x = normal();
    n2 += x * x;
  }
  const double n = std::sqrt(n2);
  return glm::vec4(c[0] / n, c[1] / n, c[2] / n, c[3] / n);
}

glm::vec4 Gen::quat(double lo, double hi) {
  const glm::vec4 u = unitQuat();
  const float m = magnitude(lo, hi, false);
  return u * m;
}

glm::vec3 Gen::vec(double lo, double hi) {
  const glm::vec4 u = unitQuat();
  const double n = std::sqrt(double(u.x) * u.x + double(u.y) * u.y + double(u.z) * u.z);
  const double m = magnitude(lo, hi, false);
  return glm::vec3(u.x / n * m, u.y / n * m, u.z / n * m);
}

namespace ref {

LD sphereAngle(const Q& a, const Q& b) {
  const Q ua = unit(a), ub = unit(b);
  const Q d{ua.x - ub.x, ua.y - ub.y, ua.z - ub.z, ua.w - ub.w};
  const Q s{ua.x + ub.x, ua.y + ub.y, ua.z + ub.z, ua.w + ub.w};
  return 2 * std::atan2(norm(d), norm(s));
}

LD rotationAngle(const Q& a, const Q& b) {
  const LD s = sphereAngle(a, b);
  return 2 * std::min(s, static_cast<LD>(M_PIl) - s);
}

Q slerp(const Q& a, const Q& b, LD t) {
  const LD omega = sphereAngle(a, b);
  if (omega == 0) return a;
  const LD w0 = std::sin((1 - t) * omega) / std::sin(omega);
  const LD w1 = std::sin(t * omega) / std::sin(omega);
  return {w0 * a.x + w1 * b.x, w0 * a.y + w1 * b.y, w0 * a.z + w1 * b.z, w0 * a.w + w1 * b.w};
}

std::array<LD, 3> rotate(const Q& q, const std::array<LD, 3>& p) {
  const Q v{p[0], p[1], p[2], 0};
  const Q r = mul(mul(q, v), Q{-q.x, -q.y, -q.z, q.w});
  return {r.x, r.y, r.z};
}

double absError(const float* g, const LD* r, int n, LD scale) {
  LD e = 0;
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(g[i]) && std::isfinite(r[i])) return INFINITY;
    if (std::isfinite(r[i])) e = std::max(e, std::abs(static_cast<LD>(g[i]) - r[i]));
  }
  if (scale == 0) return e == 0 ? 0.0 : INFINITY;
  return static_cast<double>(e / (static_cast<LD>(kEps) * scale));
}

double ulpError(float g, LD r) {
  if (!std::isfinite(g)) return INFINITY;
  if (r == 0) return g == 0 ? 0.0 : INFINITY;
  const LD ulp = std::ldexp(static_cast<LD>(1), std::ilogb(static_cast<float>(r)) - 23);
  return static_cast<double>(std::abs(static_cast<LD>(g) - r) / ulp);
}

}  // namespace ref
}  // namespace vkrot::selftest
