#include "pointcloud/chunk_transform.hpp"

#include <algorithm>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include "io/number_text.hpp"
#include "vkrot/bounds.hpp"
#include "vkrot/error.hpp"

namespace vkrot::pointcloud::detail {

double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::string shortText(double v) {
  char text[32];
  return std::string(text, std::to_chars(text, text + sizeof text, v).ptr);
}

namespace {

// Points per offset: each run of at most kOffsetBlock consecutive points gets its own offset
// in double (scans are spatially coherent, so a run spans a few metres), while the device sees
// one call.
constexpr std::size_t kOffsetBlock = 256;
// The largest half-extent of a run of double data: its residuals stay far inside float range.
constexpr double kMaxRunHalfExtent = 0x1p100;


// Float data (PLY float32, and XYZ text whose every value of the run is a float's text): runs
// of kOffsetBlock, offset the centre of the run's bounding box when it is farther from the
// origin than twice the half-diagonal h, else 0 (then r = float(p) is exactly the input, as a
// plain float transform sees it). Either way |p - o| <= |p| for every point.
glm::dvec3 floatOffset(const std::vector<glm::dvec3>& positions, std::size_t begin,
                       std::size_t end) {
  glm::dvec3 lo = positions[begin], hi = lo;
  for (std::size_t i = begin; i < end; ++i) {
    lo = glm::min(lo, positions[i]);
    hi = glm::max(hi, positions[i]);
  }
  const glm::dvec3 centre = 0.5 * (lo + hi);
  const double halfDiagonal = 0.5 * ref::safeLength(hi - lo);
  return ref::safeLength(centre) > 2 * halfDiagonal ? centre : glm::dvec3(0.0);
}

// Double data: a run grows point by point while its bounding box's half-diagonal h stays within
// half the smallest |p| of the run (and below kMaxRunHalfExtent), and is cut where the data jump
// (an outlier, a far point between near ones); its offset is the box's centre. So every point
// has |p - o| <= h <= |p| / 2: its error is at most half a float transform's, whatever the
// layout, and a point alone in its run (o = p) is transformed entirely in double.
std::size_t doubleRunEnd(const std::vector<glm::dvec3>& positions, std::size_t begin,
                         std::size_t limit, glm::dvec3& offset) {
  glm::dvec3 lo = positions[begin], hi = lo;
  double minNorm = ref::safeLength(lo);
  std::size_t end = begin + 1;
  for (; end < limit; ++end) {
    const glm::dvec3& p = positions[end];
    const glm::dvec3 lo2 = glm::min(lo, p), hi2 = glm::max(hi, p);
    const double m = std::min(minNorm, ref::safeLength(p));
    const double h = 0.5 * ref::safeLength(hi2 - lo2);
    if (!(h <= 0.5 * m) || h > kMaxRunHalfExtent) break;
    lo = lo2;
    hi = hi2;
    minNorm = m;
  }
  offset = 0.5 * (lo + hi);
  return end;
}

// Whether every coordinate of positions[begin, end) is what a float32 writer prints.
bool allFloatText(const std::vector<glm::dvec3>& positions, std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    for (int c = 0; c < 3; ++c) {
      if (!io::detail::printsAsFloat(positions[i][c])) return false;
    }
  }
  return true;
}

}  // namespace

void ChunkTransform::badPoint(const io::Chunk& chunk, std::size_t i, const std::string& what) const {
  throw Error(Error::Kind::Input, inputName + ": " + chunk.where(i) + ": " + what);
}

bool ChunkTransform::fits(const glm::vec3& rr, const glm::dvec3& p) const {
  constexpr float kMaxFloat = std::numeric_limits<float>::max();
  constexpr double kMaxDouble = std::numeric_limits<double>::max();
  constexpr double kFloatOverflow = 0x1.ffffffp+127;  // 2^128 - 2^103
  bool ok = (std::fabs(rr.x) <= kMaxFloat) & (std::fabs(rr.y) <= kMaxFloat) &
            (std::fabs(rr.z) <= kMaxFloat);
  for (int c = 0; c < 3; ++c) {
    ok &= (std::fabs(p[c]) <= kMaxDouble) & (!float32[c] | (std::fabs(p[c]) < kFloatOverflow));
  }
  return ok;
}

void ChunkTransform::chooseRuns(const std::vector<glm::dvec3>& positions) {
  runs.clear();
  const std::size_t n = positions.size();
  for (std::size_t begin = 0; begin < n;) {
    const std::size_t limit = std::min(n, begin + kOffsetBlock);
    Run run{begin, limit, glm::dvec3(0.0)};
    if (doubleData || (xyz && !allFloatText(positions, begin, limit))) {
      run.end = doubleRunEnd(positions, begin, limit, run.offset);
    } else {
      run.offset = floatOffset(positions, begin, limit);
    }
    runs.push_back(run);
    begin = run.end;
  }
}

