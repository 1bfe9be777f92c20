#include "engine/environment.hpp"

#include <cstdlib>

namespace vkrot::engine {

std::string effectiveSelector(const std::string& requested) {
  if (!requested.empty()) return requested;
  const char* env = std::getenv("VKROT_DEVICE");
  return env ? std::string(env) : std::string();
}

std::string defaultPipelineCacheDir() {
  if (const char* dir = std::getenv("VKROT_CACHE_DIR"); dir && *dir) return dir;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return std::string(xdg) + "/vkrot";
  if (const char* home = std::getenv("HOME"); home && *home) return std::string(home) + "/.cache/vkrot";
  return {};
}

std::string pipelineCacheDir(const std::string& option) {
  if (!option.empty()) return option;
  const std::string dir = defaultPipelineCacheDir();
  return dir.empty() ? "-" : dir;
}

}  // namespace vkrot::engine
