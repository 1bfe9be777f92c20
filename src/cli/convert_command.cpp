// `vkrot convert` (convert_command.hpp).
#include "convert_command.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <vector>

#include "flags.hpp"
#include "io.hpp"
#include "io/output_file.hpp"
#include "text_format.hpp"
#include "vkrot/convert.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/error.hpp"

namespace vkrot::cli {
namespace {

constexpr const char* kFormats =
    "quat-wxyz, quat-xyzw, matrix (9 numbers, row-major), rotvec, euler-deg:SEQ, euler-rad:SEQ, "
    "axis-angle-deg, axis-angle-rad";

RotationLayout layoutFlag(const char* flag, const std::string& value) {
  RotationLayout l;
  std::string error;
  if (!parseRotationLayout(value, l, error)) throw UsageError(std::string(flag) + ": " + error);
  return l;
}

const char* columnNames(const RotationLayout& l) {
  switch (l.format) {
    case RotationFormat::QuatXyzw: return "x y z w";
    case RotationFormat::QuatWxyz: return "w x y z";
    case RotationFormat::Matrix: return "r00 r01 r02 r10 r11 r12 r20 r21 r22";
    case RotationFormat::RotVec: return "rx ry rz";
    case RotationFormat::AxisAngle: return "ax ay az angle";
    case RotationFormat::Euler: return "a b c";
  }
  return "";
}

// What makes an input row no rotation: a zero quaternion, axis or matrix. Empty when it is one.
std::string notARotation(const RotationLayout& l, const float* v) {
  const std::size_t n = floatsPerRotation(l.format);
  const auto allZero = [&](std::size_t k) { return std::all_of(v, v + k, [](float x) { return x == 0.0f; }); };
  if ((l.format == RotationFormat::QuatXyzw || l.format == RotationFormat::QuatWxyz) && allZero(n)) {
    return "the zero quaternion is not a rotation";
  }
  if (l.format == RotationFormat::Matrix && allZero(n)) return "the zero matrix is not a rotation";
  if (l.format == RotationFormat::AxisAngle && allZero(3) && v[3] != 0.0f) return "a zero axis with a non-zero angle";
  return {};
}

}  // namespace

void addConvert(CLI::App& app, ConvertCommand& c) {
  c.app = app.add_subcommand("convert", "Convert rotations between formats (one per line, batched on the engine)");
  c.app->add_option("--from", c.from, std::string("input format: ") + kFormats)->required()->type_name("FORMAT");
  c.app->add_option("--to", c.to, "output format (as --from)")->required()->type_name("FORMAT");
  c.app->add_option("--input,-i", c.input, "input file (default: standard input)")->type_name("FILE");
  c.app->add_option("--output,-o", c.output, "output file (default: standard output)")->type_name("FILE");
  c.app->add_flag("--gimbal-flag", c.gimbalFlag,
                  "with an Euler --to: a fourth column, 1 where the element is at gimbal lock (its third angle "
                  "set to 0), else 0");
  c.app->footer(
      "Input: one rotation per line, numbers separated by blanks or a comma; '#' lines and blank lines are "
      "skipped. SEQ is three axes such as zyx or zxz, optionally prefixed by i: (intrinsic, the default) or "
      "e: (extrinsic): euler-deg:zyx is yaw, pitch, roll about z, y', x''. Quaternions of any non-zero "
      "length stand for q/|q|; matrices that are only nearly orthonormal are projected onto the nearest "
      "rotation. Output: the shortest decimal that reads back as the same float32, one rotation per line "
      "(a matrix as 9 row-major numbers). Bad input: 'SOURCE:LINE:COLUMN: ...' on stderr, exit 3, nothing "
      "on stdout.\n\nExamples:\n  echo '0.7071 0 0 0.7071' | vkrot convert --from quat-wxyz --to euler-deg:zyx\n"
      "  vkrot convert --from matrix --to rotvec -i rotations.txt");
}

int runConvert(const ConvertCommand& c) {
  const RotationLayout from = layoutFlag("--from", c.from);
  const RotationLayout to = layoutFlag("--to", c.to);
  if (c.gimbalFlag && to.format != RotationFormat::Euler) throw UsageError("--gimbal-flag: needs an Euler --to");
  const Backend backend = parseBackend(c.common.backend);

  Input input(c.input);
  const std::size_t fi = floatsPerRotation(from.format), fo = floatsPerRotation(to.format);
  RowReader reader(input.text(), input.name(), fi, columnNames(from));
  std::vector<float> in;
  in.reserve(reader.maxRows() * fi);
  std::vector<float> row(fi);
  while (reader.next(row)) {
    const std::string bad = notARotation(from, row.data());
    if (!bad.empty()) {
      throw Error(Error::Kind::Input, input.name() + ":" + std::to_string(reader.line()) + ":1: " + bad);
    }
    in.insert(in.end(), row.begin(), row.end());
  }
  const std::size_t n = in.size() / fi;

  EngineOptions options;
  options.backend = backend;
  options.device = c.common.device;
  Engine engine(options);
  std::vector<float> out(n * fo);
  std::vector<std::uint32_t> flags(c.gimbalFlag ? n : 0);
  if (from.format == RotationFormat::Euler && to.format == RotationFormat::Euler &&
      (from.sequence.axes != to.sequence.axes || from.sequence.intrinsic != to.sequence.intrinsic)) {
    std::vector<float> q(4 * n);
    engine.convert(from, in, {RotationFormat::QuatXyzw}, q);
    engine.convert({RotationFormat::QuatXyzw}, q, to, out, flags);
  } else {
    engine.convert(from, in, to, out, flags);
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (!std::isfinite(out[i])) {
      throw Error(Error::Kind::Input, input.name() + ":" + std::to_string(lineOfRow(input.text(), i / fo)) +
                                          ":1: the rotation is not finite (a zero axis or a degenerate matrix)");
    }
  }

  io::OutputFile output(c.output);
  RowWriter rows(output);
  std::vector<float> line(fo + 1);
  for (std::size_t i = 0; i < n; ++i) {
    std::copy(out.begin() + std::ptrdiff_t(i * fo), out.begin() + std::ptrdiff_t((i + 1) * fo), line.begin());
    if (c.gimbalFlag) line[fo] = float(flags[i]);
    rows.writeRow(std::span<const float>(line.data(), fo + (c.gimbalFlag ? 1 : 0)));
  }
  rows.flush();
  output.commit();
  return 0;
}

}  // namespace vkrot::cli