void ChunkTransform::process(io::Chunk& chunk) {
  if (!chunk.hasPositions() || chunk.size() == 0) return;
  bool finite = true;
  const std::size_t n = chunk.size();
  chooseRuns(chunk.positions);
  r.resize(n);
  for (const Run& run : runs) {
    for (std::size_t i = run.begin; i < run.end; ++i) {
      r[i] = glm::vec3(chunk.positions[i] - run.offset);
    }
  }
  if (chunk.hasNormals()) {
    normals.resize(n);
    for (std::size_t i = 0; i < n; ++i) normals[i] = glm::vec3(chunk.normals[i]);
  }
  if (check && rigid) input = chunk.positions;

  if (rigid) {
    // Pose::offsetFor: the device only rotates r; each run's new offset R o + t is in double.
    const Pose local = rigid->offsetFor(glm::dvec3(0.0)).local;
    // A quaternion runs the q p q^-1 kernel, an axis-angle the Rodrigues kernel.
    auto rotateOnDevice = [&](Engine& e, std::vector<glm::vec3>& v) {
      if (axisAngle) {
        e.rotateAxisAngle(axisAngle->first, axisAngle->second, v);
      } else {
        e.transform(local, v);
      }
    };
    if (check) reference = r;  // the residuals, for the bound
    rotateOnDevice(engine, r);
    for (const Run& run : runs) {
      const glm::dvec3 out = rigid->apply(run.offset);
      for (std::size_t i = run.begin; i < run.end; ++i) {
        chunk.positions[i] = out + glm::dvec3(r[i]);
        finite &= fits(r[i], chunk.positions[i]);
      }
    }
    if (check && finite) {
      const auto start = Clock::now();
      compareWithExact(chunk);
      stats.checkSeconds += secondsSince(start);
    }
    if (chunk.hasNormals()) rotateOnDevice(engine, normals);
  } else if (trajectory) {
    alongTrajectory(chunk, finite);
  } else {
    chunk.scalar(deskew->timeProperty, times);
    tau.resize(n);
    const double t0 = timeRange[0], span = timeRange[1] - timeRange[0];
    for (std::size_t i = 0; i < n; ++i) {
      const double t = (times[i] - t0) / span;
      if (!std::isfinite(times[i]) || !std::isfinite(static_cast<float>(t))) {
        badPoint(chunk, i, "time '" + deskew->timeProperty + "' = " + shortText(times[i]) +
                               (std::isfinite(times[i])
                                    ? " gives tau = (time - T0) / (T1 - T0) = " + shortText(t) +
                                          ", beyond float32 range"
                                    : " is not finite"));
      }
      tau[i] = static_cast<float>(t);
    }
    if (cpu) reference = r;
    engine.transformInterpolated(deskew->start, deskew->end, tau, r, /*rotateOnly=*/true);
    if (cpu) {
      const auto start = Clock::now();
      cpu->transformInterpolated(deskew->start, deskew->end, tau, reference, true);
      compareWithReference(chunk, kDeskewCheckBoundEps);
      stats.checkSeconds += secondsSince(start);
    }
    for (const Run& run : runs) {
      const PoseArc::Point off = deskewHost->point(run.offset);
      for (std::size_t i = run.begin; i < run.end; ++i) {
        chunk.positions[i] = deskewHost->at(off, static_cast<double>(tau[i])) + glm::dvec3(r[i]);
        finite &= fits(r[i], chunk.positions[i]);
      }
    }
    if (chunk.hasNormals()) {
      engine.transformInterpolated(deskew->start, deskew->end, tau, normals, true);
    }
  }

  // Only when some point failed: find the first and say which check it failed.
  for (std::size_t i = 0; !finite && i < n; ++i) {
    const std::string* property = deskew ? &deskew->timeProperty
                                  : trajectory ? &trajectory->timeProperty : nullptr;
    const std::string timeNote =
        property ? " (its time '" + *property + "' is " + shortText(times[i]) + ")"
                 : std::string();
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(r[i][c])) {
        badPoint(chunk, i, "the transformed point is not finite (coordinates too large for "
                           "float32)" + timeNote);
      }
      if (!std::isfinite(chunk.positions[i][c])) {
        badPoint(chunk, i, "the transformed point is not finite (beyond double range)" +
                               timeNote);
      }
      if (float32[c] && !std::isfinite(static_cast<float>(chunk.positions[i][c]))) {
        badPoint(chunk, i, "the transformed point does not fit its float32 properties" +
                               timeNote);
      }
    }
  }
  if (roundIntegers) roundIntegerPositions(chunk);
  if (chunk.hasNormals()) {
    for (std::size_t i = 0; i < n; ++i) chunk.normals[i] = glm::dvec3(normals[i]);
  }
}

