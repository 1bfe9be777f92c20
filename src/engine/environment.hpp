// The engine's environment and file policy, kept out of the Vulkan layer: which device a
// selector means when none is given, and where the pipeline cache lives.
#pragma once

#include <string>

namespace vkrot::engine {

// `requested` if non-empty, else the VKROT_DEVICE environment variable (may be empty).
std::string effectiveSelector(const std::string& requested);

// $VKROT_CACHE_DIR, else $XDG_CACHE_HOME/vkrot, else $HOME/.cache/vkrot; empty when none is set.
std::string defaultPipelineCacheDir();

// The directory EngineOptions::pipelineCacheDir stands for: "-" for no file, else the option,
// else defaultPipelineCacheDir() (then "-" if that is empty).
std::string pipelineCacheDir(const std::string& option);

}  // namespace vkrot::engine
