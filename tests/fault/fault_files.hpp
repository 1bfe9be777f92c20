// Small input files for the fault tests, written here with their own simple writers (so that a
// bug in vkrot_io cannot hide in both the input and the check), and a listing of a directory.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <random>
#include <string>

namespace vkrot::test {

// A binary little-endian PLY of `n` points: float x y z nx ny nz and uchar red, seeded.
inline std::string binaryPly(std::size_t n, unsigned seed = 7) {
  std::string s = "ply\nformat binary_little_endian 1.0\ncomment fault test\nelement vertex " +
                  std::to_string(n) +
                  "\nproperty float x\nproperty float y\nproperty float z\n"
                  "property float nx\nproperty float ny\nproperty float nz\n"
                  "property uchar red\nend_header\n";
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coord(-50.0f, 50.0f);
  for (std::size_t i = 0; i < n; ++i) {
    float v[6] = {coord(rng), coord(rng), coord(rng), 0, 0, 1};
    const float len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (len > 0) {
      v[3] = v[0] / len;
      v[4] = v[1] / len;
      v[5] = v[2] / len;
    }
    char bytes[sizeof v];
    std::memcpy(bytes, v, sizeof v);
    s.append(bytes, sizeof bytes);
    s.push_back(static_cast<char>(i & 0xff));
  }
  return s;
}

// XYZ text of `n` points with a header line and one extra column.
inline std::string xyzText(std::size_t n, unsigned seed = 11) {
  std::string s = "x y z intensity\n";
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> coord(-100000, 100000);
  for (std::size_t i = 0; i < n; ++i) {
    s += std::to_string(coord(rng) / 1000.0) + " " + std::to_string(coord(rng) / 1000.0) + " " +
         std::to_string(coord(rng) / 1000.0) + " " + std::to_string(i % 97) + "\n";
  }
  return s;
}

// Input lines of `vkrot slerp`: w0 x0 y0 z0 w1 x1 y1 z1 t.
inline std::string slerpText(std::size_t n) {
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = 0.001 * static_cast<double>(i);
    s += "1 0 0 0 " + std::to_string(std::cos(a)) + " " + std::to_string(std::sin(a)) + " 0 0 " +
         std::to_string(static_cast<double>(i % 10) / 10.0) + "\n";
  }
  return s;
}

// Every entry of `dir` (not recursive): name -> size in bytes (directories: -1).
inline std::map<std::string, std::int64_t> listing(const std::filesystem::path& dir) {
  std::map<std::string, std::int64_t> entries;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    entries[e.path().filename().string()] =
        e.is_directory() ? -1 : static_cast<std::int64_t>(e.file_size());
  }
  return entries;
}

inline std::string listingText(const std::map<std::string, std::int64_t>& entries) {
  std::string s;
  for (const auto& [name, size] : entries) s += name + " (" + std::to_string(size) + ") ";
  return s.empty() ? "(empty)" : s;
}

}  // namespace vkrot::test
