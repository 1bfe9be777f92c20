// The Engine's rotation-maths kernels under test: conversions (convert_rotation), element-wise
// operations (quat_pair), keyframe slerp and de-skew along keyframes, the reductions.
#include <chrono>
#include <cmath>
#include <functional>
#include <random>

#include "selftest/glsl_cases.hpp"
#include "selftest/kernel_cases.hpp"
#include "vkrot/bounds.hpp"
#include "vkrot/reference_reduce.hpp"

namespace vkrot::selftest {
namespace {

using ref::LD;
using ref::Q;

Row row(const char* name, const char* unit, double bound, std::size_t n, const std::function<void()>& call) {
  return timedRow(name, unit, bound, n, call);
}

void note(Row& r, double e) {
  if (std::isnan(e) || std::isinf(e)) {
    r.maxError = INFINITY;
    r.nonFinite = true;
  } else {
    r.maxError = std::max(r.maxError, e);
  }
}


void conversions(Engine& engine, Gen& g, std::vector<Row>& rows) {
  const std::size_t n = g.count;
  std::vector<glm::quat> q(n), unit(n);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::vec4 v = g.quat(-2, 2), u = g.unitQuat();
    q[i] = vkrot::ref::quatFromXyzw(v.x, v.y, v.z, v.w);
    unit[i] = vkrot::ref::quatFromXyzw(u.x, u.y, u.z, u.w);
  }
  const std::span<const float> qf(&q[0].x, 4 * n), uf(&unit[0].x, 4 * n);
  std::vector<float> m(9 * n), back(4 * n), euler(3 * n);
  RotationLayout quat, matrix, eul;
  matrix.format = RotationFormat::Matrix;
  eul.format = RotationFormat::Euler;
  // Unit quaternions rounded to float: a quaternion far from unit length adds its normalisation's
  // error (up to 5.3 eps measured on the CPU reference, 5.6 on lavapipe, beyond the 5 eps stated).
  Row r = row("convert_rotation.to_matrix", "eps", 5, n, [&] { engine.convert(quat, uf, matrix, m); });
  for (std::size_t i = 0; i < n; ++i) {
    const Q u = ref::unit(ref::widen(unit[i]));
    const LD x = u.x, y = u.y, z = u.z, w = u.w;
    const LD e[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                     2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                     2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)};
    note(r, ref::absError(&m[9 * i], e, 9, 1));
  }
  rows.push_back(r);
  r = row("convert_rotation.from_matrix", "rad", 1.2e-6, n, [&] { engine.convert(matrix, m, quat, back); });
  for (std::size_t i = 0; i < n; ++i) {
    note(r, static_cast<double>(ref::rotationAngle(Q{back[4 * i], back[4 * i + 1], back[4 * i + 2], back[4 * i + 3]}, ref::widen(unit[i]))));
  }
  rows.push_back(r);
  r = row("convert_rotation.to_euler", "rad", 1.5e-6, n, [&] { engine.convert(quat, qf, eul, euler); });
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dquat e = vkrot::ref::fromEuler<double>(eul.sequence, glm::dvec3(euler[3 * i], euler[3 * i + 1], euler[3 * i + 2]));
    note(r, static_cast<double>(ref::rotationAngle(ref::widen(e), ref::widen(q[i]))));
  }
  rows.push_back(r);

  std::vector<glm::quat> out(n), other(n);
  for (glm::quat& x : other) {
    const glm::vec4 v = g.quat(-2, 2);
    x = vkrot::ref::quatFromXyzw(v.x, v.y, v.z, v.w);
  }
  r = row("quat_pair.normalize", "eps", 2, n, [&] { engine.normalize(q, out); });
  for (std::size_t i = 0; i < n; ++i) {
    const Q u = ref::unit(ref::widen(q[i]));
    const LD e[4] = {u.x, u.y, u.z, u.w};
    note(r, ref::absError(&out[i].x, e, 4, 1));
  }
  rows.push_back(r);
  r = row("quat_pair.inverse", "eps/|q|", 3, n, [&] { engine.inverse(q, out); });
  for (std::size_t i = 0; i < n; ++i) {
    const Q a = ref::widen(q[i]);
    const LD n2 = ref::dot(a, a), e[4] = {-a.x / n2, -a.y / n2, -a.z / n2, a.w / n2};
    note(r, ref::absError(&out[i].x, e, 4, 1 / std::sqrt(n2)));
  }
  rows.push_back(r);
  std::vector<float> angles(n);
  r = row("quat_pair.angle_between", "eps", 8, n, [&] { engine.angleBetween(q, other, angles); });
  for (std::size_t i = 0; i < n; ++i) {
    const LD e = ref::rotationAngle(ref::widen(q[i]), ref::widen(other[i]));
    note(r, ref::absError(&angles[i], &e, 1, 1));
  }
  rows.push_back(r);
  std::vector<glm::vec3> u(n), v(n);
  for (std::size_t i = 0; i < n; ++i) {
    u[i] = g.vec(-3, 3);
    v[i] = i % 50 == 0 ? -u[i] : g.vec(-3, 3);
  }
  r = row("quat_pair.rotation_between", "abs", 1e-6, n, [&] { engine.rotationBetween(u, v, out); });
  for (std::size_t i = 0; i < n; ++i) {
    const LD nu = std::sqrt(LD(u[i].x) * u[i].x + LD(u[i].y) * u[i].y + LD(u[i].z) * u[i].z);
    const LD nv = std::sqrt(LD(v[i].x) * v[i].x + LD(v[i].y) * v[i].y + LD(v[i].z) * v[i].z);
    const std::array<LD, 3> ru = ref::rotate(ref::unit(ref::widen(out[i])), {u[i].x / nu, u[i].y / nu, u[i].z / nu});
    const LD d[3] = {ru[0] - v[i].x / nv, ru[1] - v[i].y / nv, ru[2] - v[i].z / nv};
    note(r, static_cast<double>(std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])));
  }
  rows.push_back(r);
}

