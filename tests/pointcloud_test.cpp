// vkrot_pointcloud: file-to-file jobs through pointcloud::run, on the CPU reference and the
// Vulkan device. Results are checked against vkrot::Pose in double on the values this test
// wrote; untouched bytes against the input's bytes, located here from the layout the test built.
#include <unistd.h>

#include <algorithm>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "io/ply.hpp"
#include "pointcloud/job.hpp"
#include "support/double_reference.hpp"
#include "support/engines.hpp"
#include "support/gpu_environment.hpp"
#include "support/io_helpers.hpp"
#include "support/ply_files.hpp"
#include "support/temp_dir.hpp"
#include "vkrot/error.hpp"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using vkrot::Engine;
using vkrot::Error;
using vkrot::Pose;
using vkrot::pointcloud::DeskewSpec;
using vkrot::pointcloud::JobOptions;
using vkrot::pointcloud::OutputFormat;
using vkrot::pointcloud::RigidSpec;
using vkrot::test::PlyElem;
using vkrot::test::PlyFile;
using vkrot::test::readAll;
using vkrot::test::readFile;
using vkrot::test::writeFile;

// A cloud with normals, colours and faces, as the tests' PLY writer builds it.
PlyFile cloud(const std::string& format, std::size_t n, unsigned seed, double offset = 0,
              const char* type = "float") {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> coord(-50, 50);
  PlyFile f;
  f.format = format;
  f.comments = {"comment made by vkrot's tests"};
  PlyElem v{"vertex",
            {{type, "x"}, {type, "y"}, {type, "z"}, {"float", "nx"}, {"float", "ny"},
             {"float", "nz"}, {"uchar", "red"}, {"uchar", "green"}, {"uchar", "blue"},
             {"float", "timestamp"}},
            {}};
  for (std::size_t i = 0; i < n; ++i) {
    glm::dvec3 p(coord(rng), coord(rng), coord(rng));
    if (std::string(type) == "float") p = glm::dvec3(glm::vec3(p));
    glm::vec3 nrm = glm::normalize(glm::vec3(coord(rng), coord(rng), coord(rng)));
    v.rows.push_back({p.x + offset, p.y - offset, p.z, nrm.x, nrm.y, nrm.z,
                      static_cast<double>(i % 256), 7, 200,
                      static_cast<double>(static_cast<float>(i) / static_cast<float>(n))});
  }
  f.elements = {v, {"face", {{"int", "vertex_indices", "uchar"}}, {{3, 0, 1, 2}, {3, 2, 1, 0}}}};
  return f;
}

// GpuTest's SetUp fails a test when there is no device; the validation checks are the
// environment's listener's (tests/support/gpu_environment.hpp), whatever a fixture overrides.
class PointcloudJob : public vkrot::test::GpuTest {
 protected:

  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::vector<std::string> files() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_.dir())) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  }

  // Writes `text` to `input` (in.ply), runs the job with it into out.ply, returns out.ply's bytes.
  std::string runJob(Engine& engine, const std::string& text, JobOptions job,
                     const std::string& input = "in.ply") {
    writeFile(path(input), text);
    job.input = path(input);
    job.output = path("out.ply");
    vkrot::pointcloud::run(engine, job);
    return readFile(path("out.ply"));
  }

  Engine& cpu() { return vkrot::test::cpuEngine(); }

  vkrot::test::TempDir dir_{"vkrot-pointcloud"};
};

RigidSpec someRotation() {
  RigidSpec spec;
  spec.rotation = vkrot::ref::quatFromWxyz(0.9, 0.1, -0.3, 0.2);
  spec.translation = glm::dvec3(1.5, -2, 30);
  return spec;
}

// R p + t of `pose` by the long-double oracle (tests/support/double_reference.hpp), not by
// Pose::apply, so a fault shared by Pose and the engine still shows.
glm::dvec3 exactApply(const Pose& pose, const glm::dvec3& p) {
  return vkrot::test::rigidExact(pose.rotation, pose.translation, p);
}

