// `vkrot interpolate` (interpolate_command.hpp).
#include "interpolate_command.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <string_view>
#include <vector>

#include "flags.hpp"
#include "io.hpp"
#include "text_format.hpp"
#include "tum.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/trajectory.hpp"

namespace vkrot::cli {
namespace {

[[noreturn]] void inputError(const std::string& message) { throw Error(Error::Kind::Input, message); }

// The whitespace-separated tokens of one line, with their 1-based columns.
struct Token {
  std::string_view text;
  std::size_t column;
};
std::vector<Token> tokens(std::string_view line) {
  std::vector<Token> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r' || line[i] == ',')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r' && line[i] != ',') ++i;
    if (i > start) out.push_back({line.substr(start, i - start), start + 1});
  }
  return out;
}

double number(const Token& t, const std::string& where, const char* what) {
  double v = 0;
  if (parseDouble(t.text, v) != NumberStatus::Ok) {
    inputError(where + ":" + std::to_string(t.column) + ": " + what + " " + quoteToken(t.text) + " is not a finite number");
  }
  return v;
}

struct Query {
  double t;
  std::string where;  // for messages: "--times: time 3" or "FILE:LINE"
};

std::vector<Query> readTimes(const InterpolateCommand& c) {
  std::vector<Query> q;
  if (!c.times.empty()) {
    const auto tok = tokens(c.times);
    for (std::size_t i = 0; i < tok.size(); ++i) {
      const std::string where = "--times: time " + std::to_string(i + 1);
      double v = 0;
      if (parseDouble(tok[i].text, v) != NumberStatus::Ok) {
        throw UsageError(where + " " + quoteToken(tok[i].text) + " is not a finite number");
      }
      q.push_back({v, where});
    }
    return q;
  }
  const Input input(c.timesFile);
  std::string_view text = input.text();
  std::size_t line = 0;
  while (!text.empty()) {
    const std::size_t nl = text.find('\n');
    std::string_view l = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view() : text.substr(nl + 1);
    ++line;
    const std::string where = input.name() + ":" + std::to_string(line);
    const auto tok = tokens(l);
    if (tok.empty() || tok[0].text.starts_with("#")) continue;
    if (tok.size() != 1) inputError(where + ": expected 1 time, found " + std::to_string(tok.size()) + " numbers");
    q.push_back({number(tok[0], where, "time"), where});
  }
  return q;
}

}  // namespace

void addInterpolate(CLI::App& app, InterpolateCommand& c) {
  CLI::App& cmd = *(c.app = app.add_subcommand(
      "interpolate", "Rotations of a TUM trajectory at given times (keyframe slerp, SciPy Slerp semantics)"));
  cmd.footer(
      "Each output line is 'timestamp tx ty tz qx qy qz qw' (TUM): the shortest-path slerp between\n"
      "the two poses around the time, and the translation linear in time between them (in double).\n"
      "Query times are taken relative to the first pose's time and rounded to float (1 us at 100 s).\n"
      "A time outside the trajectory is exit 3 naming it (--clamp: the first or last pose).\n"
      "--spline: the rotation of SciPy's RotationSpline (C2 cubic through the poses); --squad: GLM's\n"
      "squad; the translation stays linear in time.\n"
      "Example: vkrot interpolate --keyframes poses.tum --times 0.05,0.1");
  cmd.add_option("--keyframes", c.keyframes, "the trajectory: TUM lines 'timestamp tx ty tz qx qy qz qw', times strictly increasing")
      ->required()
      ->type_name("FILE");
  auto* times = cmd.add_option("--times", c.times, "comma-separated query times, in the file's time unit")->type_name("T1,T2,...");
  auto* file = cmd.add_option("--times-file", c.timesFile, "query times, one per line ('-': standard input)")->type_name("FILE");
  times->excludes(file);
  cmd.add_flag("--clamp", c.clamp, "clamp times outside the trajectory to its ends instead of failing");
  auto* spline = cmd.add_flag("--spline", c.spline, "rotations from the C2 cubic rotation spline (SciPy RotationSpline)");
  cmd.add_flag("--squad", c.squad, "rotations from GLM's squad")->excludes(spline);
  cmd.add_option("--backend", c.backend, "vulkan, cpu, cpu-fast or auto (default)")->type_name("NAME");
}

int runInterpolate(const InterpolateCommand& c) {
  if (c.times.empty() && c.timesFile.empty()) throw UsageError("interpolate needs --times T1,T2,... or --times-file FILE");
  const TumTrajectory tr = readTum(c.keyframes);
  const std::vector<Query> queries = readTimes(c);
  const double origin = tr.times.front();
  std::vector<float> offsets(queries.size());
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const double t = queries[i].t;
    if (!c.clamp && (t < tr.times.front() || t > tr.times.back())) {
      char range[96];
      std::snprintf(range, sizeof range, "[%.17g, %.17g]", tr.times.front(), tr.times.back());
      inputError(queries[i].where + ": time " + std::to_string(t) + " is outside the trajectory " + range +
                 " (--clamp clamps it)");
    }
    offsets[i] = static_cast<float>(std::clamp(t, tr.times.front(), tr.times.back()) - origin);
  }
  EngineOptions options;
  options.backend = parseBackend(c.backend);
  Engine engine(options);
  std::vector<glm::quat> out(queries.size());
  const KeyframeOptions clamped{OutOfRange::Clamp, origin};
  if (c.spline) {
    engine.rotationSpline(tr.times, tr.rotations, offsets, {out, {}, {}}, clamped);
  } else if (c.squad) {
    engine.squadKeyframes(tr.times, tr.rotations, offsets, out, clamped);
  } else {
    engine.slerpKeyframes(tr.times, tr.rotations, offsets, out, clamped);
  }
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const double t = std::clamp(queries[i].t, tr.times.front(), tr.times.back());
    std::size_t s = 0;
    while (s + 2 < tr.times.size() && tr.times[s + 1] < t) ++s;
    const double u = (t - tr.times[s]) / (tr.times[s + 1] - tr.times[s]);
    const glm::dvec3 p = tr.translations[s] + u * (tr.translations[s + 1] - tr.translations[s]);
    std::printf("%.17g %.17g %.17g %.17g %.9g %.9g %.9g %.9g\n", queries[i].t, p.x, p.y, p.z, out[i].x, out[i].y,
                out[i].z, out[i].w);
  }
  return 0;
}

}  // namespace vkrot::cli
