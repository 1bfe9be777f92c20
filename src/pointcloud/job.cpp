#include "pointcloud/job.hpp"

#include "pointcloud/channel.hpp"
#include "pointcloud/chunk_transform.hpp"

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

#include "io/counting_source.hpp"
#include "io/format_writer.hpp"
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
using detail::Clock;
using detail::secondsSince;
using detail::shortText;

[[noreturn]] void badJob(const std::string& message) {
  throw Error(Error::Kind::InvalidArgument, message);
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

// `clock`: check every point's time against the trajectory (Error(Input) naming the first
// outside it) before any output is written.
Scan firstPass(const std::string& path, bool centroid, const std::string* timeProperty,
               std::size_t chunkPoints, const detail::TrajectoryClock* clock = nullptr) {
  io::FileSource source{std::filesystem::path(path)};
  auto reader = io::openReader(source);
  if (timeProperty) requireTimeProperty(*reader, source.name(), *timeProperty);
  if (clock) requireTimeProperty(*reader, source.name(), clock->spec.timeProperty);
  io::Chunk chunk;
  std::vector<double> times, rel;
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
    if (clock) clock->pointTimes(source.name(), chunk, times, rel);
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
    io::writeEmptyPly(out, *ply, "written by vkrot from an empty input");
    stats.outputFormat = "ply " + std::string(io::plyFormatName(*ply));
  }
  out.commit();
  stats.bytesWritten = out.bytesWritten();
}

// The trajectory's own checks, before any file is opened (Error(InvalidArgument)).
void checkTrajectory(const TrajectorySpec& t) {
  if (t.times.size() != t.poses.size()) {
    badJob("the trajectory has " + std::to_string(t.times.size()) + " times but " +
           std::to_string(t.poses.size()) + " poses");
  }
  if (t.times.size() < 2) badJob("the trajectory needs at least 2 poses");
  for (std::size_t i = 0; i < t.times.size(); ++i) {
    if (!std::isfinite(t.times[i]) || (i > 0 && !(t.times[i] > t.times[i - 1]))) {
      badJob("the trajectory's times must be finite and strictly increasing (pose " +
             std::to_string(i) + ")");
    }
    const Pose& p = t.poses[i];
    const glm::dquat& q = p.rotation;
    if (!std::isfinite(q.x + q.y + q.z + q.w) || (q.x == 0 && q.y == 0 && q.z == 0 && q.w == 0) ||
        !std::isfinite(p.translation.x + p.translation.y + p.translation.z)) {
      badJob("the trajectory's pose " + std::to_string(i) + " is zero or not finite");
    }
  }
  if (!(t.timeUnit > 0) || !std::isfinite(t.timeUnit) || !std::isfinite(t.timeBase)) {
    badJob("the time unit must be positive and the time base finite");
  }
  if (t.timeProperty.empty()) badJob("the trajectory needs the points' time property");
}

}  // namespace

glm::dquat RigidSpec::quaternion() const {
  if (const auto* aa = std::get_if<AxisAngle>(&rotation)) {
    if (aa->axis == glm::dvec3(0.0) && aa->angle != 0) {
      badJob("the rotation's axis is zero with a non-zero angle");
    }
    return ref::fromAxisAngle(aa->axis, aa->angle);
  }
  return std::get<glm::dquat>(rotation);
}

Pose RigidSpec::resolve(const glm::dvec3& centroid) const {
  const glm::dvec3 c = centerAtCentroid ? centroid : center.value_or(glm::dvec3(0.0));
  Pose pose = Pose::aboutCenter(quaternion(), c);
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
  const auto* trajectory = std::get_if<TrajectorySpec>(&options.transform);
  std::optional<detail::TrajectoryClock> clock;
  if (trajectory) {
    checkTrajectory(*trajectory);
    clock.emplace(*trajectory);
  }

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
  // Standard output cannot be taken back: check every point's time first when the input is a
  // file (a file output is all or nothing anyway).
  if (clock && isStdStream(options.output) && !isStdStream(options.input)) {
    io::FileSource probe{std::filesystem::path(options.input)};
    if (probe.size() && *probe.size() > 0) {
      const auto t = Clock::now();
      firstPass(options.input, false, nullptr, options.chunkPoints, &*clock);
      stats.firstPassSeconds = secondsSince(t);
    }
  }

  io::CountingSource source(options.input);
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
  stats.inputFormat = io::formatName(*reader);

  detail::ChunkTransform work(engine, source.name(), layout, reader->format() == io::FileFormat::Xyz, stats);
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
    if (const auto* aa = std::get_if<AxisAngle>(&rigidSpec->rotation)) {
      // The inverse of a rotation about k by a is the rotation about k by -a.
      work.axisAngle = std::make_pair(aa->axis, rigidSpec->inverse ? -aa->angle : aa->angle);
    }
    stats.pose = *work.rigid;
  } else if (trajectory) {
    requireTimeProperty(*reader, source.name(), trajectory->timeProperty);
    work.trajectory = trajectory;
    work.clock.emplace(*trajectory);
    work.track.emplace(clock->keyTimes, trajectory->poses);
    if (trajectory->rotation == KeyframeRotation::Spline) {
      std::vector<glm::dquat> rotations;
      for (const Pose& p : trajectory->poses) rotations.push_back(p.rotation);
      work.spline.emplace(ref::solveRotationSpline(clock->keyTimes, rotations));
      if (!work.spline->converged) {
        badJob("the rotation spline through the trajectory's poses did not converge (poses turning fast "
               "between very uneven gaps); de-skew without the spline");
      }
    }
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
  if (options.check && (deskew || trajectory)) {
    EngineOptions cpuOptions;
    cpuOptions.backend = Backend::Cpu;
    work.cpu = std::make_unique<Engine>(cpuOptions);
  }

  OutputFile out(options.output);
  stats.outputName = out.name();
  auto writer = io::openWriterFor(out, *reader, options.format, stats.outputFormat);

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
  stats.bytesRead = source.bytesRead();
  // The last report comes before the commit, so that a callback that throws leaves no output.
  if (options.progress) {
    options.progress(Progress{stats.points, layout.count, stats.bytesRead, source.size(),
                              secondsSince(started), true});
  }
  out.commit();
  stats.bytesWritten = out.bytesWritten();
  stats.totalSeconds = secondsSince(started);
  return stats;
}

}  // namespace vkrot::pointcloud