// Each output position within 8 eps |p| + eps |t| (plus output rounding) of the exact R p + t.
void expectTransformed(const std::vector<glm::dvec3>& in, const std::vector<glm::dvec3>& out,
                       const Pose& pose, double slack = 1) {
  ASSERT_EQ(in.size(), out.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    const glm::dvec3 want = exactApply(pose, in[i]);
    const double bound = slack * ((8 + 1) * FLT_EPSILON * glm::length(in[i]) +
                                  2 * FLT_EPSILON * (glm::length(pose.translation) + glm::length(want)));
    ASSERT_LE(glm::length(out[i] - want), bound) << "point " << i;
  }
}

TEST_F(PointcloudJob, EveryEncodingToEveryEncodingAndBack) {
  const char* formats[] = {"ascii", "binary_little_endian", "binary_big_endian"};
  const OutputFormat outs[] = {OutputFormat::PlyAscii, OutputFormat::PlyBinaryLittleEndian,
                               OutputFormat::PlyBinaryBigEndian};
  for (Engine* engine : {&cpu(), &gpu()}) {
    for (std::size_t j = 0; j < 3; ++j) {
      const char* from = formats[j];
      const std::string text = vkrot::test::plyText(cloud(from, 300, 1));
      const auto original = readAll(text);
      for (std::size_t k = 0; k < 3; ++k) {
        JobOptions job;
        job.transform = someRotation();
        job.format = outs[k];
        const std::string out = runJob(*engine, text, job);
        EXPECT_THAT(out, HasSubstr(std::string("format ") + formats[k] + " 1.0"));
        const auto got = readAll(out);
        expectTransformed(original.positions, got.positions, someRotation().resolve());
        // Back again with --inverse, to the input's encoding.
        JobOptions back;
        RigidSpec inverse = someRotation();
        inverse.inverse = true;
        back.transform = inverse;
        back.format = outs[j];
        const std::string returnedText = runJob(*engine, out, back);
        EXPECT_THAT(returnedText, HasSubstr(std::string("format ") + from + " 1.0"));
        const auto returned = readAll(returnedText);
        for (std::size_t i = 0; i < original.positions.size(); ++i) {
          ASSERT_LE(glm::length(returned.positions[i] - original.positions[i]),
                    40 * FLT_EPSILON * (glm::length(original.positions[i]) + 30))
              << from << " -> " << formats[k] << " point " << i;
        }
      }
    }
  }
}

TEST_F(PointcloudJob, UntouchedPropertiesAndFacesPassThroughByteForByte) {
  // Binary little endian, same encoding out: each record is x y z nx ny nz (24 bytes), then
  // red green blue timestamp (7 bytes) that must be unchanged; the faces follow unchanged.
  const PlyFile f = cloud("binary_little_endian", 500, 2);
  const std::string header = vkrot::test::plyHeader(f);
  const std::string text = vkrot::test::plyText(f);
  JobOptions job;
  job.transform = someRotation();
  job.chunkPoints = 7;
  const std::string out = runJob(gpu(), text, job);
  ASSERT_EQ(out.size(), text.size());
  ASSERT_EQ(out.substr(0, header.size()), header);
  constexpr std::size_t kRecord = 31;
  for (std::size_t i = 0; i < 500; ++i) {
    const std::size_t at = header.size() + i * kRecord;
    ASSERT_EQ(out.substr(at + 24, 7), text.substr(at + 24, 7)) << "record " << i;
    ASSERT_NE(out.substr(at, 12), text.substr(at, 12)) << "record " << i;
  }
  const std::size_t faces = header.size() + 500 * kRecord;
  EXPECT_EQ(out.substr(faces), text.substr(faces));
}

TEST_F(PointcloudJob, NormalsAreRotatedNotTranslatedAndKeepUnitLength) {
  const std::string text = vkrot::test::plyText(cloud("binary_big_endian", 400, 3));
  const auto in = readAll(text);
  JobOptions job;
  job.transform = someRotation();
  const auto out = readAll(runJob(gpu(), text, job));
  const Pose pose = someRotation().resolve();
  for (std::size_t i = 0; i < in.normals.size(); ++i) {
    const glm::dvec3 normal = vkrot::test::rigidExact(pose.rotation, glm::dvec3(0.0), in.normals[i]);
    EXPECT_LE(glm::length(out.normals[i] - normal), 10 * FLT_EPSILON);
    EXPECT_NEAR(glm::length(out.normals[i]), 1.0, 4 * FLT_EPSILON);
  }
}

