// The Engine kernels under test: the point kernels (rotate, Rodrigues, rigid transform,
// de-skew) and the quaternion ones (slerp, compose), each through the public API.
#include "selftest/kernel_cases.hpp"

#include <chrono>
#include <cmath>
#include <functional>
#include <random>

#include "selftest/glsl_cases.hpp"
#include "vkrot/bounds.hpp"

namespace vkrot::selftest {
namespace {

using ref::LD;
using ref::Q;

struct Data {
  Gen gen;
  std::vector<glm::vec3> points;
  std::vector<glm::quat> qa, qb;
  std::vector<float> t;
};

glm::quat toQuat(const glm::vec4& v) { return vkrot::ref::quatFromXyzw(v.x, v.y, v.z, v.w); }
std::array<LD, 3> widenP(const glm::vec3& p) { return {p.x, p.y, p.z}; }
LD len(const std::array<LD, 3>& p) { return std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]); }
LD dist(const glm::vec3& g, const std::array<LD, 3>& r) {
  if (!std::isfinite(g.x + g.y + g.z)) return INFINITY;
  const LD d[3] = {g.x - r[0], g.y - r[1], g.z - r[2]};
  return len({d[0], d[1], d[2]});
}

Data makeData(bool quick, std::uint64_t seed) {
  Data d{Gen{std::mt19937_64(seed), quick ? std::size_t(8192) : std::size_t(1) << 20}, {}, {}, {}, {}};
  d.points = {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}, {1e-30f, 0, 0}, {4e6f, -3e6f, 1e3f}};
  for (std::size_t i = 0; i < d.gen.count; ++i) d.points.push_back(d.gen.vec(-6, 6));
  for (std::size_t i = 0; i < d.points.size(); ++i) {
    d.qa.push_back(toQuat(d.gen.quat(-3, 3)));
    glm::vec4 b = d.gen.unitQuat();
    if (i % 5 == 0) b = glm::vec4(glm::normalize(glm::dvec4(d.qa.back().x, d.qa.back().y, d.qa.back().z, d.qa.back().w) + 1e-4 * glm::dvec4(b)));
    if (i % 7 == 0) b = -b;
    d.qb.push_back(toQuat(b));
    d.t.push_back(static_cast<float>(d.gen.uniform(-0.5, 1.5)));
  }
  return d;
}

Row timed(const char* name, const char* unit, double bound, std::size_t n, const std::function<void()>& call) {
  return timedRow(name, unit, bound, n, call);
}

void note(Row& row, LD e) {
  const double x = std::isnan(static_cast<double>(e)) ? INFINITY : static_cast<double>(e);
  row.maxError = std::max(row.maxError, x);
  if (std::isinf(x)) row.nonFinite = true;
}

// A slerp result: sphere angle to the exact slerp, and | |q| - 1 | in eps.
void noteSlerp(Row& row, const glm::quat& g, const Q& a, Q b, LD t, bool shortest) {
  if (shortest && ref::dot(a, b) < 0) b = ref::scale(b, -1);
  const Q gq = ref::widen(g);
  note(row, ref::sphereAngle(gq, ref::slerp(a, b, t)));
  row.maxError2 = std::max(row.maxError2, static_cast<double>(std::abs(ref::norm(gq) - 1) / ref::kEps));
}

