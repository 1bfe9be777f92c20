// vkrot: rotate points and interpolate quaternions from the command line. Parses the flags
// (CLI11), runs one command, and maps every failure to a one-line message and an exit code.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <cstdio>
#include <exception>
#include <map>
#include <new>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "convert_command.hpp"
#ifdef VKROT_HAVE_SERVICE
#include "loadgen.hpp"
#endif
#include "flags.hpp"
#include "interpolate_command.hpp"
#ifdef VKROT_HAVE_SERVICE
#include "serve.hpp"
#endif
#include "align_command.hpp"
#include "mean_command.hpp"
#include "selftest_command.hpp"
#include "vkrot/error.hpp"

namespace vkrot::cli {
namespace {

constexpr const char* kExitCodes =
    "Exit codes:\n"
    "  0  success\n"
    "  1  any other failure: a file cannot be read or written, --check found a result beyond\n"
    "     the documented bound\n"
    "  2  usage error: unknown flag, missing or malformed flag value\n"
    "  3  malformed input data (the message names the file, line and column)\n"
    "  4  no usable Vulkan device, or a Vulkan call failed\n";

constexpr const char* kToolFooter =
    "Quaternions: every flag names its component order. --quat-wxyz w,x,y,z puts the scalar\n"
    "part w first; --quat-xyzw x,y,z,w puts it last (the memory order of glm::quat and\n"
    "Eigen). Quaternions are written w x y z unless --xyzw is given. Angles are right-handed,\n"
    "counter-clockwise positive.\n"
    "\n"
    "Numbers: decimal, as C's strtod reads them (1, -0.5, 1e-3, .5); NaN, Inf and values\n"
    "beyond float range are rejected. Output numbers are the shortest text that reads back\n"
    "as the same float32 value.\n"
    "\n"
    "Environment:\n"
    "  VKROT_DEVICE  default for --device\n"
    "\n"
    "Run 'vkrot COMMAND --help' for each command's flags and formats.\n\n";

constexpr const char* kInputFormat =
    "Input text: one record per line, numbers separated by spaces, tabs and/or a comma\n"
    "('1 2 3', '1,2,3', '1, 2,\\t3'). Blank lines and lines whose first non-blank character\n"
    "is '#' are skipped; LF or CRLF line endings. Read from FILE, or from standard input when\n"
    "FILE is absent or '-'. The whole input is checked before anything is written: on an\n"
    "error nothing goes to standard output, and an -o target is left as it was (the output\n"
    "is written to a temporary file beside it and renamed over it on success).\n\n";

constexpr const char* kRotateFooter =
    "Files: IN and OUT are paths or '-' (standard input / output, the default). The input\n"
    "format is recognised from its content, so pipes work:\n"
    "  PLY   ascii, binary_little_endian, binary_big_endian (Blender, MeshLab, PCL, Open3D,\n"
    "        CloudCompare headers); x, y, z of the vertex element (float or double) are\n"
    "        transformed, normals nx, ny, nz are rotated (never translated or renormalised),\n"
    "        every other property, element (faces), comment and byte passes through.\n"
    "  XYZ   text, one point per line: 'x y z' separated by spaces, tabs and/or a comma, then\n"
    "        any other columns (kept); blank lines and lines starting with '#' are kept; an\n"
    "        optional first line with no number in it ('x,y,z,time') names the columns; LF,\n"
    "        CRLF or lone CR line ends; a UTF-8 byte-order mark is skipped (and kept). Any\n"
    "        other line that is not 'x y z ...' is exit 3 naming it. Changed coordinates of\n"
    "        float32 values are printed as the shortest text that round-trips float32, others\n"
    "        as the shortest that round-trips double. Written as PLY (--format ascii or\n"
    "        binary*): one vertex element, x, y, z as float when every input coordinate is\n"
    "        float32 text, else double; each column the header line names becomes a double\n"
    "        property (it must be a number on every line); unnamed columns, comments and\n"
    "        blank lines are dropped. The points wait in an unnamed temporary file in $TMPDIR\n"
    "        (else /tmp) until their count, which the PLY header needs first, is known.\n"
    "Limits: an XYZ line, and a PLY header, may be at most 16 MiB long (exit 3 beyond).\n"
    "PLY: format version 1.0 only; a free-text line between the format line and the first\n"
    "element (old Blender exporters) is kept as a comment, with a warning. Integer x, y, z\n"
    "need --round-integer-positions. An empty input is an empty point list (empty text, or\n"
    "with a PLY --format or an OUT named *.ply a PLY of 0 vertices); an empty IN named *.ply\n"
    "is exit 3.\n"
    "Output has the input's format unless --format says otherwise. It is written to a\n"
    "temporary file beside OUT and renamed over it on success: on an error no output file\n"
    "remains and an existing OUT is untouched. An OUT that is a symbolic link: the file it\n"
    "points to is replaced; a dangling link is itself replaced by the output file (its\n"
    "missing target is not created). Standard output streams: if an error comes\n"
    "after output began, the message says the output is incomplete (exit code non-zero).\n"
    "Files of any size stream in chunks with bounded memory (a reader thread, the device\n"
    "and a writer thread overlap).\n"
    "\n"
    "Transform: exactly one rotation (--quat-wxyz, --quat-xyzw, --axis-angle-deg,\n"
    "--axis-angle-rad, --matrix, --euler-deg, --euler-rad), then optionally --translate,\n"
    "--center and --inverse: p' = R (p - c) + c + t. Or, instead, de-skew with\n"
    "--start-quat-wxyz/--end-quat-wxyz (and --start-translate/--end-translate,\n"
    "--time-property, --time-range), or de-skew along a TUM trajectory of K poses with\n"
    "--trajectory FILE --time-property NAME [--time-unit s|ms|us|ns] [--time-base S|first-pose]:\n"
    "point time (s) = TIME_BASE + value x TIME_UNIT, on the trajectory's clock; each point gets\n"
    "the pose between the two poses around its time (slerp, translation linear in time; with\n"
    "--spline the rotation is the C2 cubic rotation spline through all the poses, as\n"
    "'vkrot interpolate --spline', SciPy's RotationSpline). Point\n"
    "times are read exactly (uint32 ns, float64 Unix seconds) and taken relative to the first\n"
    "pose in double before any float; a time outside the trajectory is exit 3 naming the point\n"
    "(no output file is left; from a file to standard output every time is checked first).\n"
    "Precision: positions are doubles on the host; each run of points is shifted by an\n"
    "offset o in double before the float32 device work and back after\n"
    "(double data: runs are cut where the data jump), so map coordinates (e.g. 4e6 m) keep\n"
    "sub-millimetre accuracy and every point has |p' - exact| <= 8.5 FLT_EPSILON |p - o| with\n"
    "|p - o| <= |p|. NaN or infinite coordinates are rejected (with the line or byte offset).\n"
    "\n"
    "Examples:\n"
    "  vkrot rotate --axis-angle-deg 0,0,1,30 scan.ply -o rotated.ply\n"
    "  vkrot rotate --matrix 0,-1,0,10,1,0,0,20,0,0,1,0,0,0,0,1 map.ply -o out.ply\n"
    "  vkrot rotate --euler-deg zyx:90,0,0 --center centroid in.ply -o out.ply --format ascii\n"
    "  vkrot rotate --start-quat-wxyz 1,0,0,0 --end-quat-wxyz 0.9998,0,0,0.0175\n"
    "        --end-translate 1.2,0,0 --time-property timestamp sweep.ply -o deskewed.ply\n"
    "  vkrot rotate --trajectory odom.tum --time-property t --time-unit ns\n"
    "        --time-base 1700000000.05 ouster.ply -o deskewed.ply   # uint32 ns after it\n"
    "  vkrot rotate --trajectory odom.tum --time-property timestamp hesai.ply -o deskewed.ply\n"
    "  vkrot rotate --trajectory imu.tum --time-property t --spline sweep.ply -o deskewed.ply\n"
    "  printf '1 0 0\\n' | vkrot rotate --quat-wxyz 0.7071068,0,0,0.7071068\n\n";

constexpr const char* kSlerpFooter =
    "Two modes:\n"
    "  one arc:      --from-wxyz Q0 --to-wxyz Q1 --t T1,T2,...   prints slerp(Q0, Q1, t) for\n"
    "                each t, one quaternion 'w x y z' per line (t outside [0, 1] extrapolates)\n"
    "  element-wise: input lines 'w0 x0 y0 z0 w1 x1 y1 z1 t' (x y z w order with --xyzw);\n"
    "                prints slerp(q0, q1, t) for each line, one 'w x y z' per line\n"
    "Inputs need not be unit length; results are. Shortest path (q1 negated when\n"
    "dot(q0, q1) < 0) unless --direct. Accuracy: angle error <= 4e-7 rad,\n"
    "| |q| - 1 | <= 4 FLT_EPSILON.\n"
    "\n"
    "Example:\n"
    "  vkrot slerp --from-wxyz 1,0,0,0 --to-wxyz 0,0,0,1 --t 0,0.25,0.5,0.75,1\n\n";

constexpr const char* kDevicesFooter =
    "Lists every Vulkan device with its index, name, type, driver, API version and the limits\n"
    "vkrot cares about, marks with '*' the one vkrot would use with the given --device (or\n"
    "VKROT_DEVICE, or the automatic choice) and says why unusable devices were rejected.\n"
    "Exit code 4 when there is no Vulkan driver or no device matches.\n\n";

constexpr std::size_t kHelpColumn = 28;  // flags, then descriptions up to 80 columns
constexpr std::size_t kHelpWidth = 80 - kHelpColumn;

// A flag's description broken into lines of at most kHelpWidth (CLI11 indents each line).
std::string wrap(const std::string& text) {
  std::string out;
  std::size_t lineLength = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t end = std::min(text.find(' ', pos), text.size());
    const std::size_t word = end - pos;
    if (lineLength > 0 && lineLength + 1 + word > kHelpWidth) {
      out += '\n';
      lineLength = 0;
    } else if (lineLength > 0) {
      out += ' ';
      ++lineLength;
    }
    out.append(text, pos, word);
    lineLength += word;
    pos = end + 1;
  }
  return out;
}

void addCommon(CLI::App& command, CommonOptions& common) {
  command
      .add_option("--device", common.device,
                  "Vulkan device: an index from 'vkrot devices' or a case-insensitive substring "
                  "of its name (default: $VKROT_DEVICE, else automatic: discrete GPU, then "
                  "integrated, then any other)")
      ->type_name("SELECTOR");
  command
      .add_option("--backend", common.backend,
                  "vulkan: compute shaders on a Vulkan device; cpu: the scalar CPU reference "
                  "(needs no Vulkan driver); cpu-fast: the SIMD, multi-threaded CPU path; auto: "
                  "a hardware GPU when there is one, else cpu-fast")
      ->type_name("vulkan|cpu|cpu-fast|auto")
      ->capture_default_str();
}

// --remote ADDR: the command runs through a rotation service (`vkrot serve`).
void addRemote(CLI::App& command, std::string& value, CLI::Option*& option) {
  option = command.add_option(
      "--remote", value,
      "run through the rotation service at ADDR (unix:PATH or host:port, as 'vkrot serve "
      "--listen' takes) instead of on this machine: the same output; --backend and --device "
      "are then the server's");
  option->type_name("ADDR");
}

void addOutput(CLI::App& command, std::string& input, std::string& output) {
  command.add_option("input", input, "input text file; standard input when absent or '-'")
      ->type_name("FILE");
  command
      .add_option("-o,--output", output,
                  "write to FILE (replaced only on success) instead of standard output")
      ->type_name("FILE");
}

// The rotation / quaternion flags given, as (name, value).
struct NamedValue {
  const char* flag;
  std::string value;
  CLI::Option* option = nullptr;
};

// Adds the option nv.flag (its value into nv.value) to `command`.
void addNamed(CLI::App& command, NamedValue& nv, const char* typeName, const std::string& help) {
  nv.option = command.add_option(nv.flag, nv.value, help);
  nv.option->type_name(typeName);
}

std::vector<FlagValue> given(const std::vector<NamedValue>& flags) {
  std::vector<FlagValue> out;
  for (const NamedValue& f : flags) {
    if (f.option->count() > 0) out.push_back({f.flag, f.value});
  }
  return out;
}

// CLI11 2.1 reads "--flag=" (an empty value) as "--flag" and takes the next argument as its
// value. Splitting it into "--flag" "" keeps the empty value, which the flag's parser reports.
std::vector<std::string> arguments(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  std::vector<std::string> out;
  bool options = true;
  for (const std::string& a : args) {
    if (a == "--") options = false;
    if (options && a.size() > 3 && a.starts_with("--") && a.back() == '=' &&
        a.find('=') == a.size() - 1) {
      out.push_back(a.substr(0, a.size() - 1));
      out.emplace_back();
    } else {
      out.push_back(a);
    }
  }
  return out;
}

// "devices, rotate, slerp, serve and loadgen" (with `last` = "and"): the commands this build
// has, in --help's order.
std::string commandList(CLI::App& app, const std::string& last) {
  const std::vector<CLI::App*> commands = app.get_subcommands([](CLI::App*) { return true; });
  std::string text;
  for (std::size_t i = 0; i < commands.size(); ++i) {
    if (i > 0) text += i + 1 == commands.size() ? " " + last + " " : ", ";
    text += commands[i]->get_name();
  }
  return text;
}

// Two mistakes CLI11 2.1 reports confusingly, caught first: a value-taking flag followed by
// another flag (CLI11 would take "-o" as the value of "--quat-wxyz -o out.xyz"), and an unknown
// command (reported as a missing one).
void precheck(CLI::App& app, const std::vector<std::string>& args) {
  const auto first = std::find_if(args.begin(), args.end(),
                                  [](const std::string& a) { return !a.starts_with("-"); });
  if (first == args.end()) return;
  const auto commands = app.get_subcommands([&](CLI::App* c) { return c->get_name() == *first; });
  if (commands.empty()) {
    throw UsageError("unknown command '" + *first + "'; the commands are " + commandList(app, "and") +
                     " (see 'vkrot --help')");
  }
  std::map<std::string, const CLI::Option*> names;
  for (const CLI::Option* option : commands.front()->get_options()) {
    for (const std::string& n : option->get_lnames()) names["--" + n] = option;
    for (const std::string& n : option->get_snames()) names["-" + n] = option;
  }
  for (auto a = first + 1; a != args.end() && *a != "--"; ++a) {
    const auto flag = names.find(*a);
    if (flag == names.end() || flag->second->get_items_expected_min() == 0 || a + 1 == args.end()) {
      continue;
    }
    if (names.count(a[1]) || a[1].starts_with("--")) {
      throw UsageError(*a + ": missing value " + flag->second->get_type_name() + " (found '" +
                       a[1] + "' instead)");
    }
  }
}

int error(const std::string& message, int code) {
  std::fprintf(stderr, "vkrot: %s\n", message.c_str());
  return code;
}

// The rotate command: its flags, and the options they give once parsed.
struct RotateCommand {
  CLI::App* app = nullptr;
  RotateOptions options;
  std::vector<NamedValue> rotations, deskew;
  std::string translate, center, timeProperty, timeRange, format, trajectory, timeUnit, timeBase;
  CLI::Option* translateOption = nullptr;
  CLI::Option* centerOption = nullptr;
  CLI::Option* timePropertyOption = nullptr;
  CLI::Option* timeRangeOption = nullptr;
  CLI::Option* formatOption = nullptr;
  CLI::Option* trajectoryOption = nullptr;
  CLI::Option* timeUnitOption = nullptr;
  CLI::Option* timeBaseOption = nullptr;
  std::string remote;
  CLI::Option* remoteOption = nullptr;

