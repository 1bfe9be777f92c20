#include "report.hpp"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <map>
#include <ostream>

namespace bench {
namespace {

std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string format(const char* fmt, ...) {
  char buffer[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buffer, sizeof buffer, fmt, args);
  va_end(args);
  return buffer;
}

// Three significant figures or so, without exponent for the ranges that occur.
std::string rate(double x) {
  if (x >= 100) return format("%.0f", x);
  if (x >= 10) return format("%.1f", x);
  if (x >= 1) return format("%.2f", x);
  return format("%.3f", x);
}

std::string duration(double seconds) {
  if (seconds >= 1) return format("%.2f s", seconds);
  if (seconds >= 1e-3) return format("%.2f ms", seconds * 1e3);
  return format("%.1f us", seconds * 1e6);
}

std::string pad(const std::string& s, std::size_t width) {
  // Column widths count code points, not bytes (names contain "×" and "·").
  std::size_t cps = 0;
  for (unsigned char c : s) cps += (c & 0xC0) != 0x80;
  return cps >= width ? s : s + std::string(width - cps, ' ');
}

std::string padLeft(const std::string& s, std::size_t width) {
  return s.size() >= width ? s : std::string(width - s.size(), ' ') + s;
}

nlohmann::json timingJson(const Timing& t) {
  return {{"median", t.median},
          {"min", t.min},
          {"max", t.max},
          {"q1", t.q1},
          {"q3", t.q3},
          {"samples", t.seconds},
          {"passes_per_rep", t.passesPerRep},
          {"reps", t.seconds.size()},
          {"reps_requested", t.repsRequested},
          {"cpu_per_wall", t.cpuPerWall}};
}

}  // namespace

const char* toString(RowKind kind) {
  switch (kind) {
    case RowKind::Limit: return "limit";
    case RowKind::Peer: return "peer";
    case RowKind::Reference: return "reference";
    case RowKind::Vkrot: return "vkrot";
  }
  return "unknown";
}

void finalise(std::vector<Row>& rows) {
  double bw1 = 0, bwAll = 0, best = 0;
  std::string bestName;
  for (const Row& r : rows) {
    if (r.kind == RowKind::Limit) (r.threads == 1 ? bw1 : bwAll) = r.gbs();
    if (r.kind == RowKind::Peer && r.mpts() > best) {
      best = r.mpts();
      bestName = r.path;
    }
  }
  if (bwAll == 0) bwAll = bw1;  // --threads 1
  for (Row& r : rows) {
    r.bandwidth1 = bw1;
    r.bandwidthAll = bwAll;
    r.bestPeerMpts = best;
    r.bestPeer = bestName;
  }
}

void printHeader(std::ostream& out, const Report& report) {
  const MachineInfo& m = report.machine;
  out << "vkrot_bench (vkrot " << VKROT_VERSION << ")\n"
      << "CPU:      " << m.cpuModel << ", " << m.logicalCpus << " logical CPUs, "
      << format("%.1f", m.memoryGiB) << " GiB memory (" << m.cpuDetail << ")\n"
      << "OS:       " << m.kernel << "; at start: load average " << report.loadStart
      << ", CPU pressure " << (report.pressureStart.empty() ? "n/a" : report.pressureStart) << "\n"
      << "Compiler: " << m.compiler << "; " << m.buildType << ": " << m.flags << "\n";
  if (report.devices.empty()) out << "Vulkan:   no device\n";
  for (const auto& d : report.devices) {
    out << "Vulkan:   [" << d["index"].get<int>() << "] " << d["name"].get<std::string>() << " ("
        << d["type"].get<std::string>() << "), driver " << d["driver"].get<std::string>()
        << ", Vulkan " << d["api"].get<std::string>()
        << (d["usable"].get<bool>() ? "" : ", not usable: " + d["rejected"].get<std::string>())
        << "\n";
  }
  out << "Env:      ";
  if (report.environment.empty())
    out << "(none of LP_NUM_THREADS, VK_*_LAYERS, MESA_SHADER_CACHE_* set)";
  for (const auto& e : report.environment) out << e << "  ";
  out << "\n";
  const auto& c = report.config;
  out << "Timing:   median of " << c["reps"].get<int>()
      << " repetitions (fewer where a row would exceed " << c["budget_s"].get<double>()
      << " s; shown), each repetition one or more whole passes lasting >= "
      << c["min_sample_ms"].get<double>() << " ms; spread = min..max over repetitions\n"
      << "Columns:  GB/s = bytes read + written per element x elements/s; %BW = of the in-place "
         "stream\n"
      << "          measured at the same bytes per pass (all threads / 1 thread); x peer = Mpts/s "
         "over\n"
      << "          the fastest glm/Eigen loop at that N (peers are single-threaded)\n";
  for (const auto& note : report.notes) out << "Note:     " << note << "\n";
  out << std::flush;
}

void printTable(std::ostream& out, const OpInfo& op, std::size_t n, const std::vector<Row>& rows) {
  out << "\n== " << op.title << ", N = " << sizeLabel(n) << " (" << n << "; "
      << format("%g", op.bytesPerPoint) << " B/element read+written)\n";
  out << "   " << pad("path", 50) << padLeft("Mpts/s", 9) << "  " << pad("[min..max]", 15)
      << padLeft("GB/s", 7) << padLeft("%BW all", 9) << padLeft("%BW 1T", 8) << padLeft("x peer", 8)
      << padLeft("cpu", 6) << padLeft("reps", 10) << "  check\n";
  for (const Row& r : rows) {
    std::string check = "-";
    if (r.checked) {
      check = format("%s %.1e", r.checkOk ? "ok" : "FAILED", r.checkError);
      if (!r.checkOk) check += format(" > %.0e", r.checkTolerance);
    }
    std::string reps = format("%zu", r.timing.seconds.size());
    if (r.timing.passesPerRep > 1) reps += format("x%d", r.timing.passesPerRep);
    if (r.timing.trimmed()) reps += "*";
    out << "   " << pad(r.path, 50) << padLeft(rate(r.mpts()), 9) << "  "
        << pad("[" + rate(r.mptsLow()) + ".." + rate(r.mptsHigh()) + "]", 15)
        << padLeft(rate(r.gbs()), 7) << padLeft(format("%.0f%%", r.pctBandwidthAll()), 9)
        << padLeft(format("%.0f%%", r.pctBandwidth1()), 8)
        << padLeft(r.kind == RowKind::Limit ? "-" : format("%.2f", r.ratioBestPeer()), 8)
        << padLeft(format("%.0f%%", 100 * r.timing.cpuPerWall), 6) << padLeft(reps, 10) << "  "
        << check << (r.note.empty() ? "" : "  (" + r.note + ")") << "\n";
  }
  if (std::any_of(rows.begin(), rows.end(), [](const Row& r) { return r.timing.trimmed(); })) {
    out << "   * fewer repetitions than asked: the row would have exceeded the time budget\n";
  }
  out << std::flush;
}

void printFixedCosts(std::ostream& out, const std::vector<FixedCost>& fixed) {
  if (fixed.empty()) return;
  out << "\n== Vulkan fixed costs (median [min..max] over repetitions)\n";
  std::string device;
  for (const FixedCost& f : fixed) {
    if (f.device != device) {
      device = f.device;
      out << "   device: " << device << "\n";
    }
    out << "   " << pad(f.what, 64) << padLeft(duration(f.timing.median), 10) << "  ["
        << duration(f.timing.min) << ".." << duration(f.timing.max)
        << "]  n=" << f.timing.seconds.size()
        << (f.timing.passesPerRep > 1 ? format("x%d", f.timing.passesPerRep) : std::string())
        << (f.note.empty() ? "" : "  (" + f.note + ")") << "\n";
  }
  out << std::flush;
}

void printSummary(std::ostream& out, const Report& report) {
  out << "\n== Summary: Mpts/s at each N; vkrot rows: (ratio to the best peer, % of all-thread "
         "bandwidth)\n";
  for (const OpInfo& op : report.ops) {
    std::vector<std::size_t> sizes;
    std::vector<std::pair<std::string, std::string>> paths;  // id, name, in first-seen order
    std::map<std::pair<std::string, std::size_t>, const Row*> byKey;
    std::map<std::size_t, const Row*> bestPeer;
    for (const Row& r : report.rows) {
      if (r.op != op.key) continue;
      if (std::find(sizes.begin(), sizes.end(), r.n) == sizes.end()) sizes.push_back(r.n);
      if (r.kind == RowKind::Peer) {
        if (!bestPeer[r.n] || r.mpts() > bestPeer[r.n]->mpts()) bestPeer[r.n] = &r;
        continue;
      }
      if (r.kind == RowKind::Limit && r.threads == 1) continue;
      byKey[{r.pathId, r.n}] = &r;
      if (std::none_of(paths.begin(), paths.end(),
                       [&](const auto& p) { return p.first == r.pathId; })) {
        paths.emplace_back(r.pathId, r.path);
      }
    }
    if (sizes.empty()) continue;
    out << "   " << op.title << "\n   " << pad("", 40);
    for (std::size_t n : sizes) out << pad(sizeLabel(n), 22);
    out << "\n";
    const auto line = [&](const std::string& name, auto&& cell) {
      out << "   " << pad(name, 40);
      for (std::size_t n : sizes) out << pad(cell(n), 22);
      out << "\n";
    };
    line("best peer", [&](std::size_t n) {
      const Row* r = bestPeer[n];
      return r ? rate(r->mpts()) + " " + r->pathId : std::string("-");
    });
    for (const auto& [id, name] : paths) {
      line(name.substr(0, 39), [&](std::size_t n) {
        const auto it = byKey.find({id, n});
        if (it == byKey.end()) return std::string("-");
        const Row& r = *it->second;
        if (r.kind == RowKind::Limit) return rate(r.mpts());
        return rate(r.mpts()) + format(" (%.2fx, %.0f%%)", r.ratioBestPeer(), r.pctBandwidthAll());
      });
    }
  }
  out << std::flush;
}

void printIsaTargets(std::ostream& out, const Report& report, unsigned threads) {
  const auto endsWith = [](const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
  };
  bool header = false;
  for (const std::string op : {"rotate-xyz", "rotate-xyzw", "slerp"}) {
    std::map<std::size_t, double> bestNative, glm, glmNative;
    for (const Row& r : report.rows) {
      if (r.op != op || r.kind != RowKind::Peer) continue;
      if (endsWith(r.pathId, "-native")) bestNative[r.n] = std::max(bestNative[r.n], r.mpts());
      if (r.pathId == "glm") glm[r.n] = r.mpts();
      if (r.pathId == "glm-native") glmNative[r.n] = r.mpts();
    }
    for (const Row& r : report.rows) {
      if (r.op != op || r.pathId.rfind("vkrot-cpufast", 0) != 0) continue;
      if (!header) {
        out << "\n== Issue 13 targets, one run (load average " << report.loadStart << " at start, "
            << report.loadEnd << " at end)\n"
            << "   rotate: % of the all-thread in-place stream (>= 90%), x best -march=native peer "
               "(>= 1.5), x best peer;\n"
            << "   slerp: Mpts/s per thread (/" << threads
            << ") over glm::slerp, portable and -march=native (>= 10)\n";
        header = true;
      }
      char line[256];
      const std::string target = r.pathId == "vkrot-cpufast" ? "best" : r.pathId.substr(14);
      if (op == "slerp") {
        const double perThread = r.mpts() / std::max(1u, threads);
        std::snprintf(line, sizeof line, "   %-12s %-6s %-7s %9.1f Mpts/s  %5.1fx glm  %5.1fx glm-native\n",
                      op.c_str(), sizeLabel(r.n).c_str(), target.c_str(), r.mpts(),
                      glm[r.n] > 0 ? perThread / glm[r.n] : 0.0,
                      glmNative[r.n] > 0 ? perThread / glmNative[r.n] : 0.0);
      } else {
        std::snprintf(line, sizeof line, "   %-12s %-6s %-7s %9.1f Mpts/s  %4.0f%% stream  %5.2fx native peer  %5.2fx best peer\n",
                      op.c_str(), sizeLabel(r.n).c_str(), target.c_str(), r.mpts(), r.pctBandwidthAll(),
                      bestNative[r.n] > 0 ? r.mpts() / bestNative[r.n] : 0.0, r.ratioBestPeer());
      }
      out << line;
    }
  }
  out << std::flush;
}

nlohmann::json toJson(const Report& report) {
  using nlohmann::json;
  const MachineInfo& m = report.machine;
  json j;
  j["schema"] = "vkrot-bench/1";
  j["vkrot_version"] = VKROT_VERSION;
  j["machine"] = {{"cpu", m.cpuModel},
                  {"cpu_detail", m.cpuDetail},
                  {"logical_cpus", m.logicalCpus},
                  {"memory_gib", m.memoryGiB},
                  {"kernel", m.kernel},
                  {"compiler", m.compiler},
                  {"flags", m.flags},
                  {"build_type", m.buildType},
                  {"load_start", report.loadStart},
                  {"load_end", report.loadEnd},
                  {"cpu_pressure_start", report.pressureStart},
                  {"cpu_pressure_end", report.pressureEnd},
                  {"environment", report.environment}};
  j["devices"] = report.devices;
  j["config"] = report.config;
  j["notes"] = report.notes;
  j["wall_seconds"] = report.wallSeconds;
  j["all_checks_ok"] = report.allChecksOk;
  json ops = json::array();
  for (const OpInfo& op : report.ops) {
    ops.push_back({{"key", op.key}, {"title", op.title}, {"bytes_per_element", op.bytesPerPoint}});
  }
  j["ops"] = ops;
  json rows = json::array();
  for (const Row& r : report.rows) {
    json row = {{"op", r.op},
                {"n", r.n},
                {"path_id", r.pathId},
                {"path", r.path},
                {"kind", toString(r.kind)},
                {"threads", r.threads},
                {"bytes_per_element", r.bytesPerPoint},
                {"seconds_per_pass", timingJson(r.timing)},
                {"mpts", {{"median", r.mpts()}, {"min", r.mptsLow()}, {"max", r.mptsHigh()}}},
                {"gbs", r.gbs()},
                {"pct_bandwidth_all_threads", r.pctBandwidthAll()},
                {"pct_bandwidth_1_thread", r.pctBandwidth1()},
                {"bandwidth_all_threads_gbs", r.bandwidthAll},
                {"bandwidth_1_thread_gbs", r.bandwidth1},
                {"best_peer", r.bestPeer},
                {"ratio_best_peer", r.ratioBestPeer()},
                {"note", r.note}};
    if (r.checked) {
      row["check"] = {
          {"ok", r.checkOk}, {"max_error", r.checkError}, {"tolerance", r.checkTolerance}};
    }
    rows.push_back(std::move(row));
  }
  j["results"] = rows;
  json fixed = json::array();
  for (const FixedCost& f : report.fixed) {
    fixed.push_back({{"device", f.device},
                     {"id", f.id},
                     {"what", f.what},
                     {"seconds", timingJson(f.timing)},
                     {"note", f.note}});
  }
  j["fixed_costs"] = fixed;
  return j;
}

}  // namespace bench
