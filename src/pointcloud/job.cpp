#include "pointcloud/job.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cfloat>
#include <charconv>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "io/output_file.hpp"
#include "io/ply.hpp"
#include "io/number_text.hpp"
#include "io/point_stream.hpp"
#include "vkrot/bounds.hpp"
#include "vkrot/error.hpp"

namespace vkrot::pointcloud {
namespace {

using io::isStdStream;
using io::OutputFile;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::string shortText(double v) {
  char text[32];
  return std::string(text, std::to_chars(text, text + sizeof text, v).ptr);
}

[[noreturn]] void badJob(const std::string& message) {
  throw Error(Error::Kind::InvalidArgument, message);
}

// ---- input: counts bytes for progress, and answers "is it empty?" before a reader is opened

class CountingSource final : public io::ByteSource {
 public:
  explicit CountingSource(const std::string& path)
      : file_(isStdStream(path) ? std::filesystem::path("-") : std::filesystem::path(path)) {}

  // Reads the first block; false when the input has no bytes at all.
  bool hasBytes() {
    head_.resize(std::size_t{1} << 16);
    std::size_t n = 0;
    while (n < head_.size()) {
      const std::size_t got = file_.read(head_.data() + n, head_.size() - n);
      if (got == 0) break;
      n += got;
    }
    head_.resize(n);
    return n > 0;
  }

  std::size_t read(std::byte* dst, std::size_t size) override {
    std::size_t n = 0;
    if (headPos_ < head_.size()) {
      n = std::min(size, head_.size() - headPos_);
      std::memcpy(dst, head_.data() + headPos_, n);
      headPos_ += n;
    } else {
      n = file_.read(dst, size);
    }
    count_.fetch_add(n, std::memory_order_relaxed);
    return n;
  }
  std::optional<std::uint64_t> size() const override { return file_.size(); }
  std::string name() const override { return file_.name(); }
  std::uint64_t bytesRead() const { return count_.load(std::memory_order_relaxed); }

 private:
  io::FileSource file_;
  std::vector<std::byte> head_;
  std::size_t headPos_ = 0;
  std::atomic<std::uint64_t> count_{0};
};

// ---- a bounded hand-over between two threads

template <class T>
class Channel {
 public:
  explicit Channel(std::size_t capacity) : capacity_(capacity) {}

  // False when the channel was aborted.
  bool push(T value) {
    std::unique_lock lock(mutex_);
    notFull_.wait(lock, [&] { return queue_.size() < capacity_ || aborted_; });
    if (aborted_) return false;
    queue_.push_back(std::move(value));
    notEmpty_.notify_one();
    return true;
  }
  // False at the end (closed and drained) or when aborted.
  bool pop(T& value) {
    std::unique_lock lock(mutex_);
    notEmpty_.wait(lock, [&] { return !queue_.empty() || closed_ || aborted_; });
    if (aborted_ || queue_.empty()) return false;
    value = std::move(queue_.front());
    queue_.pop_front();
    notFull_.notify_one();
    return true;
  }
  void close() {
    std::lock_guard lock(mutex_);
    closed_ = true;
    notEmpty_.notify_all();
  }
  void abort() {
    std::lock_guard lock(mutex_);
    aborted_ = true;
    notEmpty_.notify_all();
    notFull_.notify_all();
  }

 private:
  std::size_t capacity_;
  std::mutex mutex_;
  std::condition_variable notEmpty_, notFull_;
  std::deque<T> queue_;
  bool closed_ = false;
  bool aborted_ = false;
};

// ---- PLY -> XYZ text (--format xyz): x y z, then nx ny nz when the vertices have normals, each
// as the shortest text of its stored type; other properties and elements are not written.

class XyzTextWriter final : public io::PointWriter {
 public:
  XyzTextWriter(io::ByteSink& out, const io::PointLayout& layout) : out_(out), layout_(layout) {}

  void write(const io::Chunk& chunk) override {
    if (!chunk.hasPositions()) return;
    for (std::size_t i = 0; i < chunk.size(); ++i) {
      for (int c = 0; c < 3; ++c) put(chunk.positions[i][c], layout_.positionTypes[c], c > 0);
      if (chunk.hasNormals()) {
        for (int c = 0; c < 3; ++c) put(chunk.normals[i][c], layout_.normalTypes[c], true);
      }
      buffer_ += '\n';
    }
    if (buffer_.size() >= (std::size_t{1} << 20)) flush();
  }
  void finish() override {
    flush();
    out_.flush();
  }