  RotateOptions parsed() const {
    RotateOptions o = options;
    o.rotations = given(rotations);
    o.deskew = given(deskew);
    if (translateOption->count() > 0) o.translate = translate;
    if (centerOption->count() > 0) o.center = center;
    if (timePropertyOption->count() > 0) o.timeProperty = timeProperty;
    if (timeRangeOption->count() > 0) o.timeRange = timeRange;
    if (formatOption->count() > 0) o.format = format;
    if (trajectoryOption->count() > 0) o.trajectory = trajectory;
    if (timeUnitOption->count() > 0) o.timeUnit = timeUnit;
    if (timeBaseOption->count() > 0) o.timeBase = timeBase;
    if (remoteOption->count() > 0) o.remote = remote;
    return o;
  }
};

// Adds the rotate command to `app`; `c` must stay where it is (CLI11 writes into it).
void addRotate(CLI::App& app, RotateCommand& c) {
  RotateOptions& rotate = c.options;
  CLI::App& rotateCmd = *(c.app = app.add_subcommand(
      "rotate",
      "Rotate (and translate, or de-skew) a point cloud: PLY (ascii, binary) or XYZ/CSV text"));
  std::vector<NamedValue>& rotations = c.rotations;
  rotations = {{"--quat-wxyz", {}},     {"--quat-xyzw", {}},
                                       {"--axis-angle-deg", {}}, {"--axis-angle-rad", {}},
                                       {"--matrix", {}},         {"--euler-deg", {}},
                                       {"--euler-rad", {}}};
  addNamed(rotateCmd, rotations[0], "W,X,Y,Z",
           "rotate by the quaternion w,x,y,z: scalar part w FIRST, e.g. 0.7071068,0,0,0.7071068 "
           "(90 deg about z); normalised in double");
  addNamed(rotateCmd, rotations[1], "X,Y,Z,W",
           "rotate by the quaternion x,y,z,w: scalar part w LAST (glm/Eigen memory order), e.g. "
           "0,0,0.7071068,0.7071068 (90 deg about z)");
  addNamed(rotateCmd, rotations[2], "AX,AY,AZ,DEG",
           "rotate by DEG degrees (counter-clockwise) about the axis ax,ay,az (any non-zero "
           "length), e.g. 0,0,1,30");
  addNamed(rotateCmd, rotations[3], "AX,AY,AZ,RAD",
           "rotate by RAD radians (counter-clockwise) about the axis ax,ay,az, e.g. 0,0,1,0.5236");
  addNamed(rotateCmd, rotations[4], "M00,M01,...",
           "a row-major 3x3 rotation (9 values) or 4x4 rigid pose (16 values: rotation, "
           "translation in the last column, last row 0,0,0,1), e.g. a scanner's or SLAM pose; "
           "rejected unless orthonormal with det +1 within 1e-6 (the message says which check "
           "failed)");
  addNamed(rotateCmd, rotations[5], "[e:|i:]SEQ:A,B,C",
           "Euler angles in degrees: SEQ:A,B,C, e.g. zyx:90,10,0 = yaw 90, pitch 10, roll 0. "
           "INTRINSIC by default (rotating axes: A about SEQ[0], then B about the new SEQ[1], then "
           "C about the newer SEQ[2]); prefix e: for EXTRINSIC (fixed axes, A applied first), "
           "e.g. e:xyz:0,10,90 is the same rotation; i: is the explicit intrinsic prefix. Any "
           "of the 12 sequences; letters in either case (unlike SciPy, case does not pick the "
           "convention)");
  addNamed(rotateCmd, rotations[6], "[e:|i:]SEQ:A,B,C",
           "as --euler-deg, angles in radians");
  CLI::Option*& translateOption = c.translateOption;
  translateOption = rotateCmd.add_option(
      "--translate", c.translate,
      "then translate by tx,ty,tz (added to a 4x4 --matrix's translation): p' = R (p - c) + c + t");
  translateOption->type_name("TX,TY,TZ");
  CLI::Option*& centerOption = c.centerOption;
  centerOption = rotateCmd.add_option(
      "--center", c.center,
      "rotate about the point cx,cy,cz instead of the origin, or about 'centroid': the mean "
      "of the input's points (computed in a first pass, so IN must be a regular file, not "
      "standard input)");
  centerOption->type_name("CX,CY,CZ|centroid");
  rotateCmd.add_flag("--inverse", rotate.inverse,
                     "apply the inverse of the whole transform (rotation, centre and "
                     "translation): undoes the same command without --inverse");
  std::vector<NamedValue>& deskewFlags = c.deskew;
  deskewFlags = {{"--start-quat-wxyz", {}},
                                         {"--start-translate", {}},
                                         {"--end-quat-wxyz", {}},
                                         {"--end-translate", {}}};
  addNamed(rotateCmd, deskewFlags[0], "W,X,Y,Z",
           "de-skew: the sensor's rotation w,x,y,z (scalar first) at the time T0 of the scan's "
           "start; with --end-quat-wxyz, each point gets the pose slerped at tau = (time - T0) / "
           "(T1 - T0) of its --time-property: p' = R(tau) p + t(tau)");
  addNamed(rotateCmd, deskewFlags[1], "TX,TY,TZ",
           "de-skew: the sensor's translation at T0 (default 0,0,0)");
  addNamed(rotateCmd, deskewFlags[2], "W,X,Y,Z",
           "de-skew: the sensor's rotation w,x,y,z at the time T1 of the scan's end");
  addNamed(rotateCmd, deskewFlags[3], "TX,TY,TZ",
           "de-skew: the sensor's translation at T1 (default 0,0,0); linear in tau in between");
  CLI::Option*& timePropertyOption = c.timePropertyOption;
  timePropertyOption = rotateCmd.add_option(
      "--time-property", c.timeProperty,
      "de-skew: the per-point time, a scalar vertex property of a PLY file (e.g. timestamp, "
      "time, t) or a column of an XYZ file named by its header line");
  timePropertyOption->type_name("NAME");
  CLI::Option*& timeRangeOption = c.timeRangeOption;
  timeRangeOption = rotateCmd.add_option(
      "--time-range", c.timeRange,
      "de-skew: the times T0,T1 of the start and end poses (tau may leave [0, 1]: it "
      "extrapolates); default: the min and max of the time property, from a first pass over "
      "IN (a regular file: required when reading standard input)");
  timeRangeOption->type_name("T0,T1");
  c.trajectoryOption = rotateCmd.add_option(
      "--trajectory", c.trajectory,
      "de-skew along a trajectory: a TUM file (evo, ORB-SLAM, KISS-ICP), one pose per line "
      "'timestamp tx ty tz qx qy qz qw' (seconds; quaternion scalar LAST), at least 2, "
      "timestamps strictly increasing, '#' comments. Each point gets the pose at its own time "
      "(--time-property, with --time-unit and --time-base): the rotations slerped and the "
      "translations linear in time between the two poses around it. A point outside the "
      "trajectory's time range is exit 3 naming it. Not with a rotation flag, --translate, "
      "--center, --inverse, --start-*/--end-* or --time-range");
  c.trajectoryOption->type_name("FILE");
  c.timeUnitOption = rotateCmd.add_option(
      "--time-unit", c.timeUnit,
      "--trajectory: the unit of the --time-property values: s (default), ms, us or ns (e.g. "
      "Ouster 't' and Autoware 'time_stamp': uint32 ns after the sweep start)");
  c.timeUnitOption->type_name("s|ms|us|ns");
  c.timeBaseOption = rotateCmd.add_option(
      "--time-base", c.timeBase,
      "--trajectory: seconds added to every point time, on the trajectory's clock: a point's "
      "time is TIME_BASE + value x TIME_UNIT. A number (default 0: the values are times on the "
      "trajectory's clock already, e.g. Hesai's float64 Unix-seconds 'timestamp'), e.g. the "
      "sweep's start time for Ouster 't'; or 'first-pose': the first pose's timestamp (the "
      "values count from the trajectory's start)");
  c.timeBaseOption->type_name("SECONDS|first-pose");
  rotateCmd.add_flag("--spline", rotate.spline,
                     "--trajectory: each point's rotation from the C2 cubic rotation spline through "
                     "all the poses (SciPy RotationSpline, as 'vkrot interpolate --spline') instead "
                     "of the slerp between the two poses around its time; the translation stays "
                     "linear in time");
  CLI::Option*& formatOption = c.formatOption;
  formatOption = rotateCmd.add_option(
      "--format", c.format,
      "output format (default: the input's format and PLY encoding): a PLY encoding ascii, "
      "binary (= binary_little_endian), binary_little_endian, binary_big_endian, or xyz "
      "(text 'x y z [nx ny nz]' per line; from PLY only the points and normals are kept). "
      "XYZ input becomes PLY through a temporary file in $TMPDIR (else /tmp)");
  formatOption->type_name("FORMAT");
  rotateCmd.add_flag("--progress", rotate.progress,
                     "print progress (points done / total, MB/s) to stderr; on by default when "
                     "stderr is a terminal");
  rotateCmd.add_option("--chunk-points", rotate.chunkPoints, "points per chunk (expert)")
      ->group("");
  rotateCmd.add_flag("--check", rotate.check,
                     "also compare every transformed point with the exact result (R p + t in "
                     "long double from the input's values) and report the largest error "
                     "(absolute, and in FLT_EPSILON*|p|); exit 1 and write nothing if a point "
                     "exceeds its documented bound, 8.5 FLT_EPSILON*|p - o| with |p - o| <= |p| "
                     "(de-skew: the device's rotation of p - o against the CPU reference's, within "
                     "8 FLT_EPSILON*|p| + 8e-7 |p|; --trajectory: 2 (8 FLT_EPSILON + 1.6e-6) |p - o|)");
  rotateCmd.add_flag("--round-integer-positions", rotate.roundIntegerPositions,
                     "accept PLY vertices whose x, y or z are integers (char ... uint): each "
                     "result is rounded to the nearest integer, and the largest rounding is "
                     "reported on stderr (without it such files are rejected, exit 3)");
  rotateCmd.add_flag("-v,--verbose,--stats", rotate.stats,
                     "print to stderr what was done: backend and device, number of points, "
                     "times of read+parse, engine setup, rotation, check and write");
  addOutput(rotateCmd, rotate.input, rotate.output);
  addCommon(rotateCmd, rotate.common);
  addRemote(rotateCmd, c.remote, c.remoteOption);
  rotateCmd.footer(std::string(kRotateFooter) + kExitCodes);
}

// The slerp command: its flags, and the options they give once parsed.
struct SlerpCommand {
  CLI::App* app = nullptr;
  SlerpOptions options;
  std::vector<NamedValue> ends;
  std::string t;
  CLI::Option* tOption = nullptr;
  std::string remote;
  CLI::Option* remoteOption = nullptr;

