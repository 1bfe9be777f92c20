// `vkrot align A B [--apply OUT]`: read both point files (PLY or XYZ) in double, shift each by its
// first point (so that map coordinates lose nothing to float), reduce on the engine (Umeyama),
// then print the matrix mapping B onto A and the RMS residual, recomputed from the points in
// double.
#include "align_command.hpp"

#include <cmath>
#include <cstdio>
#include <vector>

#include "flags.hpp"
#include "io/byte_stream.hpp"
#include "io/output_file.hpp"
#include "io/point_stream.hpp"
#include "text_format.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::cli {
namespace {

std::vector<glm::dvec3> readPositions(const std::string& path) {
  io::FileSource in(path);
  auto reader = io::openReader(in);
  std::vector<glm::dvec3> points;
  io::Chunk chunk;
  while (reader->read(chunk, std::size_t{1} << 20)) {
    if (chunk.hasPositions()) points.insert(points.end(), chunk.positions.begin(), chunk.positions.end());
  }
  return points;
}

glm::dvec3 applyMatrix(const std::array<double, 16>& m, const glm::dvec3& p) {
  return {m[0] * p.x + m[1] * p.y + m[2] * p.z + m[3], m[4] * p.x + m[5] * p.y + m[6] * p.z + m[7],
          m[8] * p.x + m[9] * p.y + m[10] * p.z + m[11]};
}

}  // namespace

void addAlign(CLI::App& app, AlignCommand& c) {
  CLI::App& cmd = *(c.app = app.add_subcommand(
                        "align",
                        "Find the rotation and translation that best map the points of B onto those "
                        "of A (least squares, Eigen's umeyama; point i of B goes with point i of A). "
                        "Prints the 4x4 row-major matrix (16 comma-separated numbers, the form "
                        "'vkrot rotate --matrix' takes), then the RMS residual in A's units."));
  cmd.add_option("A", c.target, "the target points (PLY or XYZ)")->required();
  cmd.add_option("B", c.source, "the points to map onto A (PLY or XYZ), as many as A")->required();
  cmd.add_option("--apply", c.apply, "also write B transformed onto A to OUT (B's format)")->type_name("OUT");
  cmd.add_flag("--scale", c.scale, "allow a uniform scale as well (a similarity transform)");
  cmd.add_option("--backend", c.common.backend, "vulkan, cpu, cpu-fast or auto")->capture_default_str();
  cmd.add_option("--device", c.common.device, "Vulkan device: an index or a name substring");
}

int runAlign(const AlignCommand& c) {
  const Backend backend = parseBackend(c.common.backend);
  const std::vector<glm::dvec3> a = readPositions(c.target);
  const std::vector<glm::dvec3> b = readPositions(c.source);
  if (a.size() != b.size()) {
    throw Error(Error::Kind::Input, c.source + ": " + std::to_string(b.size()) + " points, but " + c.target +
                                        " has " + std::to_string(a.size()) + " (they pair by index)");
  }
  if (a.empty()) throw Error(Error::Kind::Input, c.target + ": no points");
  const glm::dvec3 oa = a[0], ob = b[0];
  std::vector<glm::vec3> fa(a.size()), fb(b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    fa[i] = glm::vec3(a[i] - oa);
    fb[i] = glm::vec3(b[i] - ob);
  }
  EngineOptions options;
  options.backend = backend;
  options.device = c.common.device;
  Engine engine(options);
  const RigidAlignment u = engine.umeyama(fb, fa, c.scale);
  // A - oa ~ s R (B - ob) + t'  =>  A ~ s R B + (t' + oa - s R ob).
  std::array<double, 16> m = u.matrix4();
  const glm::dvec3 shift = glm::dvec3(m[3], m[7], m[11]) + oa - (applyMatrix(m, ob) - glm::dvec3(m[3], m[7], m[11]));
  m[3] = shift.x;
  m[7] = shift.y;
  m[11] = shift.z;
  double sum = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const glm::dvec3 d = applyMatrix(m, b[i]) - a[i];
    sum += glm::dot(d, d);
  }
  const double rms = std::sqrt(sum / static_cast<double>(a.size()));

  if (!c.apply.empty()) {
    io::FileSource in(c.source);
    auto reader = io::openReader(in);
    io::OutputFile out(c.apply);
    auto writer = io::openWriter(out, *reader);
    io::Chunk chunk;
    const double s = u.scale;
    while (reader->read(chunk, std::size_t{1} << 20)) {
      if (chunk.hasPositions()) {
        for (auto& p : chunk.positions) p = applyMatrix(m, p);
        for (auto& n : chunk.normals) {
          n = (applyMatrix(m, n) - glm::dvec3(m[3], m[7], m[11])) / s;  // R n
        }
      }
      writer->write(chunk);
    }
    writer->finish();
    out.commit();
  }
  for (std::size_t k = 0; k < 16; ++k) std::printf("%s%.17g", k ? "," : "", m[k]);
  std::printf("\n%.9g\n", rms);
  return 0;
}

}  // namespace vkrot::cli