TEST_F(PointcloudJob, DoublePositionsFarFromTheOriginKeepSubMillimetre) {
  // Map coordinates near 4e6 m (a float step there is 0.25 m), stored as double.
  const std::string text =
      vkrot::test::plyText(cloud("binary_little_endian", 2000, 4, 4e6, "double"));
  const auto in = readAll(text);
  RigidSpec spec = someRotation();
  spec.translation = glm::dvec3(-3.9e6, 1.2e6, 5);
  spec.center = glm::dvec3(4e6, -4e6, 0);
  for (Engine* engine : {&cpu(), &gpu()}) {
    JobOptions job;
    job.transform = spec;
    job.chunkPoints = 333;
    const auto out = readAll(runJob(*engine, text, job));
    const Pose pose = spec.resolve();
    double worst = 0;
    for (std::size_t i = 0; i < in.positions.size(); ++i) {
      worst = std::max(worst, glm::length(out.positions[i] - exactApply(pose, in.positions[i])));
    }
    RecordProperty(engine == &cpu() ? "max_error_m_cpu" : "max_error_m_gpu", std::to_string(worst));
    EXPECT_LE(worst, 1e-4) << "metres";  // ~8 eps * 87 m (the chunk's extent) ~ 4e-5
  }
}

TEST_F(PointcloudJob, DeskewMatchesTheCpuReferenceAndDouble) {
  const Pose start = Pose::fromRotation(vkrot::ref::quatFromWxyz(1.0, 0.0, 0.0, 0.0),
                                        glm::dvec3(0, 0, 0));
  const Pose end = Pose::fromRotation(vkrot::ref::quatFromWxyz(0.95, 0.05, -0.1, 0.3),
                                      glm::dvec3(2, -1, 0.5));
  for (double offset : {0.0, 4e6}) {
    const char* type = offset == 0 ? "float" : "double";
    const std::string text =
        vkrot::test::plyText(cloud("binary_little_endian", 1500, 5, offset, type));
    const auto in = readAll(text);
    DeskewSpec spec{start, end, "timestamp", std::nullopt};  // the range from a first pass
    JobOptions job;
    job.transform = spec;
    job.chunkPoints = 100;
    const auto gpuOut = readAll(runJob(gpu(), text, job));
    const auto cpuOut = readAll(runJob(cpu(), text, job));
    // The times are i / n in float: tau runs from 0 to (n - 1) / n, rescaled to [0, 1].
    const double t1 = static_cast<float>(1499.0f / 1500.0f);
    double worst = 0;
    for (std::size_t i = 0; i < in.positions.size(); ++i) {
      const double t = static_cast<float>(static_cast<float>(i) / 1500.0f);
      const auto tau = static_cast<double>(static_cast<float>(t / t1));
      const glm::dvec3 want = vkrot::test::interpolatedExact(
          start.rotation, start.translation, end.rotation, end.translation, tau, in.positions[i]);
      const double r = glm::length(in.positions[i] - glm::dvec3(offset, -offset, 0)) + 90;
      // engine.hpp's de-skew bound on the float part r (at most the chunk's extent).
      const double bound = (8e-7 + 9 * FLT_EPSILON) * r + 4 * FLT_EPSILON * 3;
      worst = std::max(worst, glm::length(gpuOut.positions[i] - want));
      ASSERT_LE(glm::length(gpuOut.positions[i] - want), bound) << "point " << i;
      ASSERT_LE(glm::length(cpuOut.positions[i] - want), bound) << "point " << i;
      ASSERT_LE(glm::length(gpuOut.positions[i] - cpuOut.positions[i]), bound) << "point " << i;
      const glm::dvec3 normal = vkrot::test::interpolatedExact(
          start.rotation, start.translation, end.rotation, end.translation, tau, in.normals[i], true);
      EXPECT_LE(glm::length(gpuOut.normals[i] - normal), 2e-6);
    }
    RecordProperty(offset == 0 ? "deskew_max_error_origin" : "deskew_max_error_4e6",
                   std::to_string(worst));
    // --check: the same output, and the device's distance from the CPU reference measured
    // within the de-skew bound.
    job.check = true;
    vkrot::pointcloud::JobStats stats;
    writeFile(path("in.ply"), text);
    job.input = path("in.ply");
    job.output = path("checked.ply");
    stats = vkrot::pointcloud::run(gpu(), job);
    JobOptions plain = job;
    plain.check = false;
    EXPECT_EQ(readFile(path("checked.ply")), runJob(gpu(), text, plain));
    EXPECT_LE(stats.checkMaxRel, vkrot::pointcloud::kDeskewCheckBoundEps);
    EXPECT_LT(stats.checkWorst, in.positions.size());
  }
}