  SlerpOptions parsed() const {
    SlerpOptions o = options;
    for (const FlagValue& f : given(ends)) (f.flag.starts_with("--from") ? o.from : o.to).push_back(f);
    if (tOption->count() > 0) o.t = t;
    if (remoteOption->count() > 0) o.remote = remote;
    return o;
  }
};

// Adds the slerp command to `app`; `c` must stay where it is (CLI11 writes into it).
void addSlerp(CLI::App& app, SlerpCommand& c) {
  SlerpOptions& slerp = c.options;
  CLI::App& slerpCmd = *(c.app = app.add_subcommand(
      "slerp", "Spherical linear interpolation of quaternions (written w x y z)"));
  std::vector<NamedValue>& ends = c.ends;
  ends = {
      {"--from-wxyz", {}}, {"--from-xyzw", {}}, {"--to-wxyz", {}}, {"--to-xyzw", {}}};
  addNamed(slerpCmd, ends[0], "W,X,Y,Z",
           "start quaternion q0 (t = 0) as w,x,y,z: scalar first");
  addNamed(slerpCmd, ends[1], "X,Y,Z,W",
           "start quaternion q0 (t = 0) as x,y,z,w: scalar last");
  addNamed(slerpCmd, ends[2], "W,X,Y,Z",
           "end quaternion q1 (t = 1) as w,x,y,z: scalar first");
  addNamed(slerpCmd, ends[3], "X,Y,Z,W",
           "end quaternion q1 (t = 1) as x,y,z,w: scalar last");
  c.tOption = slerpCmd.add_option(
      "--t", c.t, "comma-separated interpolation parameters, e.g. 0,0.5,1 or -0.5,1.5");
  c.tOption->type_name("T1,T2,...");
  slerpCmd.add_flag("--direct", slerp.direct,
                    "interpolate along the direct arc: do not negate q1 when dot(q0, q1) < 0");
  slerpCmd.add_flag("--xyzw", slerp.xyzw,
                    "input lines and output quaternions in x y z w order (scalar last) "
                    "instead of w x y z");
  slerpCmd.add_flag("--check", slerp.check,
                    "also compute the exact slerp in double and report the largest angle "
                    "error; exit 1 and write nothing if it exceeds the documented bound");
  slerpCmd.add_flag("-v,--verbose,--stats", slerp.stats,
                    "print to stderr what was done: backend and device, count, times");
  addOutput(slerpCmd, slerp.input, slerp.output);
  addCommon(slerpCmd, slerp.common);
  addRemote(slerpCmd, c.remote, c.remoteOption);
  slerpCmd.footer(std::string(kSlerpFooter) + kInputFormat + kExitCodes);
}

#ifdef VKROT_HAVE_SERVICE
// A number of seconds given on the command line: finite and above 0 (0, negative and NaN durations
// would otherwise read as "not given").
const CLI::Validator kPositiveSeconds(
    [](std::string& text) -> std::string {
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || !std::isfinite(v) || !(v > 0)) {
        return "expected a number of seconds above 0, got '" + text + "'";
      }
      return {};
    },
    "");