void ChunkTransform::roundIntegerPositions(io::Chunk& chunk) {
  for (std::size_t i = 0; i < chunk.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const io::ScalarType type = layout.positionTypes[c];
      if (!io::isInteger(type)) continue;
      const double v = chunk.positions[i][c];
      const double rounded = std::nearbyint(v);
      const auto [lo, hi] = integerRange(type);
      if (!(rounded >= lo && rounded <= hi)) {
        badPoint(chunk, i, std::string(1, "xyz"[c]) + " = " +
                               shortText(v) + " after the transform does not fit its type " +
                               std::string(io::plyName(type)) + " (" + shortText(lo) + " to " +
                               shortText(hi) + ")");
      }
      const double rounding = std::fabs(rounded - v);
      if (rounding > stats.integerRoundingMax) {
        stats.integerRoundingMax = rounding;
        stats.integerRoundingWorst = chunk.firstRecord() + i;
      }
      chunk.positions[i][c] = rounded;
    }
  }
}

std::pair<double, double> ChunkTransform::integerRange(io::ScalarType type) {
  switch (type) {
    case io::ScalarType::Int8: return {-128.0, 127.0};
    case io::ScalarType::UInt8: return {0.0, 255.0};
    case io::ScalarType::Int16: return {-32768.0, 32767.0};
    case io::ScalarType::UInt16: return {0.0, 65535.0};
    case io::ScalarType::Int32: return {-2147483648.0, 2147483647.0};
    case io::ScalarType::UInt32: return {0.0, 4294967295.0};
    default: return {-INFINITY, INFINITY};
  }
}

void ChunkTransform::compareWithExact(const io::Chunk& chunk) {
  using L = long double;
  const glm::dquat q = ref::normalize(rigid->rotation);
  const L w = q.w, x = q.x, y = q.y, z = q.z;
  const L m[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                     {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                     {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
  const glm::dvec3& t = rigid->translation;
  const double tNorm = ref::safeLength(t);
  for (const Run& run : runs) {
    const double oNorm = ref::safeLength(run.offset);
    for (std::size_t i = run.begin; i < run.end; ++i) {
      const glm::dvec3& p = input[i];
      L err2 = 0;
      for (int row = 0; row < 3; ++row) {
        const L exact = m[row][0] * p.x + m[row][1] * p.y + m[row][2] * p.z + t[row];
        const L d = static_cast<L>(chunk.positions[i][row]) - exact;
        err2 += d * d;
      }
      const double err = static_cast<double>(std::sqrt(err2));
      const double pNorm = ref::safeLength(p);
      const double bound = (bounds::kRotateEps + 0.5) * bounds::kEps *
                               ref::safeLength(glm::dvec3(reference[i])) +
                           8 * DBL_EPSILON * (oNorm + tNorm + ref::safeLength(chunk.positions[i])) +
                           std::numeric_limits<double>::denorm_min();
      record(chunk, i, err, err / (bounds::kEps * std::max(pNorm, kTinyNorm)), err / bound);
    }
  }
  failIfBeyond(chunk, "|result - exact R p + t (long double)|");
}

void ChunkTransform::compareWithReference(const io::Chunk& chunk, double boundEps) {
  const std::size_t n = r.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double abs = ref::safeLength(glm::dvec3(r[i]) - glm::dvec3(reference[i]));
    const double rel = abs / (bounds::kEps * std::max(ref::safeLength(glm::dvec3(r[i])), kTinyNorm));
    record(chunk, i, abs, rel, rel / boundEps);
  }
  failIfBeyond(chunk, "|engine - CPU reference|");
}

void ChunkTransform::record(const io::Chunk& chunk, std::size_t i, double abs, double rel, double use) {
  stats.checkMaxAbs = std::max(stats.checkMaxAbs, abs);
  stats.checkMaxRel = std::max(stats.checkMaxRel, rel);
  // `!(use <= max)` also catches a NaN.
  if (!(use <= stats.checkMaxBoundUse)) {
    stats.checkMaxBoundUse = use;
    stats.checkWorst = chunk.firstRecord() + i;
    worstInChunk = i;
  }
}

void ChunkTransform::failIfBeyond(const io::Chunk& chunk, const char* what) const {
  if (stats.checkMaxBoundUse <= 1) return;
  throw CheckFailed("--check failed: " + inputName + ": " + chunk.where(worstInChunk) + ": " +
                    what + " is " + shortText(100 * stats.checkMaxBoundUse) +
                    "% of the documented bound; nothing was written");
}

}  // namespace vkrot::pointcloud::detail