TEST_F(PointcloudJob, CentroidCentreAndChunkBoundariesGiveTheSameResult) {
  const std::string text = vkrot::test::plyText(cloud("ascii", 257, 6, 100, "double"));
  const auto in = readAll(text);
  RigidSpec spec = someRotation();
  spec.centerAtCentroid = true;
  glm::dvec3 c(0.0);
  for (const auto& p : in.positions) c += p;
  c /= static_cast<double>(in.positions.size());
  std::string first;
  for (std::size_t chunk : {std::size_t{1}, std::size_t{7}, std::size_t{256}, std::size_t{1000}}) {
    JobOptions job;
    job.transform = spec;
    job.chunkPoints = chunk;
    const std::string out = runJob(gpu(), text, job);
    const auto got = readAll(out);
    RigidSpec explicitCentre = spec;
    explicitCentre.centerAtCentroid = false;
    explicitCentre.center = c;
    expectTransformed(in.positions, got.positions, explicitCentre.resolve(), 2);
    EXPECT_EQ(got.positions.size(), 257u);
  }
}

TEST_F(PointcloudJob, BadInputLeavesNoOutputAndNamesTheOffset) {
  std::string text = vkrot::test::plyText(cloud("binary_little_endian", 50, 7));
  text.resize(text.size() - 40);  // truncated inside the faces... and the last vertices
  writeFile(path("out.ply"), "keep me");
  JobOptions job;
  job.transform = someRotation();
  job.chunkPoints = 7;
  writeFile(path("in.ply"), text);
  job.input = path("in.ply");
  job.output = path("out.ply");
  try {
    vkrot::pointcloud::run(gpu(), job);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::Input);
    EXPECT_THAT(e.what(), HasSubstr("in.ply"));
    EXPECT_THAT(e.what(), HasSubstr("byte offset"));
  }
  EXPECT_EQ(readFile(path("out.ply")), "keep me");
  EXPECT_EQ(files(), (std::vector<std::string>{"in.ply", "out.ply"}));
}

