// A fresh temporary directory (removed with everything in it when the object goes), the file
// helpers the file tests use on it, and a fixture with one such directory per test.
#pragma once

#include <stdlib.h>

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "vkrot/error.hpp"

namespace vkrot::test {

// The whole contents of file `p` ("" if it cannot be read).
inline std::string readFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Replaces file `p` with `text`.
inline void writeFile(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

// A new directory <tmp>/<prefix>-XXXXXX (std::runtime_error if it cannot be made), removed
// recursively by the destructor. Move-only.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "vkrot-test") {
    std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "-XXXXXX")).string();
    if (!::mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed for " + pattern);
    dir_ = pattern;
  }
  ~TempDir() {
    if (dir_.empty()) return;
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }
  TempDir(TempDir&& other) noexcept : dir_(std::exchange(other.dir_, {})) {}
  TempDir& operator=(TempDir&& other) noexcept {
    std::swap(dir_, other.dir_);
    return *this;
  }

  const std::filesystem::path& dir() const { return dir_; }
  std::string string() const { return dir_.string(); }
  std::filesystem::path operator/(const std::string& name) const { return dir_ / name; }
  // The number of entries in the directory.
  std::size_t fileCount() const {
    return static_cast<std::size_t>(std::distance(std::filesystem::directory_iterator(dir_),
                                                  std::filesystem::directory_iterator()));
  }

 private:
  std::filesystem::path dir_;
};

// Fixture: a TempDir per test.
class TempDirTest : public ::testing::Test {
 protected:
  std::string path(const char* name) const { return (dir_ / name).string(); }
  static std::string contents(const std::string& p) { return readFile(p); }
  static void write(const std::string& p, const std::string& text) { writeFile(p, text); }
  std::size_t fileCount() const { return dir_.fileCount(); }

  TempDir dir_;
};

// The message of the vkrot::Error(Kind::Io) that `f` throws ("" if none).
inline std::string ioError(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::Io);
    return e.what();
  }
  return {};
}

}  // namespace vkrot::test
