// Measures vkrot_io's throughput on a large binary PLY with normals (not part of the test suite):
//   vkrot_io_throughput [points = 10000000] [directory = /tmp] [chunk = 1048576]
// Writes <directory>/vkrot_io_<points>.ply once (float x, y, z, nx, ny, nz: 24 bytes a point),
// then times: reading it; reading + rotating + writing it in the same encoding; reading + writing
// it as big-endian; and prints MB/s of input by wall time and by CPU time (user + system: the
// machine may be shared), and the peak resident memory.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "io/point_stream.hpp"

namespace {

using Clock = std::chrono::steady_clock;

void generate(const std::string& path, std::size_t points) {
  vkrot::io::FileSink sink(path);
  const std::string header = "ply\nformat binary_little_endian 1.0\ncomment vkrot_io_throughput\nelement vertex " +
                             std::to_string(points) +
                             "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\n"
                             "property float ny\nproperty float nz\nend_header\n";
  sink.write(reinterpret_cast<const std::byte*>(header.data()), header.size());
  std::vector<float> block;
  constexpr std::size_t kBlock = 1 << 16;
  for (std::size_t first = 0; first < points; first += kBlock) {
    block.clear();
    for (std::size_t i = first; i < std::min(points, first + kBlock); ++i) {
      const auto f = static_cast<float>(i);
      block.insert(block.end(), {f * 0.001f, -f * 0.002f, 3.0f + f * 1e-6f, 0.0f, 0.6f, 0.8f});
    }
    sink.write(reinterpret_cast<const std::byte*>(block.data()), block.size() * sizeof(float));
  }
}

double seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

double cpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

struct Timing {
  double wall, cpu;
};

std::size_t gChunk = std::size_t{1} << 20;

// Reads `in` in chunks of a million points; writes to `out` (unless empty) with `options`.
Timing run(const std::string& in, const std::string& out, const vkrot::io::WriteOptions& options,
           bool rotate) {
  const auto start = Clock::now();
  const double cpu = cpuSeconds();
  vkrot::io::FileSource source(in);
  auto reader = vkrot::io::openReader(source);
  std::unique_ptr<vkrot::io::FileSink> sink;
  std::unique_ptr<vkrot::io::PointWriter> writer;
  if (!out.empty()) {
    sink = std::make_unique<vkrot::io::FileSink>(out);
    writer = vkrot::io::openWriter(*sink, *reader, options);
  }
  vkrot::io::Chunk chunk;
  double checksum = 0;
  while (reader->read(chunk, gChunk)) {
    if (chunk.hasPositions()) {
      checksum += chunk.positions.back().x;
      if (rotate) {
        for (auto& p : chunk.positions) p = glm::dvec3(-p.y, p.x, p.z);
        for (auto& n : chunk.normals) n = glm::dvec3(-n.y, n.x, n.z);
      }
    }
    if (writer) writer->write(chunk);
  }
  if (writer) writer->finish();
  const Timing t{seconds(start), cpuSeconds() - cpu};
  if (checksum == 0.123) std::printf("(checksum)\n");
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t points = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 10'000'000;
  const std::string dir = argc > 2 ? argv[2] : "/tmp";
  if (argc > 3) gChunk = std::strtoull(argv[3], nullptr, 10);
  const std::string in = dir + "/vkrot_io_" + std::to_string(points) + ".ply";
  const std::string out = dir + "/vkrot_io_out.ply";
  if (!std::filesystem::exists(in)) generate(in, points);
  const double mb = static_cast<double>(std::filesystem::file_size(in)) / 1e6;
  std::printf("input: %s, %zu points, %.1f MB, chunks of %zu points\n", in.c_str(), points, mb,
              gChunk);
  run(in, "", {}, false);  // warm the page cache
  for (int repeat = 0; repeat < 3; ++repeat) {
    const Timing parse = run(in, "", {}, false);
    const Timing same = run(in, out, {}, true);
    const Timing swap = run(in, out, {.plyFormat = vkrot::io::PlyFormat::BinaryBigEndian}, true);
    auto show = [mb](const char* what, const Timing& t) {
      std::printf("%-30s %.3f s wall (%4.0f MB/s), %.3f s CPU (%4.0f MB/s)\n", what, t.wall,
                  mb / t.wall, t.cpu, mb / t.cpu);
    };
    show("read", parse);
    show("read + rotate + write LE", same);
    show("read + rotate + write as BE", swap);
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::printf("peak RSS %.0f MB\n", static_cast<double>(usage.ru_maxrss) / 1024.0);
  std::filesystem::remove(out);
  return 0;
}