// Results that float32 cannot hold: the point that overflows is named, nothing is written.
TEST_F(PointcloudJob, ResultsBeyondFloatRangeAreRejectedWithTheVertex) {
  struct Case {
    const char* what;
    glm::dvec3 point;
    RigidSpec spec;
    const char* message;
  };
  RigidSpec turn;  // 45 degrees about z: (3e38, 3e38, 0) -> (0, 4.2e38, 0) on the device
  turn.rotation = vkrot::ref::fromAxisAngle(glm::dvec3(0, 0, 1), std::acos(-1.0) / 4);
  RigidSpec push;  // the device's residual is 0; the shifted float32 result overflows
  push.translation = glm::dvec3(1e38, 0, 0);
  const Case cases[] = {
      {"device overflow", {3e38, 3e38, 0}, turn, "not finite"},
      {"float32 property overflow", {3.3e38, 0, 0}, push, "does not fit its float32"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    PlyFile f = cloud("binary_little_endian", 600, 21);
    f.elements[0].rows[517][0] = c.point.x;
    f.elements[0].rows[517][1] = c.point.y;
    f.elements[0].rows[517][2] = c.point.z;
    JobOptions job;
    job.transform = c.spec;
    for (Engine* e : {&gpu(), &cpu()}) {
      fs::remove(path("out.ply"));
      try {
        runJob(*e, vkrot::test::plyText(f), job);
        ADD_FAILURE() << "no error on " << e->describe();
      } catch (const Error& err) {
        EXPECT_EQ(err.kind(), Error::Kind::Input);
        EXPECT_THAT(err.what(), HasSubstr("vertex 517"));
        EXPECT_THAT(err.what(), HasSubstr(c.message));
      }
      EXPECT_EQ(files(), (std::vector<std::string>{"in.ply"}));
    }
  }
}

TEST_F(PointcloudJob, PlyToXyzKeepsPointsAndNormals) {
  const std::string text = vkrot::test::plyText(cloud("binary_little_endian", 20, 8));
  JobOptions job;
  job.transform = RigidSpec{};
  job.format = OutputFormat::Xyz;
  const std::string out = runJob(cpu(), text, job);
  const auto in = readAll(text);
  std::istringstream lines(out);
  for (std::size_t i = 0; i < 20; ++i) {
    double v[6];
    for (double& x : v) lines >> x;
    // float properties print as the shortest text of the float.
    EXPECT_EQ(glm::vec3(glm::dvec3(v[0], v[1], v[2])), glm::vec3(in.positions[i]));
    EXPECT_EQ(glm::vec3(glm::dvec3(v[3], v[4], v[5])), glm::vec3(in.normals[i]));
  }
}

// ---- XYZ text written as PLY

// An XYZ file of n points: a header naming intensity and time after x, y, z, an unnamed sixth
// column on every third line, comments, blank lines and CRLF line ends here and there. The
// coordinates are float32 values printed as their shortest text (so the PLY gets float x, y, z),
// or with `offset` != 0 doubles near (offset, -offset, 0) printed as shortest doubles.
struct XyzCloud {
  std::string text;
  std::vector<glm::dvec3> points;
  std::vector<double> intensity, time;
};

XyzCloud xyzCloud(std::size_t n, unsigned seed, double offset = 0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> coord(-50, 50);
  auto print = [](auto v) {
    char buf[32];
    return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
  };
  XyzCloud c;
  c.text = "# exported for vkrot's tests\nx y z intensity time\n";
  for (std::size_t i = 0; i < n; ++i) {
    glm::dvec3 p(coord(rng), coord(rng), coord(rng));
    std::string line;
    if (offset == 0) {
      const glm::vec3 f(p);
      p = glm::dvec3(f);
      line = print(f.x) + " " + print(f.y) + "," + print(f.z);
    } else {
      p += glm::dvec3(offset, -offset, 0);
      line = print(p.x) + "\t" + print(p.y) + "\t" + print(p.z);
    }
    c.points.push_back(p);
    c.intensity.push_back(static_cast<double>(i % 1000) * 0.5);
    c.time.push_back(1.7e9 + static_cast<double>(i) * 1e-4);
    line += " " + print(c.intensity.back()) + " " + print(c.time.back());
    if (i % 3 == 0) line += " unnamed";
    c.text += line + (i % 7 == 0 ? "\r\n" : "\n");
    if (i % 100 == 0) c.text += "# a comment\n\n";
  }
  return c;
}

// The named scalar of every vertex of a PLY file, read with vkrot's reader.
std::vector<double> plyScalar(const std::string& text, const std::string& name) {
  vkrot::io::MemorySource source(text);
  vkrot::io::PlyReader reader(source);
  std::vector<double> all, some;
  vkrot::io::Chunk chunk;
  while (reader.read(chunk, 4096)) {
    if (!chunk.hasPositions()) continue;
    chunk.scalar(name, some);
    all.insert(all.end(), some.begin(), some.end());
  }
  return all;
}

TEST_F(PointcloudJob, XyzToEveryPlyEncodingReadsBackTransformed) {
  const XyzCloud in = xyzCloud(1000, 11);
  const std::pair<OutputFormat, const char*> formats[] = {
      {OutputFormat::PlyAscii, "ascii"},
      {OutputFormat::PlyBinaryLittleEndian, "binary_little_endian"},
      {OutputFormat::PlyBinaryBigEndian, "binary_big_endian"}};
  for (Engine* engine : {&cpu(), &gpu()}) {
    for (const auto& [format, name] : formats) {
      SCOPED_TRACE(name);
      JobOptions job;
      job.transform = someRotation();
      job.format = format;
      job.chunkPoints = 333;
      const std::string out = runJob(*engine, in.text, job, "in.xyz");
      const std::string header = out.substr(0, out.find("end_header\n") + 11);
      EXPECT_EQ(header, std::string("ply\nformat ") + name + " 1.0\n" +
                            "comment written by vkrot from the XYZ file " + path("in.xyz") +
                            "\nelement vertex 1000\nproperty float x\nproperty float y\n"
                            "property float z\nproperty double intensity\n"
                            "property double time\nend_header\n");
      // Each point within 8 eps |p| + eps |t| of R p + t in double, plus float output rounding.
      expectTransformed(in.points, readAll(out).positions, someRotation().resolve());
      EXPECT_EQ(plyScalar(out, "intensity"), in.intensity);  // doubles, exactly
      EXPECT_EQ(plyScalar(out, "time"), in.time);
    }
  }
}

TEST_F(PointcloudJob, XyzDoublesFarFromTheOriginBecomeDoublePly) {
  const XyzCloud in = xyzCloud(2000, 12, 4e6);
  RigidSpec spec = someRotation();
  spec.center = glm::dvec3(4e6, -4e6, 0);
  JobOptions job;
  job.transform = spec;
  job.format = OutputFormat::PlyBinaryLittleEndian;
  const std::string out = runJob(gpu(), in.text, job, "in.xyz");
  EXPECT_THAT(out, HasSubstr("\nproperty double x\nproperty double y\nproperty double z\n"));
  const auto got = readAll(out).positions;
  ASSERT_EQ(got.size(), in.points.size());
  const Pose pose = spec.resolve();
  double worst = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    worst = std::max(worst, glm::length(got[i] - exactApply(pose, in.points[i])));
  }
  RecordProperty("max_error_m", std::to_string(worst));
  EXPECT_LE(worst, 1e-4) << "metres";  // ~8 eps * 87 m (a run's extent), as for double PLY
}