// The keyframe slerp of the double keyframes at time t, in long double.
Q keyframeAt(const std::vector<double>& times, const std::vector<glm::dquat>& keys, LD t, std::size_t& segment) {
  std::size_t s = 0;
  while (s + 2 < times.size() && times[s + 1] < t) ++s;
  segment = s;
  const Q a = ref::unit(ref::widen(keys[s]));
  Q b = ref::unit(ref::widen(keys[s + 1]));
  if (ref::dot(a, b) < 0) b = ref::scale(b, -1);
  return ref::slerp(a, b, (t - times[s]) / (times[s + 1] - times[s]));
}

void trajectories(Engine& engine, Gen& g, std::vector<Row>& rows) {
  std::vector<double> times;
  std::vector<glm::dquat> keys;
  std::vector<Pose> poses;
  for (int k = 0; k < 40; ++k) {
    times.push_back(0.25 * k + 0.01 * (k % 3));
    const glm::vec4 q = g.unitQuat();
    keys.push_back(vkrot::ref::quatFromXyzw<double>(q.x, q.y, q.z, q.w));
    poses.push_back(Pose::fromRotation(keys.back(), glm::dvec3(g.vec(-1, 2))));
  }
  const std::size_t n = g.count;
  std::vector<float> t(n);
  for (float& x : t) x = static_cast<float>(g.uniform(times.front(), times.back()));
  std::vector<glm::quat> out(n);
  Row r = row("keyframe_slerp", "rad", 8e-7, n, [&] { engine.slerpKeyframes(times, keys, t, out); });
  r.unit2 = "eps";
  r.bound2 = bounds::kSlerpNormEps;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t s = 0;
    const Q e = keyframeAt(times, keys, t[i], s);
    note(r, static_cast<double>(ref::sphereAngle(ref::widen(out[i]), e)));
    r.maxError2 = std::max(r.maxError2, static_cast<double>(std::abs(ref::norm(ref::widen(out[i])) - 1) / ref::kEps));
  }
  rows.push_back(r);

  std::vector<glm::vec3> p(n), moved(n);
  for (glm::vec3& x : p) x = g.vec(-3, 2);
  r = row("deskew_keyframes", "x bound", 1, n, [&] { engine.transformInterpolated(times, poses, t, p, moved); });
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t s = 0;
    const Q e = keyframeAt(times, keys, t[i], s);
    const LD u = (t[i] - times[s]) / (times[s + 1] - times[s]);
    std::array<LD, 3> want = ref::rotate(ref::unit(e), {p[i].x, p[i].y, p[i].z});
    const glm::dvec3 t0 = poses[s].translation, dt = poses[s + 1].translation - t0;
    for (int k = 0; k < 3; ++k) want[k] += t0[k] + u * dt[k];
    const LD d[3] = {moved[i].x - want[0], moved[i].y - want[1], moved[i].z - want[2]};
    const double bound = (1.6e-6 + 8.5 * ref::kEps) * glm::length(glm::dvec3(p[i])) + 1.5 * ref::kEps * glm::length(t0) +
                         2 * ref::kEps * glm::length(dt);
    note(r, static_cast<double>(std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])) / bound);
  }
  rows.push_back(r);
}