// The loadgen command (loadgen.hpp).
CLI::App* addLoadgen(CLI::App& app, LoadgenOptions& o) {
  CLI::App* c = app.add_subcommand(
      "loadgen",
      "Load a rotation service (vkrot serve) from N clients, every response checked against "
      "the CPU reference; or --bench: the service benchmark");
  c->add_option("--remote", o.remote, "the service: unix:PATH or host:port")
      ->type_name("ADDR")
      ->required();
  c->add_option("--clients", o.clients, "concurrent clients, one connection each")
      ->capture_default_str();
  c->add_option("--calls", o.calls, "calls in all (default 1000 when no --duration)");
  c->add_option("--duration", o.duration, "stop after SECONDS")
      ->type_name("SECONDS")
      ->check(kPositiveSeconds);
  c->add_option("--ops", o.ops,
                "operations, comma-separated: rotate, axis-angle, euler, per-point, slerp, "
                "slerp-arc, compose, transform, deskew, shared")
      ->capture_default_str();
  c->add_option("--sizes", o.sizes, "points (elements) per call, one picked at random per call")
      ->capture_default_str();
  c->add_option("--stream-fraction", o.streamFraction,
                "share of point calls sent through the streaming RPCs in chunks")
      ->capture_default_str();
  c->add_option("--seed", o.seed, "random seed")->capture_default_str();
  c->add_flag("--shared", o.shared, "also rotate in a shared-memory region (unix: only)");
  c->add_flag("--quiet", o.quiet, "print the summary line only");
  c->add_flag("--bench", o.bench,
              "the benchmark: 64 clients x 64-point Rotate vs Empty, one OS1-128 frame Deskew "
              "over TCP (--tcp) vs a raw TCP echo, and over shared memory vs the in-process "
              "Engine");
  c->add_option("--tcp", o.tcp, "--bench: the server's TCP address")->type_name("HOST:PORT");
  c->add_option("--bench-seconds", o.benchSeconds, "--bench: seconds per measurement")
      ->check(kPositiveSeconds)
      ->capture_default_str();
  c->add_option("--backend", o.backend, "--bench: the in-process Engine's backend")
      ->capture_default_str();
  c->add_option("--server-pid", o.serverPid, "sample this server process's VmRSS every second")
      ->type_name("PID");
  c->add_option("--rss-warmup", o.rssWarmup,
                "--server-pid: seconds before the RSS samples count (default: a fifth of "
                "--duration, at most 60)")
      ->type_name("SECONDS");
  c->add_option("--max-rss-growth", o.maxRssGrowth,
                "--server-pid: exit 1 when (max - min) / min of the RSS after the warm-up exceeds this")
      ->type_name("FRACTION");
  c->add_option("--frame-streams", o.frameStreams,
                "sustained OS1-128 streams (a 262,144-point Deskew every 100 ms each) for 1..N "
                "streams, --duration seconds each (default 5): the largest count with p99 <= 100 ms")
      ->type_name("N");
  c->add_flag("--frame-shared", o.frameShared, "--frame-streams: frames in shared-memory regions (unix: only)");
  c->footer(
      "Exit code 0 when every call succeeded and every result was within its bound of the CPU "
      "reference; 1 on any error or mismatch (the first ones are printed to stderr).\n\n"
      "Example:\n"
      "  vkrot loadgen --remote unix:$XDG_RUNTIME_DIR/vkrot.sock --clients 8 --duration 10\n\n");
  return c;
}
#endif