 private:
  void put(double v, io::ScalarType type, bool space) {
    char text[64];
    char* p = text;
    if (space) *p++ = ' ';
    if (type == io::ScalarType::Float32) {
      p = std::to_chars(p, text + sizeof text, static_cast<float>(v)).ptr;
    } else {
      p = std::to_chars(p, text + sizeof text, v).ptr;
    }
    buffer_.append(text, p);
  }
  void flush() {
    out_.write(reinterpret_cast<const std::byte*>(buffer_.data()), buffer_.size());
    buffer_.clear();
  }

  io::ByteSink& out_;
  io::PointLayout layout_;
  std::string buffer_;
};

std::string formatName(const io::PointReader& reader) {
  if (const auto* ply = dynamic_cast<const io::PlyReader*>(&reader)) {
    return "ply " + std::string(io::plyFormatName(ply->header().format));
  }
  return "xyz";
}

std::unique_ptr<io::PointWriter> openWriter(io::ByteSink& out, const io::PointReader& reader,
                                            OutputFormat format, std::string& name) {
  const bool ply = reader.format() == io::FileFormat::Ply;
  io::WriteOptions options;
  options.xyzFloatWhereInputIsFloat = true;
  switch (format) {
    case OutputFormat::Same: name = formatName(reader); break;
    case OutputFormat::Xyz:
      name = "xyz";
      if (ply) return std::make_unique<XyzTextWriter>(out, reader.points());
      break;
    case OutputFormat::PlyAscii:
    case OutputFormat::PlyBinaryLittleEndian:
    case OutputFormat::PlyBinaryBigEndian:
      // XYZ input: io::makeXyzToPlyWriter keeps the points in a temporary file until their count
      // is known.
      options.plyFormat = format == OutputFormat::PlyAscii ? io::PlyFormat::Ascii
                          : format == OutputFormat::PlyBinaryLittleEndian
                              ? io::PlyFormat::BinaryLittleEndian
                              : io::PlyFormat::BinaryBigEndian;
      name = "ply " + std::string(io::plyFormatName(*options.plyFormat));
      break;
  }
  return io::openWriter(out, reader, options);
}

// ---- the first pass: centroid and time range

struct Scan {
  glm::dvec3 centroid{0.0};
  std::array<double, 2> timeRange{0.0, 0.0};
};

void requireTimeProperty(const io::PointReader& reader, const std::string& inputName,
                         const std::string& property) {
  const auto& names = reader.points().scalarNames;
  if (std::find(names.begin(), names.end(), property) != names.end()) return;
  std::string have;
  for (const std::string& n : names) have += (have.empty() ? "" : ", ") + n;
  badJob(inputName + ": no scalar vertex property (or named column) '" + property +
         "' for the point times" + (have.empty() ? "" : "; it has: " + have));
}

Scan firstPass(const std::string& path, bool centroid, const std::string* timeProperty,
               std::size_t chunkPoints) {
  io::FileSource source{std::filesystem::path(path)};
  auto reader = io::openReader(source);
  if (timeProperty) requireTimeProperty(*reader, source.name(), *timeProperty);
  io::Chunk chunk;
  std::vector<double> times;
  // Sum relative to the first point, so the sum does not lose the digits that matter.
  std::optional<glm::dvec3> origin;
  glm::dvec3 sum(0.0);
  std::uint64_t n = 0;
  double lo = INFINITY, hi = -INFINITY;
  while (reader->read(chunk, chunkPoints)) {
    if (!chunk.hasPositions()) continue;
    if (centroid) {
      for (const glm::dvec3& p : chunk.positions) {
        if (!origin) origin = p;
        sum += p - *origin;
      }
    }
    if (timeProperty) {
      chunk.scalar(*timeProperty, times);
      for (std::size_t i = 0; i < times.size(); ++i) {
        if (!std::isfinite(times[i])) {
          throw Error(Error::Kind::Input, source.name() + ": " + chunk.where(i) + ": time '" +
                                              *timeProperty + "' is not finite");
        }
        lo = std::min(lo, times[i]);
        hi = std::max(hi, times[i]);
      }
    }
    n += chunk.size();
  }
  Scan scan;
  if (centroid) {
    if (n == 0) badJob(source.name() + ": no points, so no centroid to rotate about");
    scan.centroid = *origin + sum / static_cast<double>(n);
  }
  if (timeProperty) {
    if (n == 0) {
      lo = 0;
      hi = 1;
    }
    scan.timeRange = {lo, hi};
  }
  return scan;
}

// ---- per chunk

// Points per offset: each run of at most kOffsetBlock consecutive points gets its own offset
// in double (scans are spatially coherent, so a run spans a few metres), while the device sees
// one call.
constexpr std::size_t kOffsetBlock = 256;
// The largest half-extent of a run of double data: its residuals stay far inside float range.
constexpr double kMaxRunHalfExtent = 0x1p100;

// One run of points [begin, end) and its offset o: the device transforms float(p - o).
struct Run {
  std::size_t begin = 0;
  std::size_t end = 0;
  glm::dvec3 offset{0.0};
};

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
  const double halfDiagonal = 0.5 * glm::length(hi - lo);
  return glm::length(centre) > 2 * halfDiagonal ? centre : glm::dvec3(0.0);
}

// Double data: a run grows point by point while its bounding box's half-diagonal h stays within
// half the smallest |p| of the run (and below kMaxRunHalfExtent), and is cut where the data jump
// (an outlier, a far point between near ones); its offset is the box's centre. So every point
// has |p - o| <= h <= |p| / 2: its error is at most half a float transform's, whatever the
// layout, and a point alone in its run (o = p) is transformed entirely in double.
std::size_t doubleRunEnd(const std::vector<glm::dvec3>& positions, std::size_t begin,
                         std::size_t limit, glm::dvec3& offset) {
  glm::dvec3 lo = positions[begin], hi = lo;
  double minNorm = glm::length(lo);
  std::size_t end = begin + 1;
  for (; end < limit; ++end) {
    const glm::dvec3& p = positions[end];
    const glm::dvec3 lo2 = glm::min(lo, p), hi2 = glm::max(hi, p);
    const double m = std::min(minNorm, glm::length(p));
    const double h = 0.5 * glm::length(hi2 - lo2);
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

// R(tau) o + t(tau) in double for the de-skew path: the shortest-path slerp from q0 to q1 is a
// rotation about one fixed (world) axis k by tau * theta after R0, so R(tau) o is Rodrigues of
// v = R0 o about k.
struct DeskewHost {
  glm::dvec3 k{0.0};
  double theta = 0;
  glm::dquat q0;
  glm::dvec3 t0{0.0}, dt{0.0};

  DeskewHost(const Pose& start, const Pose& end) {
    q0 = ref::normalize(start.rotation);
    glm::dquat q1 = ref::normalize(end.rotation);
    if (glm::dot(q0, q1) < 0) q1 = -q1;
    const glm::dquat delta = ref::multiply(q1, ref::conjugate(q0));
    const glm::dvec3 v(delta.x, delta.y, delta.z);
    const double s = glm::length(v);
    if (s > 0) {
      k = v / s;
      theta = 2 * std::atan2(s, delta.w);
    }
    t0 = start.translation;
    dt = end.translation - start.translation;
  }

  // For one offset o: precomputed parts of Rodrigues.
  struct Offset {
    glm::dvec3 v, kxv, kkv;
    bool zero;
  };
  Offset prepare(const glm::dvec3& o) const {
    const glm::dvec3 v = ref::rotate(q0, o);
    return {v, glm::cross(k, v), k * glm::dot(k, v), o == glm::dvec3(0.0)};
  }
  glm::dvec3 at(const Offset& o, double tau) const {
    glm::dvec3 out = t0 + tau * dt;
    if (!o.zero) {
      const double phi = tau * theta;
      const double c = std::cos(phi), s = std::sin(phi);
      const double half = std::sin(0.5 * phi);
      out += o.v * c + o.kxv * s + o.kkv * (2 * half * half);
    }
    return out;
  }
};

struct Work {
  Work(Engine& e, std::string name, const io::PointLayout& l, bool xyzInput, JobStats& st)
      : engine(e), inputName(std::move(name)), layout(l), xyz(xyzInput), stats(st) {
    for (int c = 0; c < 3; ++c) {
      float32[c] = layout.positionTypes[c] == io::ScalarType::Float32;
      if (!float32[c]) doubleData = true;
    }
    if (xyz) doubleData = false;  // decided per run, from the text (see allFloatText)
  }

  Engine& engine;
  std::string inputName;
  io::PointLayout layout;
  bool xyz = false;
  std::optional<Pose> rigid;
  // The device's rotation as an axis-angle (Rodrigues kernel) when the user gave one.
  std::optional<std::pair<glm::dvec3, double>> axisAngle;
  const DeskewSpec* deskew = nullptr;
  std::optional<DeskewHost> deskewHost;
  std::array<double, 2> timeRange{0, 1};
  bool check = false;
  bool roundIntegers = false;   // some of x, y, z are integers, rounded in the output
  std::unique_ptr<Engine> cpu;  // --check of de-skew: the CPU reference
  JobStats& stats;

  bool doubleData = false;  // any of x, y, z stored wider than float32
  std::array<bool, 3> float32{false, false, false};  // x, y, z stored as float32
  std::vector<glm::vec3> r, normals, reference;
  std::vector<Run> runs;
  std::vector<glm::dvec3> input;  // --check: the positions as read
  std::vector<float> tau;
  std::vector<double> times;

  [[noreturn]] void badPoint(const io::Chunk& chunk, std::size_t i, const std::string& what) const {
    throw Error(Error::Kind::Input, inputName + ": " + chunk.where(i) + ": " + what);
  }

  // Whether the device's result r is finite and the output position p is finite and fits the
  // position properties (float32 ones: float(p) finite, i.e. |p| below 2^128 - 2^103, where
  // rounding reaches infinity). Branch-free, so that the loops that call it stay cheap.
  bool fits(const glm::vec3& rr, const glm::dvec3& p) const {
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

  // Splits the chunk's points into runs and picks each run's offset (floatOffset, doubleRunEnd).
  void chooseRuns(const std::vector<glm::dvec3>& positions) {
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

  void process(io::Chunk& chunk) {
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
        compareWithReference(chunk);
        stats.checkSeconds += secondsSince(start);
      }
      for (const Run& run : runs) {
        const DeskewHost::Offset off = deskewHost->prepare(run.offset);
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
      const std::string timeNote =
          deskew ? " (its time '" + deskew->timeProperty + "' is " + shortText(times[i]) + ")"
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

  // Integer x, y, z (--round-integer-positions): each result rounded to the nearest integer
  // here, as the writer stores it; one beyond the type's range is bad data, named.
  void roundIntegerPositions(io::Chunk& chunk) {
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

  static std::pair<double, double> integerRange(io::ScalarType type) {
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

  // --check, rigid: every output point against R p + t evaluated in long double from the double
  // input p and the double pose. The bound is the device's (kRotateEps + 1/2 for rounding the
  // residual to float) eps |r|, r = p - o (|r| <= |p|), plus a few double roundings of the
  // offset arithmetic.
  void compareWithExact(const io::Chunk& chunk) {
    using L = long double;
    const glm::dquat q = ref::normalize(rigid->rotation);
    const L w = q.w, x = q.x, y = q.y, z = q.z;
    const L m[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                       {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                       {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
    const glm::dvec3& t = rigid->translation;
    const double tNorm = glm::length(t);
    for (const Run& run : runs) {
      const double oNorm = glm::length(run.offset);
      for (std::size_t i = run.begin; i < run.end; ++i) {
        const glm::dvec3& p = input[i];
        L err2 = 0;
        for (int row = 0; row < 3; ++row) {
          const L exact = m[row][0] * p.x + m[row][1] * p.y + m[row][2] * p.z + t[row];
          const L d = static_cast<L>(chunk.positions[i][row]) - exact;
          err2 += d * d;
        }
        const double err = static_cast<double>(std::sqrt(err2));
        const double pNorm = glm::length(p);
        const double bound = (bounds::kRotateEps + 0.5) * bounds::kEps *
                                 glm::length(glm::dvec3(reference[i])) +
                             8 * DBL_EPSILON * (oNorm + tNorm + glm::length(chunk.positions[i])) +
                             std::numeric_limits<double>::denorm_min();
        record(chunk, i, err, err / (bounds::kEps * std::max(pNorm, kTinyNorm)), err / bound);
      }
    }
    failIfBeyond(chunk, "|result - exact R p + t (long double)|");
  }

  // --check, de-skew: the device's rotated residuals against the CPU reference's.
  void compareWithReference(const io::Chunk& chunk) {
    const std::size_t n = r.size();
    for (std::size_t i = 0; i < n; ++i) {
      const double abs = glm::length(glm::dvec3(r[i]) - glm::dvec3(reference[i]));
      const double rel = abs / (bounds::kEps * std::max(glm::length(glm::dvec3(r[i])), kTinyNorm));
      record(chunk, i, abs, rel, rel / kDeskewCheckBoundEps);
    }
    failIfBeyond(chunk, "|engine - CPU reference|");
  }

  void record(const io::Chunk& chunk, std::size_t i, double abs, double rel, double use) {
    stats.checkMaxAbs = std::max(stats.checkMaxAbs, abs);
    stats.checkMaxRel = std::max(stats.checkMaxRel, rel);
    // `!(use <= max)` also catches a NaN.
    if (!(use <= stats.checkMaxBoundUse)) {
      stats.checkMaxBoundUse = use;
      stats.checkWorst = chunk.firstRecord() + i;
      worstInChunk = i;
    }
  }

  // A bound use beyond 1 comes from this chunk: earlier chunks passed.
  void failIfBeyond(const io::Chunk& chunk, const char* what) const {
    if (stats.checkMaxBoundUse <= 1) return;
    throw CheckFailed("--check failed: " + inputName + ": " + chunk.where(worstInChunk) + ": " +
                      what + " is " + shortText(100 * stats.checkMaxBoundUse) +
                      "% of the documented bound; nothing was written");
  }

  // Points smaller than this are compared in absolute terms (a device may flush denormals).
  static constexpr double kTinyNorm = 0x1p-100;
  std::size_t worstInChunk = 0;
};

// The first exception of any thread, and a way to stop the others.
struct Failure {
  std::mutex mutex;
  std::exception_ptr first;
  std::function<void()> abortAll;
  void set(std::exception_ptr e) {
    {
      std::lock_guard lock(mutex);
      if (!first) first = e;
    }
    abortAll();
  }
};

bool hasPlyExtension(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".ply";
}

// An input of no bytes. Named *.ply it is not a PLY file (Error(Input): "empty file"); else it is
// an empty point list: empty XYZ text, or, when the output is PLY (a PLY --format, or an output
// named *.ply), a valid PLY of zero vertices (float x, y, z; binary little-endian unless the
// format says otherwise).
void emptyInput(const JobOptions& options, JobStats& stats) {
  if (hasPlyExtension(options.input)) {
    throw Error(Error::Kind::Input, stats.inputName + ": empty file: a PLY file starts with a "
                                                      "header, and this one has no bytes");
  }
  std::optional<io::PlyFormat> ply;
  switch (options.format) {
    case OutputFormat::PlyAscii: ply = io::PlyFormat::Ascii; break;
    case OutputFormat::PlyBinaryLittleEndian: ply = io::PlyFormat::BinaryLittleEndian; break;
    case OutputFormat::PlyBinaryBigEndian: ply = io::PlyFormat::BinaryBigEndian; break;
    case OutputFormat::Same:
      if (!isStdStream(options.output) && hasPlyExtension(options.output)) {
        ply = io::PlyFormat::BinaryLittleEndian;
      }
      break;
    case OutputFormat::Xyz: break;
  }
  OutputFile out(options.output);
  stats.outputName = out.name();
  stats.inputFormat = "empty";
  stats.outputFormat = "empty";
  if (ply) {
    io::PlyHeader header;
    header.format = *ply;
    header.comments.push_back({"comment written by vkrot from an empty input", 0});
    io::PlyElement vertex{"vertex", 0, {}};
    for (const char* name : {"x", "y", "z"}) {
      vertex.properties.push_back({name, io::ScalarType::Float32, std::nullopt, {}, {}});
    }
    header.elements.push_back(std::move(vertex));
    const std::string text = io::formatPlyHeader(header);
    out.write(reinterpret_cast<const std::byte*>(text.data()), text.size());
    stats.outputFormat = "ply " + std::string(io::plyFormatName(*ply));
  }
  out.commit();
  stats.bytesWritten = out.bytesWritten();
}

}  // namespace

Pose RigidSpec::resolve(const glm::dvec3& centroid) const {
  const glm::dvec3 c = centerAtCentroid ? centroid : center.value_or(glm::dvec3(0.0));
  Pose pose = Pose::aboutCenter(rotation, c);
  pose.translation += translation;
  if (!std::isfinite(pose.translation.x) || !std::isfinite(pose.translation.y) ||
      !std::isfinite(pose.translation.z)) {
    badJob("the translation is not finite");
  }
  return inverse ? pose.inverse() : pose;
}

JobStats run(Engine& engine, const JobOptions& options) {
  const auto started = Clock::now();
  if (options.chunkPoints == 0) badJob("the chunk size must be at least 1 point");
  JobStats stats;
  const auto* rigidSpec = std::get_if<RigidSpec>(&options.transform);
  const auto* deskew = std::get_if<DeskewSpec>(&options.transform);

  // The first pass, when the transform needs the data.
  const bool needCentroid = rigidSpec && rigidSpec->centerAtCentroid;
  const bool needTimes = deskew && !deskew->timeRange;
  Scan scan;
  if (needCentroid || needTimes) {
    const char* why = needCentroid ? "--center centroid" : "de-skew without --time-range";
    if (isStdStream(options.input)) {
      badJob(std::string(why) + " reads the input twice, so it needs the input as a file, not "
             "standard input" + (needCentroid ? " (or give the centre: --center cx,cy,cz)"
                                              : " (or give the times: --time-range T0,T1)"));
    }
    io::FileSource probe{std::filesystem::path(options.input)};
    if (!probe.size()) {
      badJob(std::string(why) + " reads the input twice, so '" + options.input +
             "' must be a regular file");
    }
    const auto t = Clock::now();
    scan = firstPass(options.input, needCentroid, needTimes ? &deskew->timeProperty : nullptr,
                     options.chunkPoints);
    stats.firstPassSeconds = secondsSince(t);
    if (needCentroid) stats.centroid = scan.centroid;
  }

  CountingSource source(options.input);
  stats.inputName = source.name();
  if (!source.hasBytes()) {
    emptyInput(options, stats);
    stats.totalSeconds = secondsSince(started);
    return stats;
  }
  auto reader = io::openReader(source);
  if (options.warning) {
    for (const std::string& w : reader->warnings()) options.warning(w);
  }
  const io::PointLayout& layout = reader->points();
  stats.hasNormals = layout.hasNormals;
  stats.inputFormat = formatName(*reader);

  Work work(engine, source.name(), layout, reader->format() == io::FileFormat::Xyz, stats);
  work.deskew = deskew;
  work.check = options.check;
  std::string integerProperties;
  for (int c = 0; c < 3; ++c) {
    if (!io::isInteger(layout.positionTypes[c])) continue;
    integerProperties += std::string(integerProperties.empty() ? "" : ", ") + "xyz"[c] + " (" +
                         std::string(io::plyName(layout.positionTypes[c])) + ")";
  }
  if (!integerProperties.empty() && options.format != OutputFormat::Xyz) {
    if (!options.roundIntegerPositions) {
      throw Error(Error::Kind::Input,
                  source.name() + ": the vertex positions " + integerProperties +
                      " are integers: the transformed points would be rounded to whole numbers "
                      "(give --round-integer-positions to accept that, or --format xyz)");
    }
    work.roundIntegers = true;
    stats.integerPositions = true;
  }
  if (rigidSpec) {
    work.rigid = rigidSpec->resolve(scan.centroid);
    if (rigidSpec->axisAngle) {
      // The inverse of a rotation about k by a is the rotation about k by -a.
      work.axisAngle = rigidSpec->axisAngle;
      if (rigidSpec->inverse) work.axisAngle->second = -work.axisAngle->second;
    }
    stats.pose = *work.rigid;
  } else {
    requireTimeProperty(*reader, source.name(), deskew->timeProperty);
    work.timeRange = deskew->timeRange.value_or(scan.timeRange);
    if (!(work.timeRange[1] != work.timeRange[0]) || !std::isfinite(work.timeRange[0]) ||
        !std::isfinite(work.timeRange[1])) {
      badJob("the time range [" + std::to_string(work.timeRange[0]) + ", " +
             std::to_string(work.timeRange[1]) +
             "] is empty or not finite: de-skew needs T1 != T0 (give --time-range T0,T1)");
    }
    if (!std::isfinite(work.timeRange[1] - work.timeRange[0])) {
      const std::string range = "[" + shortText(work.timeRange[0]) + ", " +
                                shortText(work.timeRange[1]) + "]";
      if (deskew->timeRange) badJob("the time range " + range + " is wider than double range");
      throw Error(Error::Kind::Input,
                  source.name() + ": the times of '" + deskew->timeProperty + "' span " + range +
                      ", wider than double range: give --time-range T0,T1");
    }
    stats.timeRange = work.timeRange;
    work.deskewHost.emplace(deskew->start, deskew->end);
  }
  if (options.check && deskew) {
    EngineOptions cpuOptions;
    cpuOptions.backend = Backend::Cpu;
    work.cpu = std::make_unique<Engine>(cpuOptions);
  }

  OutputFile out(options.output);
  stats.outputName = out.name();
  auto writer = openWriter(out, *reader, options.format, stats.outputFormat);

  // Three chunks circulate: one being read, one transformed, one written.
  constexpr std::size_t kChunks = 3;
  Channel<std::unique_ptr<io::Chunk>> free(kChunks), toWork(kChunks), toWrite(kChunks);
  for (std::size_t i = 0; i < kChunks; ++i) free.push(std::make_unique<io::Chunk>());
  Failure failure;
  failure.abortAll = [&] {
    free.abort();
    toWork.abort();
    toWrite.abort();
  };

  std::thread readerThread([&] {
    try {
      for (;;) {
        std::unique_ptr<io::Chunk> chunk;
        if (!free.pop(chunk)) return;
        const auto t = Clock::now();
        const bool more = reader->read(*chunk, options.chunkPoints);
        stats.readSeconds += secondsSince(t);
        if (!more) break;
        if (!toWork.push(std::move(chunk))) return;
      }
      toWork.close();
    } catch (...) {
      failure.set(std::current_exception());
    }
  });
  std::atomic<bool> written{false};
  std::thread writerThread([&] {
    try {
      std::unique_ptr<io::Chunk> chunk;
      while (toWrite.pop(chunk)) {
        const auto t = Clock::now();
        writer->write(*chunk);
        stats.writeSeconds += secondsSince(t);
        if (!free.push(std::move(chunk))) return;
      }
      {
        std::lock_guard lock(failure.mutex);
        if (failure.first) return;
      }
      const auto t = Clock::now();
      writer->finish();
      stats.writeSeconds += secondsSince(t);
      written = true;
    } catch (...) {
      failure.set(std::current_exception());
    }
  });

  try {
    std::unique_ptr<io::Chunk> chunk;
    auto lastReport = Clock::now();
    while (toWork.pop(chunk)) {
      const auto t = Clock::now();
      work.process(*chunk);
      stats.transformSeconds += secondsSince(t);
      if (chunk->hasPositions()) stats.points += chunk->size();
      if (!toWrite.push(std::move(chunk))) break;
      if (options.progress && secondsSince(lastReport) >= 0.2) {
        lastReport = Clock::now();
        options.progress(Progress{stats.points, layout.count, source.bytesRead(), source.size(),
                                  secondsSince(started), false});
      }
    }
    toWrite.close();
  } catch (...) {
    failure.set(std::current_exception());
  }
  readerThread.join();
  writerThread.join();

  if (failure.first) {
    try {
      std::rethrow_exception(failure.first);
    } catch (const Error& e) {
      if (!out.startedStreaming()) throw;
      throw Error(e.kind(), std::string(e.what()) + " (the output on " + out.name() +
                                " is incomplete)");
    }
  }
  if (!written) throw Error(Error::Kind::Io, "the output was not finished");
  out.commit();
  stats.bytesRead = source.bytesRead();
  stats.bytesWritten = out.bytesWritten();
  stats.totalSeconds = secondsSince(started);
  if (options.progress) {
    options.progress(Progress{stats.points, layout.count, stats.bytesRead, source.size(),
                              stats.totalSeconds, true});
  }
  return stats;
}

}  // namespace vkrot::pointcloud