void reductions(Engine& engine, Gen& g, std::vector<Row>& rows) {
  const std::size_t n = g.count;
  // Well-clustered quaternions (eigengap ~ n): the bound 2 * 6 eps * 4 n / gap is ~3e-6 rad.
  const glm::vec4 centre = g.unitQuat();
  std::vector<glm::quat> q(n);
  for (glm::quat& x : q) {
    const glm::dvec4 v = glm::normalize(glm::dvec4(centre) + 0.05 * glm::dvec4(g.unitQuat()));
    x = vkrot::ref::quatFromXyzw<float>(v.x, v.y, v.z, v.w);
  }
  MeanRotation mean;
  Row r = row("reduce_mean", "rad", 3e-6, n, [&] { mean = engine.meanRotation(q); });
  std::array<double, vkrot::ref::kMeanSums> sums{};
  vkrot::ref::meanSumsDouble(&q[0].x, nullptr, n, sums.data());
  note(r, static_cast<double>(ref::rotationAngle(ref::widen(mean.rotation), ref::widen(vkrot::ref::meanFromSums(sums).rotation))));
  rows.push_back(r);

  // Unit vectors spread over the sphere and their rotations (singular values ~ n/3 each): the
  // bound 2 * 6 eps * 3 n / (s2 + s3) is ~3e-6 rad.
  std::vector<glm::vec3> a(n), b(n);
  const glm::dquat rot = glm::normalize(glm::dquat(0.9, 0.2, -0.3, 0.1));
  for (std::size_t i = 0; i < n; ++i) {
    b[i] = glm::normalize(g.vec(0, 0));
    a[i] = glm::vec3(rot * glm::dvec3(b[i]));
  }
  VectorAlignment align;
  r = row("reduce_pairs", "rad", 3e-6, n, [&] { align = engine.alignVectors(a, b); });
  std::array<double, vkrot::ref::kPairSums> pairSums{};
  const float zero[3] = {0, 0, 0};
  vkrot::ref::pairsSumsDouble(&a[0].x, &b[0].x, 3, nullptr, n, zero, zero, pairSums.data());
  note(r, static_cast<double>(ref::rotationAngle(ref::widen(align.rotation), ref::widen(vkrot::ref::kabschFromSums(pairSums, n).rotation))));
  rows.push_back(r);
}

}  // namespace

std::vector<Row> mathsKernelRows(Engine& engine, bool quick) {
  Gen g{std::mt19937_64(0x6d61746873ull), quick ? std::size_t(4096) : std::size_t(1) << 18};
  std::vector<Row> rows;
  conversions(engine, g, rows);
  trajectories(engine, g, rows);
  reductions(engine, g, rows);
  return rows;
}

}  // namespace vkrot::selftest