int run(int argc, char** argv) {
  CLI::App app("vkrot " VKROT_VERSION
               ": rotate 3-D points and interpolate quaternions with Vulkan compute shaders\n"
               "(or the scalar CPU reference).",
               "vkrot");
  app.get_formatter()->column_width(kHelpColumn);
  app.require_subcommand(1);
  app.set_version_flag("--version", "vkrot " VKROT_VERSION);
  app.footer(std::string(kToolFooter) + kExitCodes);

  DevicesOptions devices;
  CLI::App& devicesCmd =
      *app.add_subcommand("devices", "List the Vulkan devices and show which one vkrot uses");
  addCommon(devicesCmd, devices.common);
  devicesCmd.footer(std::string(kDevicesFooter) + kExitCodes);

  RotateCommand rotate;
  addRotate(app, rotate);
  SlerpCommand slerp;
  addSlerp(app, slerp);
  ConvertCommand convert;
  addConvert(app, convert);
  addCommon(*convert.app, convert.common);
  MeanCommand mean;
  addMean(app, mean);
  AlignCommand align;
  addAlign(app, align);
  InterpolateCommand interpolate;
  addInterpolate(app, interpolate);
  SelftestCommand selftest;
  addSelftest(app, selftest);
#ifdef VKROT_HAVE_SERVICE
  LoadgenOptions loadgen;
  CLI::App* loadgenCmd = addLoadgen(app, loadgen);
  ServeCommand serve;
  addServe(app, serve);
#endif

  for (CLI::App* command : app.get_subcommands([](CLI::App*) { return true; })) {
    for (CLI::Option* option : command->get_options()) {
      option->description(wrap(option->get_description()));
    }
  }

  std::vector<std::string> args = arguments(argc, argv);
  precheck(app, args);
  std::reverse(args.begin(), args.end());  // CLI11 takes the arguments last first
  try {
    app.parse(args);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    const auto parsed = app.get_subcommands();
    const std::string command = parsed.empty() ? "" : " " + parsed.front()->get_name();
    if (parsed.empty() && dynamic_cast<const CLI::RequiredError*>(&e)) {
      return error("a command is required: " + commandList(app, "or") + " (see 'vkrot --help')",
                   kExitUsage);
    }
    return error(std::string(e.what()) + " (see 'vkrot" + command + " --help')", kExitUsage);
  }

  if (devicesCmd.parsed()) return runDevices(devices);
#ifdef VKROT_HAVE_SERVICE
  if (loadgenCmd->parsed()) return runLoadgen(loadgen);
#endif
  if (rotate.app->parsed()) return runRotate(rotate.parsed());
  if (convert.app->parsed()) return runConvert(convert);
  if (mean.app->parsed()) return runMean(mean);
  if (align.app->parsed()) return runAlign(align);
  if (interpolate.app->parsed()) return runInterpolate(interpolate);
  if (selftest.app->parsed()) return runSelftest(selftest);
#ifdef VKROT_HAVE_SERVICE
  if (serve.app->parsed()) return runServe(serve);
#endif
  return runSlerp(slerp.parsed());
}

