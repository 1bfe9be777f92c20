// What the `vkrot rotate --trajectory` tests (traj_rotate_cli_test, traj_rotate_spline_cli_test)
// share: a random trajectory of K poses written as TUM, input points with their times, and
// binary PLY files of positions, normals and a time property, written and read back.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "support/trajectory_oracle.hpp"
#include "vkrot/reference.hpp"

namespace vkrot::test::trajectory_cli {

using Real = long double;

// v with 17 significant digits (round-trips a double).
inline std::string g17(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// A trajectory of K poses from t0 over `span` seconds: rotation steps up to maxStep rad per
// segment, translations near `origin`, moving up to `metres` over the span.
struct Track {
  std::vector<double> times;
  std::vector<glm::dquat> rotations;
  std::vector<glm::dvec3> translations;
  double maxOmega = 0;  // rad/s, the fastest segment's
  double tMax = 0;      // the largest |T|

  std::string tum() const {
    std::string s = "# timestamp tx ty tz qx qy qz qw\n\n";
    for (std::size_t i = 0; i < times.size(); ++i) {
      const glm::dquat& q = rotations[i];
      const glm::dvec3& t = translations[i];
      s += g17(times[i]) + " " + g17(t.x) + " " + g17(t.y) + " " + g17(t.z) + " " + g17(q.x) + " " + g17(q.y) +
           " " + g17(q.z) + " " + g17(q.w) + "\n";
    }
    return s;
  }
  std::vector<double> relTimes;  // times - times[0] (exact: Sterbenz)
  // The exact pose at time times[0] + t applied to p (rotateOnly: the rotation only), long
  // double. Relative times: a long double resolves only 1.2e-10 s of a Unix time, which moves
  // a point at 5e6 m by millimetres at 10 rad/s.
  glm::dvec3 exact(Real t, const glm::dvec3& p, bool rotateOnly) const {
    return vkrot::test::deskewKeyframesExact(relTimes, rotations, translations, t, p, rotateOnly);
  }
};

inline Track makeTrack(std::mt19937_64& rng, double t0, double span, std::size_t k, double maxStep, glm::dvec3 origin,
                double metres) {
  std::uniform_real_distribution<double> u(-1, 1), step(0.6, 1.4);
  Track tr;
  glm::dquat q = vkrot::ref::quatFromWxyz(0.9, 0.1, -0.2, 0.3);
  q = glm::normalize(q);
  glm::dvec3 t = origin;
  std::vector<double> gaps;
  for (std::size_t i = 0; i + 1 < k; ++i) gaps.push_back(step(rng));
  double sum = 0;
  for (double g : gaps) sum += g;
  double time = t0;
  for (std::size_t i = 0; i < k; ++i) {
    tr.times.push_back(time);
    tr.rotations.push_back(q);
    tr.translations.push_back(t);
    tr.tMax = std::max(tr.tMax, glm::length(t));
    if (i + 1 == k) break;
    const double dt = gaps[i] / sum * span;
    const double angle = maxStep * (0.5 + 0.5 * u(rng));
    const glm::dvec3 axis = glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)));
    q = glm::normalize(vkrot::ref::fromAxisAngle<double>(axis, angle) * q);
    t += glm::dvec3(u(rng), u(rng), u(rng)) * (metres / double(k));
    time += dt;
    // A quaternion-space step of angle a is a rotation of a: omega = a / dt.
    tr.maxOmega = std::max(tr.maxOmega, angle / dt);
  }
  for (const double t : tr.times) tr.relTimes.push_back(t - tr.times.front());
  return tr;
}

// One input point: position, normal, the time property's value and its exact time in seconds
// after the trajectory's first pose.
struct Pt {
  glm::dvec3 p, n;
  double value = 0;
  Real time = 0;
};

// ---- binary PLY: float x y z nx ny nz and a time property (uint32 or float64)

inline std::string binaryPly(const std::vector<Pt>& pts, const char* timeType, const char* timeName) {
  std::string s = "ply\nformat binary_little_endian 1.0\ncomment vkrot trajectory test\nelement vertex " +
                  std::to_string(pts.size()) +
                  "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\n"
                  "property float nz\nproperty " + timeType + " " + timeName + "\nend_header\n";
  const bool isUint = std::string(timeType) == "uint";
  for (const Pt& p : pts) {
    const float v[6] = {float(p.p.x), float(p.p.y), float(p.p.z), float(p.n.x), float(p.n.y), float(p.n.z)};
    s.append(reinterpret_cast<const char*>(v), sizeof v);
    if (isUint) {
      const auto t = static_cast<std::uint32_t>(p.value);
      s.append(reinterpret_cast<const char*>(&t), 4);
    } else {
      s.append(reinterpret_cast<const char*>(&p.value), 8);
    }
  }
  return s;
}

// The records of a binary PLY written as binaryPly wrote its input: positions, normals, time.
inline std::vector<Pt> readBinaryPly(const std::string& bytes, bool isUint, std::size_t n) {
  std::vector<Pt> out;
  const std::size_t head = bytes.find("end_header\n");
  if (head == std::string::npos) return out;
  const std::size_t record = 24 + (isUint ? 4 : 8);
  const char* d = bytes.data() + head + 11;
  if (bytes.size() != head + 11 + n * record) return out;
  for (std::size_t i = 0; i < n; ++i, d += record) {
    float v[6];
    std::memcpy(v, d, sizeof v);
    Pt p;
    p.p = glm::dvec3(v[0], v[1], v[2]);
    p.n = glm::dvec3(v[3], v[4], v[5]);
    if (isUint) {
      std::uint32_t t;
      std::memcpy(&t, d + 24, 4);
      p.value = t;
    } else {
      std::memcpy(&p.value, d + 24, 8);
    }
    out.push_back(p);
  }
  return out;
}

// A random direction, its length log-uniform in [lo, hi].
inline glm::dvec3 randomPoint(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_real_distribution<double> r(std::log(lo), std::log(hi));
  return glm::normalize(glm::dvec3(u(rng), u(rng), u(rng))) * std::exp(r(rng));
}

// Float points and unit normals (as float), times from `time(i)`.
template <class F>
std::vector<Pt> floatPoints(std::mt19937_64& rng, std::size_t n, F time) {
  std::vector<Pt> pts(n);
  for (std::size_t i = 0; i < n; ++i) {
    pts[i].p = glm::dvec3(glm::vec3(randomPoint(rng, 0.05, 60)));
    pts[i].n = glm::dvec3(glm::vec3(randomPoint(rng, 1, 1)));
    time(i, pts[i]);
  }
  return pts;
}

}  // namespace vkrot::test::trajectory_cli