std::vector<Row> pointRows(Engine& engine, Data& d) {
  std::vector<Row> rows;
  const std::size_t n = d.points.size();
  std::vector<glm::vec3> out(n);
  const glm::quat q = toQuat(d.gen.quat(-1, 1));
  Row r = timed("rotate_quat", "eps|p|", bounds::kRotateEps, n, [&] { engine.rotate(q, d.points, out); });
  const Q qd = ref::unit(ref::widen(q));
  for (std::size_t i = 0; i < n; ++i) note(r, dist(out[i], ref::rotate(qd, widenP(d.points[i]))) / (ref::kEps * len(widenP(d.points[i])) + 1e-300L));
  rows.push_back(r);

  r = timed("rotate_quat_each", "eps|p|", bounds::kRotateEps, n, [&] { engine.rotate(d.qa, d.points, out); });
  for (std::size_t i = 0; i < n; ++i) note(r, dist(out[i], ref::rotate(ref::unit(ref::widen(d.qa[i])), widenP(d.points[i]))) / (ref::kEps * len(widenP(d.points[i])) + 1e-300L));
  rows.push_back(r);

  const glm::dvec3 axis(0.3, -0.5, 0.8);
  const double angle = 2.1;
  r = timed("rotate_axis_angle", "eps|p|", bounds::kRotateEps, n, [&] { engine.rotateAxisAngle(axis, angle, d.points, out); });
  const LD an = std::sqrt(0.3L * 0.3L + 0.25L + 0.64L);
  const Q qa{0.3L / an * std::sin(1.05L), -0.5L / an * std::sin(1.05L), 0.8L / an * std::sin(1.05L), std::cos(1.05L)};
  for (std::size_t i = 0; i < n; ++i) note(r, dist(out[i], ref::rotate(qa, widenP(d.points[i]))) / (ref::kEps * len(widenP(d.points[i])) + 1e-300L));
  rows.push_back(r);

  std::vector<glm::vec4> aa(n);
  for (std::size_t i = 0; i < n; ++i) aa[i] = glm::vec4(d.gen.vec(-3, 3), static_cast<float>(d.gen.uniform(-M_PI, M_PI)));
  r = timed("rotate_axis_angle_each", "eps|p|", bounds::kRotateEps, n, [&] { engine.rotateAxisAngle(aa, d.points, out); });
  for (std::size_t i = 0; i < n; ++i) {
    const Q ax{aa[i].x, aa[i].y, aa[i].z, 0};
    const LD m = ref::norm(ax), h = static_cast<LD>(aa[i].w) / 2;
    const Q qi{ax.x / m * std::sin(h), ax.y / m * std::sin(h), ax.z / m * std::sin(h), std::cos(h)};
    note(r, dist(out[i], ref::rotate(qi, widenP(d.points[i]))) / (ref::kEps * len(widenP(d.points[i])) + 1e-300L));
  }
  rows.push_back(r);

  const Pose pose = Pose::fromRotation(glm::dquat(0.9, 0.1, -0.3, 0.2), glm::dvec3(12.5, -3.25, 1e3));
  r = timed("transform_rigid", "x bound", 1, n, [&] { engine.transform(pose, d.points, out); });
  const Q pq = ref::widen(pose.rotation);
  const std::array<LD, 3> tt{pose.translation.x, pose.translation.y, pose.translation.z};
  for (std::size_t i = 0; i < n; ++i) {
    std::array<LD, 3> e = ref::rotate(pq, widenP(d.points[i]));
    for (int k = 0; k < 3; ++k) e[k] += tt[k];
    note(r, dist(out[i], e) / (ref::kEps * (bounds::kRotateEps * len(widenP(d.points[i])) + bounds::kRigidTranslationEps * len(tt))));
  }
  rows.push_back(r);

  const Pose end = Pose::fromRotation(glm::dquat(0.8, -0.2, 0.4, 0.1), glm::dvec3(14.0, -2.0, 1e3 + 0.5));
  r = timed("deskew", "x bound", 1, n, [&] { engine.transformInterpolated(pose, end, d.t, d.points, out); });
  for (std::size_t i = 0; i < n; ++i) {
    const LD tau = d.t[i];
    const Q rq = ref::slerp(pq, [&] { Q b = ref::widen(end.rotation); return ref::dot(pq, b) < 0 ? ref::scale(b, -1) : b; }(), tau);
    std::array<LD, 3> e = ref::rotate(ref::unit(rq), widenP(d.points[i]));
    const std::array<LD, 3> dt{end.translation.x - tt[0], end.translation.y - tt[1], end.translation.z - tt[2]};
    for (int k = 0; k < 3; ++k) e[k] += tt[k] + tau * dt[k];
    const LD b = (bounds::kDeskewRotation + (bounds::kRotateEps + 0.5) * ref::kEps) * len(widenP(d.points[i])) +
                 1.5 * ref::kEps * len(tt) + 2 * ref::kEps * std::abs(tau) * len(dt);
    note(r, dist(out[i], e) / b);
  }
  rows.push_back(r);
  return rows;
}

std::vector<Row> quatRows(Engine& engine, Data& d) {
  std::vector<Row> rows;
  const std::size_t n = d.qa.size();
  std::vector<glm::quat> out(n);
  Row r = timed("slerp_each", "rad", bounds::kSlerpAngle, n, [&] { engine.slerp(d.qa, d.qb, d.t, out); });
  r.unit2 = "eps";
  r.bound2 = bounds::kSlerpNormEps;
  for (std::size_t i = 0; i < n; ++i) noteSlerp(r, out[i], ref::unit(ref::widen(d.qa[i])), ref::unit(ref::widen(d.qb[i])), d.t[i], true);
  rows.push_back(r);

  const glm::quat q0 = d.qa[1], q1 = d.qb[1];
  r = timed("slerp_arc", "rad", bounds::kSlerpAngle, n, [&] { engine.slerp(q0, q1, d.t, out); });
  r.unit2 = "eps";
  r.bound2 = bounds::kSlerpNormEps;
  for (std::size_t i = 0; i < n; ++i) noteSlerp(r, out[i], ref::unit(ref::widen(q0)), ref::unit(ref::widen(q1)), d.t[i], true);
  rows.push_back(r);

  r = timed("compose_each", "eps|a||b|", 4, n, [&] { engine.compose(d.qa, d.qb, out); });
  for (std::size_t i = 0; i < n; ++i) {
    const Q e = ref::mul(ref::widen(d.qa[i]), ref::widen(d.qb[i]));
    const LD want[4] = {e.x, e.y, e.z, e.w};
    note(r, ref::absError(&out[i].x, want, 4, ref::norm(ref::widen(d.qa[i])) * ref::norm(ref::widen(d.qb[i]))));
  }
  rows.push_back(r);

  const glm::quat b = d.qb[2];
  r = timed("compose_right", "eps|a||b|", 4, n, [&] { engine.compose(d.qa, b, out); });
  for (std::size_t i = 0; i < n; ++i) {
    const Q e = ref::mul(ref::widen(d.qa[i]), ref::widen(b));
    const LD want[4] = {e.x, e.y, e.z, e.w};
    note(r, ref::absError(&out[i].x, want, 4, ref::norm(ref::widen(d.qa[i])) * ref::norm(ref::widen(b))));
  }
  rows.push_back(r);
  return rows;
}

}  // namespace

Row timedRow(const char* name, const char* unit, double bound, std::size_t cases, const std::function<void()>& call) {
  Row row;
  row.group = "kernel";
  row.name = name;
  row.unit = unit;
  row.bound = bound;
  row.cases = cases;
  call();
  row.seconds = INFINITY;
  for (int round = 0; round < 3; ++round) {
    const auto start = std::chrono::steady_clock::now();
    call();
    row.seconds = std::min(row.seconds, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  return row;
}

std::vector<Row> kernelRows(Engine& engine, bool quick) {
  Data d = makeData(quick, 0x6b65726e656cull);
  std::vector<Row> rows = pointRows(engine, d);
  for (Row& r : quatRows(engine, d)) rows.push_back(std::move(r));
  for (Row& r : mathsKernelRows(engine, quick)) rows.push_back(std::move(r));
  return rows;
}

}  // namespace vkrot::selftest