int exitCode(const Error& e) {
  switch (e.kind()) {
    case Error::Kind::InvalidArgument: return kExitUsage;
    case Error::Kind::Input: return kExitInput;
    case Error::Kind::NoDevice:
    case Error::Kind::Vulkan: return kExitDevice;
    case Error::Kind::Io: return kExitFailure;
  }
  return kExitFailure;
}

}  // namespace
}  // namespace vkrot::cli

namespace vkrot::cli {
namespace {

// Whatever went to standard output (listings, --help, --version, the results of a command that
// writes through stdio) really arrived: a failed write (a full disk, /dev/full, a closed pipe)
// is exit 1, not a silent success.
int checkStdout(int code) {
  std::cout.flush();
  const bool streamFailed = !std::cout;
  errno = 0;
  if (std::fflush(stdout) == 0 && !std::ferror(stdout) && !streamFailed) return code;
  const int err = errno;
  const std::string reason = err != 0 ? std::strerror(err) : "write error";
  return error("writing standard output failed: " + reason, code == kExitOk ? kExitFailure : code);
}

}  // namespace
}  // namespace vkrot::cli

int main(int argc, char** argv) {
  using namespace vkrot::cli;
  try {
    return checkStdout(run(argc, argv));
  } catch (const UsageError& e) {
    return error(e.what(), kExitUsage);
  } catch (const CheckFailed& e) {
    return error(e.what(), kExitFailure);
  } catch (const vkrot::Error& e) {
    // The library says what is missing; the tool's own way round it is the tool's to say.
    if (e.kind() == vkrot::Error::Kind::NoDevice) {
      std::string message = e.what();
      const std::string library = "or use a CPU backend";
      if (message.ends_with(library)) {
        message.replace(message.size() - library.size(), library.size(), "or run with --backend cpu");
      } else {
        message += " (or run with --backend cpu)";
      }
      return error(message, exitCode(e));
    }
    return error(e.what(), exitCode(e));
  } catch (const std::bad_alloc&) {
    return error("out of memory", kExitFailure);
  } catch (const std::exception& e) {
    return error(e.what(), kExitFailure);
  } catch (...) {
    return error("unknown error", kExitFailure);
  }
}
