#include "commands.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cfloat>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <optional>
#include <span>

#include "check.hpp"
#include "flags.hpp"
#include "io.hpp"
#include "report.hpp"
#include "remote.hpp"
#include "text_format.hpp"
#include "rotate_trajectory.hpp"
#include "io/output_file.hpp"
#include "pointcloud/job.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::cli {
namespace {

// ---- shared pieces of the commands

Engine makeEngine(Backend backend, const CommonOptions& common) {
  EngineOptions options;
  options.backend = backend;
  options.device = common.device;
  return Engine(options);
}

// Reading a terminal looks like a hang; say what is expected.
void readInputHint(const std::string& path, const char* what) {
  if (io::isStdStream(path) && ::isatty(STDIN_FILENO)) {
    std::fprintf(stderr, "vkrot: reading %s from standard input (end with Ctrl-D)\n", what);
  }
}

std::string describeSource(const std::string& name, std::uint64_t size, std::size_t rows,
                           const char* what) {
  return name + ": " + bytes(size) + ", " + count(rows, what);
}

const char* deviationLabel(const Engine& engine) {
  return engine.backend() == Backend::Vulkan ? "|gpu - cpu|" : "|engine - reference|";
}

template <class T>
bool allFinite(const T& v) {
  for (int i = 0; i < T::length(); ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

// A uniform quaternion flag: the components as given (w, x, y, z), normalised in double, and
// that unit quaternion rounded to float for the engine. Normalising in double first lets any
// scale through (1e-50 or 1e300 would not survive float); the engine's own normalisation of
// the float q in double then changes it by a rounding at most.
struct QuatFlag {
  std::array<double, 4> given;
  glm::dquat unit;
  glm::quat q;
};

QuatFlag quatFlag(const FlagValue& f) {
  const auto order = f.flag.ends_with("xyzw") ? QuatOrder::Xyzw : QuatOrder::Wxyz;
  QuatFlag out;
  out.given = parseQuaternion(f.flag, f.value, order);
  const auto& c = out.given;
  out.unit = ref::normalize(ref::quatFromWxyz<double>(c[0], c[1], c[2], c[3]));
  out.q = ref::quatFromWxyz<float>(static_cast<float>(out.unit.w), static_cast<float>(out.unit.x),
                                   static_cast<float>(out.unit.y), static_cast<float>(out.unit.z));
  return out;
}

// ---- rotate

// Components of a comma-separated list of numbers, however many.
std::size_t listLength(std::string_view value) {
  return static_cast<std::size_t>(std::count(value.begin(), value.end(), ',')) + 1;
}

glm::dvec3 vec3Flag(const std::string& flag, const std::string& value) {
  const auto v = parseDoubleList(flag, value, 3, "x,y,z");
  return glm::dvec3(v[0], v[1], v[2]);
}

struct Rotation {
  glm::dquat q = ref::quatFromWxyz(1.0, 0.0, 0.0, 0.0);  // unit, in double
  glm::dvec3 translation{0.0};                            // from a 4x4 --matrix
  std::string description;                                // for --stats
  std::optional<std::pair<glm::dvec3, double>> axisAngle;  // axis-angle flags: Rodrigues kernel
};

Rotation eulerRotation(const FlagValue& f) {
  // [i:|e:]SEQ:A,B,C
  std::string value = f.value;
  bool intrinsic = true;
  std::string prefix;
  if (value.size() > 2 && value[1] == ':' && (value[0] == 'e' || value[0] == 'i' ||
                                               value[0] == 'E' || value[0] == 'I')) {
    intrinsic = std::tolower(static_cast<unsigned char>(value[0])) == 'i';
    value = value.substr(2);
  }
  const auto colon = value.find(':');
  if (colon == std::string::npos) {
    throw UsageError(f.flag + ": expected [i:|e:]SEQ:A,B,C, e.g. zyx:30,0,0 (got " +
                     quoteToken(f.value) + ")");
  }
  std::string axes = value.substr(0, colon);
  std::transform(axes.begin(), axes.end(), axes.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  ref::EulerSequence seq;
  if (!ref::parseEulerSequence(axes, intrinsic, seq)) {
    throw UsageError(f.flag + ": " + quoteToken(value.substr(0, colon)) +
                     " is not an axis sequence; use one of xyz, xzy, yxz, yzx, zxy, zyx, xyx, "
                     "xzx, yxy, yzy, zxz, zyz");
  }
  const bool degrees = f.flag == "--euler-deg";
  const auto a = parseDoubleList(f.flag, value.substr(colon + 1), 3, "a,b,c");
  const double scale = degrees ? std::numbers::pi / 180 : 1.0;
  Rotation r;
  r.q = Pose::fromEuler(seq, glm::dvec3(a[0], a[1], a[2]) * scale).rotation;
  r.description = "Euler " + ref::toString(seq) + " (" + shortest(a[0]) + ", " + shortest(a[1]) +
                  ", " + shortest(a[2]) + (degrees ? ") deg" : ") rad");
  return r;
}

Rotation matrixRotation(const FlagValue& f) {
  const std::size_t n = listLength(f.value);
  if (n != 9 && n != 16) {
    throw UsageError(f.flag + ": expected 9 (3x3) or 16 (4x4) row-major values, found " +
                     std::to_string(n));
  }
  const auto m = parseDoubleList(f.flag, f.value, n, n == 9 ? "m00,...,m22" : "m00,...,m33");
  Pose pose;
  try {
    pose = Pose::fromMatrix(m);
  } catch (const Error& e) {
    throw UsageError(f.flag + ": " + e.what());
  }
  Rotation r;
  r.q = pose.rotation;
  r.translation = pose.translation;
  const auto aa = ref::toAxisAngle(r.q);
  r.description = std::string(n == 9 ? "3x3" : "4x4") + " matrix: " +
                  printf1("%.9g", aa.angle * 180 / std::numbers::pi) + " deg about " +
                  vec3Text(aa.axis) + (n == 16 ? ", then translation " + vec3Text(r.translation) : "");
  return r;
}

Rotation rotationFromFlags(const std::vector<FlagValue>& flags) {
  if (flags.size() != 1) {
    std::string given;
    for (std::size_t i = 0; i < flags.size(); ++i) {
      given += (i == 0 ? "" : i + 1 == flags.size() ? " and " : ", ") + flags[i].flag;
    }
    throw UsageError(std::string("rotate: ") +
                     (flags.empty() ? "no rotation given" : given + " given") +
                     "; give exactly one of --quat-wxyz, --quat-xyzw, --axis-angle-deg, "
                     "--axis-angle-rad, --matrix, --euler-deg, --euler-rad (or de-skew with "
                     "--start-quat-wxyz and --end-quat-wxyz)");
  }
  const FlagValue& f = flags.front();
  if (f.flag == "--matrix") return matrixRotation(f);
  if (f.flag.starts_with("--euler")) return eulerRotation(f);
  Rotation r;
  if (f.flag == "--quat-wxyz" || f.flag == "--quat-xyzw") {
    const QuatFlag quat = quatFlag(f);
    const auto& c = quat.given;
    r.q = quat.unit;
    const auto aa = ref::toAxisAngle(quat.unit);
    r.description = "quaternion (w, x, y, z) = (" + shortest(c[0]) + ", " + shortest(c[1]) + ", " +
                    shortest(c[2]) + ", " + shortest(c[3]) + "), i.e. " +
                    printf1("%.9g", aa.angle * 180 / std::numbers::pi) + " deg about " +
                    vec3Text(aa.axis) + "; q p q^-1 kernel";
  } else {
    const auto unit = f.flag == "--axis-angle-deg" ? AngleUnit::Degrees : AngleUnit::Radians;
    const auto aa = parseAxisAngle(f.flag, f.value, unit);
    const glm::dvec3 axis(aa.axis[0], aa.axis[1], aa.axis[2]);
    r.q = ref::fromAxisAngle(axis, aa.radians);  // a zero axis comes only with a zero angle
    r.axisAngle = std::make_pair(axis, aa.radians);
    r.description =
        "axis " + vec3Text(axis) + ", " +
        (unit == AngleUnit::Degrees ? shortest(aa.angle) + " deg (" + shortest(aa.radians) + " rad)"
                                    : shortest(aa.angle) + " rad") +
        "; Rodrigues kernel";
  }
  return r;
}

pointcloud::OutputFormat outputFormat(const std::optional<std::string>& value) {
  using F = pointcloud::OutputFormat;
  if (!value) return F::Same;
  std::string v = *value;
  std::transform(v.begin(), v.end(), v.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (v == "ascii") return F::PlyAscii;
  if (v == "binary" || v == "binary_little_endian") return F::PlyBinaryLittleEndian;
  if (v == "binary_big_endian") return F::PlyBinaryBigEndian;
  if (v == "xyz") return F::Xyz;
  throw UsageError("--format: " + quoteToken(*value) +
                   " is not a format; use ascii, binary (= binary_little_endian), "
                   "binary_little_endian, binary_big_endian or xyz");
}

Pose deskewPose(const RotateOptions& o, const char* which) {
  const std::string quatFlagName = std::string("--") + which + "-quat-wxyz";
  const std::string translateFlag = std::string("--") + which + "-translate";
  std::optional<FlagValue> quat;
  glm::dvec3 t(0.0);
  for (const FlagValue& f : o.deskew) {
    if (f.flag == quatFlagName) quat = f;
    if (f.flag == translateFlag) t = vec3Flag(f.flag, f.value);
  }
  if (!quat) {
    throw UsageError("de-skew needs both --start-quat-wxyz and --end-quat-wxyz (" + quatFlagName +
                     " is missing)");
  }
  return Pose::fromRotation(quatFlag(*quat).unit, t);
}

class ProgressLine {
 public:
  void operator()(const pointcloud::Progress& p) {
    std::string line = "\rvkrot: " + count(p.points);
    if (p.totalPoints) {
      line += " / " + count(*p.totalPoints) + " points";
      if (*p.totalPoints > 0) {
        line += printf1(" (%.0f%%)", 100.0 * static_cast<double>(p.points) /
                                         static_cast<double>(*p.totalPoints));
      }
    } else {
      line += " points";
    }
    if (p.seconds > 0) {
      line += printf1(", %.1f MB/s", static_cast<double>(p.bytesRead) / 1e6 / p.seconds);
    }
    line += p.done ? printf1(", %.2f s\n", p.seconds) : std::string("   ");
    std::fputs(line.c_str(), stderr);
    std::fflush(stderr);
  }
};

}  // namespace

int runRotate(const RotateOptions& o) {
  Stopwatch clock;
  const Backend backend = parseBackend(o.common.backend);

  pointcloud::JobOptions job;
  job.input = o.input;
  job.output = o.output;
  job.format = outputFormat(o.format);
  job.check = o.check;
  job.roundIntegerPositions = o.roundIntegerPositions;
  if (o.chunkPoints > 0) job.chunkPoints = o.chunkPoints;
  std::string description;

  if (o.trajectory || o.timeUnit || o.timeBase || o.spline) {
    job.transform = trajectorySpec(o, description);
  } else if (!o.deskew.empty() || o.timeProperty || o.timeRange) {
    if (!o.rotations.empty() || o.translate || o.center || o.inverse) {
      throw UsageError(
          "de-skew (--start-*/--end-*) is its own transform: do not combine it with a rotation "
          "flag, --translate, --center or --inverse");
    }
    if (o.deskew.empty()) {
      throw UsageError("--time-property and --time-range need --start-quat-wxyz and "
                       "--end-quat-wxyz (or, for --time-property, --trajectory FILE)");
    }
    pointcloud::DeskewSpec spec;
    spec.start = deskewPose(o, "start");
    spec.end = deskewPose(o, "end");
    if (!o.timeProperty) {
      throw UsageError("de-skew needs --time-property NAME (the per-point time)");
    }
    spec.timeProperty = *o.timeProperty;
    if (o.timeRange) {
      const auto r = parseDoubleList("--time-range", *o.timeRange, 2, "t0,t1");
      if (r[0] == r[1]) throw UsageError("--time-range: T0 and T1 must differ");
      spec.timeRange = std::array<double, 2>{r[0], r[1]};
    }
    description = "de-skew by the per-point time '" + spec.timeProperty + "'";
    job.transform = spec;
  } else {
    const Rotation rotation = rotationFromFlags(o.rotations);
    pointcloud::RigidSpec spec;
    if (rotation.axisAngle) {
      spec.rotation = pointcloud::AxisAngle{rotation.axisAngle->first, rotation.axisAngle->second};
    } else {
      spec.rotation = rotation.q;
    }
    spec.translation = rotation.translation;
    description = rotation.description;
    if (o.translate) {
      spec.translation += vec3Flag("--translate", *o.translate);
      description += ", translate " + vec3Text(vec3Flag("--translate", *o.translate));
    }
    if (o.center) {
      if (*o.center == "centroid") {
        spec.centerAtCentroid = true;
        description += ", about the centroid";
      } else {
        spec.center = vec3Flag("--center", *o.center);
        description += ", about " + vec3Text(*spec.center);
      }
    }
    spec.inverse = o.inverse;
    if (o.inverse) description = "the inverse of: " + description;
    job.transform = spec;
  }

  if (o.progress || ::isatty(STDERR_FILENO)) job.progress = ProgressLine();
  job.warning = [](const std::string& message) {
    std::fprintf(stderr, "vkrot: warning: %s\n", message.c_str());
  };
  readInputHint(o.input, "points");
  if (o.remote) return runRotateRemote(o, job);
  Engine engine = makeEngine(backend, o.common);
  const double initSeconds = clock.lap();
  const pointcloud::JobStats stats = pointcloud::run(engine, job);

  if (stats.integerPositions) {
    std::fprintf(stderr,
                 "vkrot rotate: integer positions rounded to whole numbers; the largest rounding "
                 "is %s (vertex %llu)\n",
                 shortest(stats.integerRoundingMax).c_str(),
                 static_cast<unsigned long long>(stats.integerRoundingWorst));
  }
  std::string checkText;
  if (o.check) {
    // Rigid: every point against the exact result, each with its own bound (JobStats); de-skew:
    // the device's rotation against the CPU reference's.
    const bool along = std::holds_alternative<pointcloud::TrajectorySpec>(job.transform);
    const bool deskew = along || std::holds_alternative<pointcloud::DeskewSpec>(job.transform);
    const auto* trajectory = std::get_if<pointcloud::TrajectorySpec>(&job.transform);
    const double bound = !along ? pointcloud::kDeskewCheckBoundEps
                         : trajectory->rotation == KeyframeRotation::Spline ? pointcloud::kTrajectorySplineCheckBoundEps
                                                                            : pointcloud::kTrajectoryCheckBoundEps;
    checkText = "max " +
                std::string(deskew ? deviationLabel(engine) : "|result - exact|") + " = " +
                printf1("%.3g", stats.checkMaxAbs) + " absolute, " +
                printf1("%.3g", stats.checkMaxRel) + " FLT_EPSILON*|p|; " +
                (deskew ? "bound " + printf1("%.3g", bound)
                        : printf1("%.0f", 100 * stats.checkMaxBoundUse) + "% of the bound") +
                ": ok";
  }
  if (o.stats) {
    Report report("vkrot rotate: " + count(stats.points, "point") + " by " + description);
    report.info("backend", engine.describe());
    report.info("formats", stats.inputFormat + " -> " + stats.outputFormat +
                               (stats.hasNormals ? " (normals rotated)" : ""));
    if (stats.centroid) report.info("centroid", vec3Text(*stats.centroid));
    if (stats.timeRange) {
      report.info("time range", "[" + shortest((*stats.timeRange)[0]) + ", " +
                                    shortest((*stats.timeRange)[1]) + "]");
    }
    report.step("engine init", initSeconds, {});
    if (stats.firstPassSeconds > 0) report.step("first pass", stats.firstPassSeconds, {});
    report.step("read+parse", stats.readSeconds,
                stats.inputName + ": " + bytes(stats.bytesRead) +
                    throughput(stats.bytesRead, stats.readSeconds));
    report.step("rotate", stats.transformSeconds,
                rate(static_cast<double>(stats.points), stats.transformSeconds, "points"));
    if (o.check) report.step("check", stats.checkSeconds, checkText);
    report.step("write", stats.writeSeconds, stats.outputName + ": " + bytes(stats.bytesWritten));
    report.step("total", clock.total(),
                "(read, rotate and write overlap)" + throughput(stats.bytesRead, clock.total()));
    report.print();
  } else if (o.check) {
    std::fprintf(stderr, "vkrot rotate --check: %s\n", checkText.c_str());
  }
  return kExitOk;
}

// ---- slerp

namespace {

std::string quatText(const glm::quat& q) { return tuple4Text(q.w, q.x, q.y, q.z); }

const FlagValue* oneOf(const std::vector<FlagValue>& flags, const char* what) {
  if (flags.size() > 1) {
    throw UsageError("slerp: " + flags[0].flag + " and " + flags[1].flag +
                     " both given; give one " + what + " quaternion");
  }
  return flags.empty() ? nullptr : &flags.front();
}

}  // namespace

namespace {

// What slerp computes: one arc (from the flags) or one pair per input line.
struct SlerpInputs {
  bool uniform = false;
  std::vector<glm::quat> q0, q1;
  std::vector<float> t;
  std::optional<Input> input;  // element-wise: the whole input
  std::string_view text;
  std::string source;
};

const char* slerpLayout(const SlerpOptions& o) {
  return o.xyzw ? "x0 y0 z0 w0 x1 y1 z1 w1 t" : "w0 x0 y0 z0 w1 x1 y1 z1 t";
}

// --from-*, --to-* and --t: one arc, many t.
void readSlerpFlags(const SlerpOptions& o, const FlagValue* from, const FlagValue* to,
                    SlerpInputs& in) {
  if (!from || !to || !o.t) {
    std::string missing;
    const auto add = [&](const char* flag) {
      missing += (missing.empty() ? " " : ", ") + std::string(flag);
    };
    if (!from) add("--from-wxyz (or --from-xyzw)");
    if (!to) add("--to-wxyz (or --to-xyzw)");
    if (!o.t) add("--t");
    throw UsageError("slerp: missing" + missing +
                     "; give --from-*, --to-* and --t together, or none of them and input "
                     "lines '" +
                     slerpLayout(o) + "'");
  }
  if (!o.input.empty()) {
    throw UsageError("slerp: the input '" + o.input +
                     "' cannot be combined with --from-*/--to-*/--t; give one or the other");
  }
  in.q0.push_back(quatFlag(*from).q);
  in.q1.push_back(quatFlag(*to).q);
  in.t = parseFloatList("--t", *o.t);
}

// Input lines "q0 q1 t": one pair per line.
void readSlerpLines(const SlerpOptions& o, SlerpInputs& in) {
  readInputHint(o.input, "slerp lines");
  in.input.emplace(o.input);
  in.source = in.input->name();
  in.text = in.input->text();
  RowReader reader(in.text, in.source, 9, slerpLayout(o));
  const std::size_t rows = reader.maxRows();
  in.q0.reserve(rows);
  in.q1.reserve(rows);
  in.t.reserve(rows);
  std::array<float, 9> v{};
  while (reader.next(v)) {
    const auto quat = [&](std::size_t at) {
      return o.xyzw ? ref::quatFromXyzw<float>(v[at], v[at + 1], v[at + 2], v[at + 3])
                    : ref::quatFromWxyz<float>(v[at], v[at + 1], v[at + 2], v[at + 3]);
    };
    in.q0.push_back(quat(0));
    in.q1.push_back(quat(4));
    in.t.push_back(v[8]);
    for (const glm::quat* q : {&in.q0.back(), &in.q1.back()}) {
      if (q->x == 0 && q->y == 0 && q->z == 0 && q->w == 0) {
        throw Error(Error::Kind::Input, in.source + ":" + std::to_string(reader.line()) + ": " +
                                            (q == &in.q0.back() ? "q0" : "q1") +
                                            " is the zero quaternion, which is not a rotation");
      }
    }
  }
}

// Every result finite, else an error naming the t (flags) or the line (input).
void requireFiniteSlerps(const SlerpInputs& in, const std::vector<glm::quat>& out) {
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (allFinite(glm::vec4(out[i].x, out[i].y, out[i].z, out[i].w))) continue;
    if (in.uniform) {
      throw UsageError("--t: t = " + shortest(in.t[i]) + " gives a non-finite quaternion");
    }
    throw Error(Error::Kind::Input, in.source + ":" + std::to_string(lineOfRow(in.text, i)) +
                                        ": the interpolated quaternion is not finite");
  }
}

// --check: the text of the measurement; CheckFailed beyond the bound.
std::string checkSlerps(const SlerpInputs& in, const std::vector<glm::quat>& out,
                        SlerpPath path) {
  const QuatDeviation deviation = in.uniform
                                      ? checkSlerpArc(in.q0[0], in.q1[0], in.t, out, path)
                                      : checkSlerpEach(in.q0, in.q1, in.t, out, path);
  const std::string text =
      "max angle to the exact (double) slerp " + printf1("%.3g", deviation.maxAngle) + " rad, " +
      printf1("%.0f", 100 * deviation.maxBoundUse) + "% of its bound (" +
      printf1("%g", bounds::kSlerpAngle) + " rad for t in [-0.5, 1.5]), max ||q| - 1| " +
      printf1("%.3g", deviation.maxNormEps) + " FLT_EPSILON (bound " +
      printf1("%g", bounds::kSlerpNormEps) + "): ";
  if (!deviation.withinBound()) {
    throw CheckFailed("--check failed: " + text + "exceeded; nothing was written");
  }
  return text + "ok";
}

// The results, one quaternion per line, all or nothing; returns the bytes written.
std::uint64_t writeSlerps(const SlerpOptions& o, const std::vector<glm::quat>& out,
                          std::string& outputName) {
  io::OutputFile output(o.output);
  RowWriter rows(output);
  for (const glm::quat& q : out) {
    const float wxyz[4] = {q.w, q.x, q.y, q.z};
    const float xyzw[4] = {q.x, q.y, q.z, q.w};
    rows.writeRow(o.xyzw ? xyzw : wxyz);
  }
  rows.flush();
  output.commit();
  outputName = output.name();
  return output.bytesWritten();
}

struct SlerpTimes {
  double parse = 0, init = 0, slerp = 0, check = 0, write = 0;
};

void reportSlerp(const SlerpOptions& o, const SlerpInputs& in, const std::string& backendText,
                 const SlerpTimes& times, const std::string& checkText,
                 const std::string& outputName, std::uint64_t written, double total) {
  const char* pathName = o.direct ? "direct path" : "shortest path";
  const std::size_t n = in.t.size();
  Report report(in.uniform ? "vkrot slerp: " + count(n, "value") + " of t on one arc " +
                                 quatText(in.q0[0]) + " -> " + quatText(in.q1[0]) +
                                 " (w, x, y, z, normalised), " + pathName
                           : "vkrot slerp: " + count(n, "element-wise interpolation") + ", " +
                                 pathName);
  report.info("backend", backendText);
  report.step(in.uniform ? "parse" : "read+parse", times.parse,
              in.uniform ? std::string()
                         : describeSource(in.source, in.text.size(), n, "line") +
                               throughput(in.text.size(), times.parse));
  report.step("engine init", times.init, {});
  report.step("slerp", times.slerp, rate(static_cast<double>(n), times.slerp, "slerps"));
  if (o.check) report.step("check", times.check, checkText);
  report.step("write", times.write, outputName + ": " + bytes(written));
  report.step("total", total, {});
  report.print();
}

}  // namespace

int runSlerp(const SlerpOptions& o) {
  Stopwatch clock;
  const Backend backend = parseBackend(o.common.backend);
  const auto path = o.direct ? SlerpPath::Direct : SlerpPath::Shortest;
  const FlagValue* from = oneOf(o.from, "start");
  const FlagValue* to = oneOf(o.to, "end");
  SlerpInputs in;
  in.uniform = from || to || o.t;
  if (in.uniform) {
    readSlerpFlags(o, from, to, in);
  } else {
    readSlerpLines(o, in);
  }
  SlerpTimes times;
  times.parse = clock.lap();

  std::optional<Engine> engine;
  if (!o.remote) engine.emplace(makeEngine(backend, o.common));
  times.init = clock.lap();

  std::vector<glm::quat> out(in.t.size());
  std::string backendText;
  if (o.remote) {
    backendText = remoteSlerp(*o.remote, in.uniform, in.q0, in.q1, in.t, out, path);
  } else {
    backendText = engine->describe();
    if (!in.t.empty()) {
      if (in.uniform) {
        engine->slerp(in.q0[0], in.q1[0], in.t, out, path);
      } else {
        engine->slerp(in.q0, in.q1, in.t, out, path);
      }
    }
  }
  times.slerp = clock.lap();
  requireFiniteSlerps(in, out);

  const std::string checkText = o.check ? checkSlerps(in, out, path) : std::string();
  times.check = clock.lap();

  // Written only now that every row is known: standard output then gets all or nothing.
  std::string outputName;
  const std::uint64_t written = writeSlerps(o, out, outputName);
  times.write = clock.lap();

  if (o.stats) {
    reportSlerp(o, in, backendText, times, checkText, outputName, written, clock.total());
  } else if (o.check) {
    std::fprintf(stderr, "vkrot slerp --check: %s\n", checkText.c_str());
  }
  return kExitOk;
}

// ---- devices

int runDevices(const DevicesOptions& o) {
  const Backend backend = parseBackend(o.common.backend);
  if (backend == Backend::Cpu || backend == Backend::CpuFast) {
    const Engine engine = makeEngine(backend, o.common);
    std::printf("backend %s: %s; no Vulkan device is used\n", toString(backend),
                engine.describe().c_str());
    return kExitOk;
  }
  {
    // The SIMD target the fast path dispatches to on this CPU (chosen at run time).
    EngineOptions fastOptions;
    fastOptions.backend = Backend::CpuFast;
    std::printf("CPU fast path (--backend cpu-fast; auto without a hardware GPU): %s\n",
                Engine(fastOptions).describe().c_str());
  }
  {
    EngineOptions autoOptions;
    autoOptions.backend = Backend::Auto;
    autoOptions.device = o.common.device;
    const BackendChoice choice = resolveBackend(autoOptions);
    std::printf("--backend auto would use: %s (%s)\n", toString(choice.backend),
                choice.reason.c_str());
  }
  // The engine applies VKROT_DEVICE when no --device is given (EngineOptions::device).
  const std::string selector =
      o.common.device.empty()
          ? std::string("the default: $VKROT_DEVICE when set, else automatic: discrete GPU, then "
                        "integrated, then any other")
          : "--device '" + o.common.device + "'";
  const std::vector<DeviceInfo> devices = listDevices(o.common.device);
  std::printf("Vulkan devices (%zu; selector %s):\n", devices.size(), selector.c_str());
  const DeviceInfo* chosen = nullptr;
  for (const DeviceInfo& d : devices) {
    if (d.chosen) chosen = &d;
    std::printf("%s %u  %s\n", d.chosen ? "*" : " ", d.index, d.name.c_str());
    std::printf("     type %s; driver %s; Vulkan %s\n", d.type.c_str(), d.driver.c_str(),
                apiVersionString(d.apiVersion).c_str());
    std::printf("     maxStorageBufferRange %s; maxWorkGroupCount %s; maxWorkGroupInvocations %u\n",
                bytes(d.maxStorageBufferRange).c_str(), count(d.maxWorkGroupCount).c_str(),
                d.maxWorkGroupInvocations);
    std::printf("     subgroup size %u; device-local memory %s\n", d.subgroupSize,
                bytes(d.deviceLocalBytes).c_str());
    if (!d.usable) std::printf("     unusable: %s\n", d.rejected.c_str());
  }
  if (!chosen) {
    std::fflush(stdout);
    throw Error(Error::Kind::NoDevice,
                devices.empty() ? std::string("no Vulkan devices found")
                                : "no usable Vulkan device matches the selector (" + selector +
                                      "); use an index or a name substring from the list above");
  }
  std::printf("* = the device vkrot uses with this selector: %u (%s)\n", chosen->index,
              chosen->name.c_str());
  return kExitOk;
}

}  // namespace vkrot::cli