TEST_F(PointcloudJob, XyzToPlyWithABadColumnLeavesNoOutput) {
  XyzCloud in = xyzCloud(3000, 13);
  // A column value that is not a number, far into the input (after chunks were spooled).
  const std::size_t at = in.text.find(" 250 1700000000.25");  // intensity, time of point 2500
  ASSERT_NE(at, std::string::npos);
  in.text.replace(at, 5, " loud ");
  const auto line = 1 + std::count(in.text.begin(), in.text.begin() + static_cast<long>(at), '\n');
  writeFile(path("out.ply"), "keep me");
  JobOptions job;
  job.transform = someRotation();
  job.format = OutputFormat::PlyBinaryBigEndian;
  job.chunkPoints = 256;
  try {
    runJob(cpu(), in.text, job, "in.xyz");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::Input);
    EXPECT_EQ(std::string(e.what()), path("in.xyz") + ": line " + std::to_string(line) +
                                         ": column \"intensity\" is \"loud\", not a number");
  }
  EXPECT_EQ(readFile(path("out.ply")), "keep me");
  EXPECT_EQ(files(), (std::vector<std::string>{"in.xyz", "out.ply"}));
}

TEST_F(PointcloudJob, XyzToPlyOf300kPointsInSmallChunks) {
  const XyzCloud in = xyzCloud(300'000, 14);
  JobOptions job;
  job.transform = someRotation();
  job.format = OutputFormat::PlyBinaryLittleEndian;
  job.chunkPoints = 10'000;
  const std::string out = runJob(gpu(), in.text, job, "in.xyz");
  EXPECT_THAT(out, HasSubstr("\nelement vertex 300000\n"));
  // 3 floats and 2 doubles per point after the header.
  EXPECT_EQ(out.size() - (out.find("end_header\n") + 11), 300'000u * 28);
  expectTransformed(in.points, readAll(out).positions, someRotation().resolve());
  EXPECT_EQ(plyScalar(out, "time"), in.time);
}

}  // namespace
