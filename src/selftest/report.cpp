// The self-test's table and JSON.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "selftest/selftest.hpp"

namespace vkrot::selftest {
namespace {

std::string number(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  if (std::isnan(x)) return "nan";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

std::string jsonNumber(double x) {
  if (!std::isfinite(x)) return "null";  // JSON has no inf: a non-finite error reads as null
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string rate(double perSecond) {
  if (perSecond <= 0) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g M/s", perSecond / 1e6);
  return buf;
}

}  // namespace

std::vector<std::string> Report::failures() const {
  std::vector<std::string> out;
  for (const Row& r : rows) {
    if (r.passed()) continue;
    std::string why = r.name + ": " + number(r.maxError) + " " + r.unit;
    why += r.maxError <= r.bound ? " (within " + number(r.bound) + ")" : " > bound " + number(r.bound);
    if (!r.unit2.empty() && r.maxError2 > r.bound2) {
      why += "; " + number(r.maxError2) + " " + r.unit2 + " > bound " + number(r.bound2);
    }
    if (r.nonFinite) why += " (a finite input gave a non-finite result)";
    out.push_back(why);
  }
  return out;
}

std::string formatTable(const Report& report) {
  std::ostringstream s;
  s << "vkrot selftest on " << report.device.name << " (" << report.device.type << ", " << report.device.driver
    << ")" << (report.quick ? ", quick" : "") << "\n";
  char line[256];
  std::snprintf(line, sizeof line, "%-8s %-30s %15s %15s  %-22s %8s %-6s %12s\n", "group", "function", "max error",
                "bound", "unit", "cases", "result", "throughput");
  s << line;
  for (const Row& r : report.rows) {
    std::string unit = r.unit;
    std::string err = number(r.maxError), bound = r.informational ? "-" : number(r.bound);
    if (!r.unit2.empty()) {
      err += "/" + number(r.maxError2);
      bound += "/" + number(r.bound2);
      unit += ", " + r.unit2;
    }
    std::snprintf(line, sizeof line, "%-8s %-30s %15s %15s  %-22s %8zu %-6s %12s\n", r.group.c_str(), r.name.c_str(),
                  err.c_str(), bound.c_str(), unit.c_str(), r.cases,
                  r.informational ? "info" : r.passed() ? "pass" : "FAIL", rate(r.throughput()).c_str());
    s << line;
  }
  std::size_t failed = report.failures().size();
  s << (failed == 0 ? "all " + std::to_string(report.rows.size()) + " rows within their bounds\n"
                    : std::to_string(failed) + " of " + std::to_string(report.rows.size()) + " rows beyond their bounds\n");
  return s.str();
}

std::string toJson(const std::vector<Report>& reports) {
  std::ostringstream s;
  s << "{\n  \"vkrot_selftest\": 1,\n  \"devices\": [";
  for (std::size_t d = 0; d < reports.size(); ++d) {
    const Report& rep = reports[d];
    s << (d ? "," : "") << "\n    {\n      \"device\": " << quoted(rep.device.name) << ",\n      \"type\": "
      << quoted(rep.device.type) << ",\n      \"driver\": " << quoted(rep.device.driver)
      << ",\n      \"quick\": " << (rep.quick ? "true" : "false") << ",\n      \"passed\": "
      << (rep.passed() ? "true" : "false") << ",\n      \"rows\": [";
    for (std::size_t i = 0; i < rep.rows.size(); ++i) {
      const Row& r = rep.rows[i];
      s << (i ? "," : "") << "\n        {\"group\": " << quoted(r.group) << ", \"name\": " << quoted(r.name)
        << ", \"unit\": " << quoted(r.unit) << ", \"max_error\": " << jsonNumber(r.maxError)
        << ", \"bound\": " << (r.informational ? "null" : jsonNumber(r.bound));
      if (!r.unit2.empty()) {
        s << ", \"unit2\": " << quoted(r.unit2) << ", \"max_error2\": " << jsonNumber(r.maxError2)
          << ", \"bound2\": " << jsonNumber(r.bound2);
      }
      s << ", \"informational\": " << (r.informational ? "true" : "false") << ", \"passed\": "
        << (r.passed() ? "true" : "false") << ", \"non_finite\": " << (r.nonFinite ? "true" : "false")
        << ", \"cases\": " << r.cases << ", \"seconds\": " << jsonNumber(r.seconds)
        << ", \"per_second\": " << jsonNumber(r.throughput()) << "}";
    }
    s << "\n      ]\n    }";
  }
  s << "\n  ]\n}\n";
  return s.str();
}

}  // namespace vkrot::selftest
