// TUM trajectory files (tum.hpp).
#include "tum.hpp"

#include <charconv>
#include <string_view>

#include "io.hpp"
#include "text_format.hpp"
#include "vkrot/error.hpp"

namespace vkrot::cli {
namespace {

[[noreturn]] void bad(const std::string& message) { throw Error(Error::Kind::Input, message); }

std::string text(double v) {
  char buf[32];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

bool separator(char c) { return c == ' ' || c == '\t' || c == '\r' || c == ','; }

// A field of a line and its 1-based column.
struct Field {
  std::string_view text;
  std::size_t column;
};

std::vector<Field> fields(std::string_view line) {
  std::vector<Field> out;
  for (std::size_t i = 0; i < line.size();) {
    while (i < line.size() && separator(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !separator(line[i])) ++i;
    if (i > start) out.push_back({line.substr(start, i - start), start + 1});
  }
  return out;
}

}  // namespace

std::vector<Pose> TumTrajectory::poses() const {
  std::vector<Pose> out;
  out.reserve(times.size());
  for (std::size_t i = 0; i < times.size(); ++i) out.push_back(Pose::fromRotation(rotations[i], translations[i]));
  return out;
}

TumTrajectory readTum(const std::string& path) {
  const Input input(path);
  TumTrajectory tr;
  tr.name = input.name();
  static const char* const kNames[8] = {"timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
  std::string_view rest = input.text();
  for (std::size_t line = 1; !rest.empty(); ++line) {
    const std::size_t nl = rest.find('\n');
    const std::string_view l = rest.substr(0, nl);
    rest = nl == std::string_view::npos ? std::string_view() : rest.substr(nl + 1);
    const std::vector<Field> f = fields(l);
    if (f.empty() || f[0].text.starts_with("#")) continue;
    const std::string where = tr.name + ":" + std::to_string(line) + ":";
    if (f.size() != 8) {
      const std::size_t column = f.size() > 8 ? f[8].column : l.size() + 1;
      bad(where + std::to_string(column) + ": expected 8 fields 'timestamp tx ty tz qx qy qz qw', found " +
          std::to_string(f.size()));
    }
    double v[8];
    for (int k = 0; k < 8; ++k) {
      if (parseDouble(f[k].text, v[k]) != NumberStatus::Ok) {
        bad(where + std::to_string(f[k].column) + ": " + kNames[k] + " " + quoteToken(f[k].text) +
            " is not a finite number");
      }
    }
    if (!tr.times.empty() && !(v[0] > tr.times.back())) {
      bad(where + std::to_string(f[0].column) + ": timestamp " + quoteToken(f[0].text) +
          " is not after the previous pose's (" + text(tr.times.back()) +
          "); TUM poses must be in strictly increasing time");
    }
    if (v[4] == 0 && v[5] == 0 && v[6] == 0 && v[7] == 0) {
      bad(where + std::to_string(f[4].column) + ": the quaternion qx qy qz qw is zero, not a rotation");
    }
    tr.times.push_back(v[0]);
    tr.translations.emplace_back(v[1], v[2], v[3]);
    tr.rotations.push_back(ref::quatFromXyzw(v[4], v[5], v[6], v[7]));
  }
  if (tr.times.size() < 2) {
    bad(tr.name + ": a trajectory needs at least 2 poses ('timestamp tx ty tz qx qy qz qw' lines), found " +
        std::to_string(tr.times.size()));
  }
  return tr;
}

}  // namespace vkrot::cli
