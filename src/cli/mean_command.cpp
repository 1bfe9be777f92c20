// `vkrot mean`: quaternions (4 numbers a line, or 5 with a weight last) in, their weighted
// chordal L2 mean out (Engine::meanRotation).
#include "mean_command.hpp"

#include <cstdio>
#include <string_view>
#include <vector>

#include "flags.hpp"
#include "io.hpp"
#include "text_format.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::cli {
namespace {

// Numbers on the first data line (skipping blank and '#' lines): 4 or 5 decides the layout.
std::size_t columnsOfFirstRow(std::string_view text) {
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string_view::npos || line[first] == '#') continue;
    std::size_t count = 0;
    bool inToken = false;
    for (char c : line) {
      const bool sep = c == ' ' || c == '\t' || c == ',' || c == '\r';
      if (!sep && !inToken) ++count;
      inToken = !sep;
    }
    return count;
  }
  return 4;
}

}  // namespace

void addMean(CLI::App& app, MeanCommand& c) {
  CLI::App& cmd = *(c.app = app.add_subcommand(
                        "mean",
                        "Print the weighted chordal L2 mean of the quaternions on standard input "
                        "(SciPy's Rotation.mean): one quaternion a line, 'w x y z' (see --order), "
                        "optionally with a fifth column, its non-negative weight. Prints the unit "
                        "mean in the same order, with w >= 0."));
  cmd.add_option("input", c.input, "input text file; standard input when absent or '-'");
  cmd.add_option("--order", c.order, "component order of the quaternions, in and out")
      ->type_name("wxyz|xyzw")
      ->check(CLI::IsMember({"wxyz", "xyzw"}))
      ->capture_default_str();
  cmd.add_option("--backend", c.common.backend, "vulkan, cpu, cpu-fast or auto")->capture_default_str();
  cmd.add_option("--device", c.common.device, "Vulkan device: an index or a name substring");
}

int runMean(const MeanCommand& c) {
  const Backend backend = parseBackend(c.common.backend);
  const Input input(c.input);
  const std::size_t columns = columnsOfFirstRow(input.text());
  const bool weighted = columns == 5;
  const bool wxyz = c.order == "wxyz";
  RowReader rows(input.text(), input.name(), weighted ? 5 : 4,
                 wxyz ? (weighted ? "w x y z weight" : "w x y z") : (weighted ? "x y z w weight" : "x y z w"));
  std::vector<glm::quat> q;
  std::vector<float> w;
  std::vector<std::size_t> lines;
  float v[5];
  while (rows.next(std::span<float>(v, weighted ? 5 : 4))) {
    q.push_back(wxyz ? ref::quatFromWxyz(v[0], v[1], v[2], v[3]) : ref::quatFromXyzw(v[0], v[1], v[2], v[3]));
    if (weighted) w.push_back(v[4]);
    lines.push_back(rows.line());
  }
  if (q.empty()) throw Error(Error::Kind::Input, input.name() + ": no quaternions");
  for (std::size_t i = 0; i < q.size(); ++i) {
    const double n2 = glm::dot(glm::dvec4(q[i].x, q[i].y, q[i].z, q[i].w), glm::dvec4(q[i].x, q[i].y, q[i].z, q[i].w));
    if (!(n2 > 0.0)) {
      throw Error(Error::Kind::Input, input.name() + ":" + std::to_string(lines[i]) + ": the quaternion is zero");
    }
    if (weighted && !(w[i] >= 0.0f)) {
      throw Error(Error::Kind::Input, input.name() + ":" + std::to_string(lines[i]) + ":5: the weight is negative");
    }
  }
  EngineOptions options;
  options.backend = backend;
  options.device = c.common.device;
  Engine engine(options);
  MeanRotation m;
  try {
    m = engine.meanRotation(q, w);
  } catch (const Error& e) {
    if (e.kind() != Error::Kind::InvalidArgument) throw;
    throw Error(Error::Kind::Input, input.name() + ": " + e.what());  // e.g. the weights sum to 0
  }
  const glm::dquat& r = m.rotation;
  if (wxyz) {
    std::printf("%.17g %.17g %.17g %.17g\n", r.w, r.x, r.y, r.z);
  } else {
    std::printf("%.17g %.17g %.17g %.17g\n", r.x, r.y, r.z, r.w);
  }
  return 0;
}

}  // namespace vkrot::cli
