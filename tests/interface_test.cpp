// The host-shader contract as the sources state it (no device needed): each kernel's .comp (and
// its CPU-device variant) names, in KERNEL_PARAMS, the very parameter struct that
// VKROT_FOR_EACH_KERNEL ties to its KernelId on the C++ side, so that gpu::setParams<K> fills the
// bytes the shader reads; every .comp in shaders/ is a kernel of the list or its _cpu variant;
// every kernel has a multi-call module of its own.
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "gpu/kernel.hpp"

namespace vkrot::gpu {
namespace {

const std::filesystem::path kShaders = VKROT_SHADERS_DIR;

std::string read(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The struct a shader source names in `#define KERNEL_PARAMS <name>`, or "NoParams". (Plain
// string search: GCC 12's std::regex trips -Wmaybe-uninitialized under the sanitizers.)
std::string paramsNamedIn(const std::string& source) {
  const std::string directive = "#define KERNEL_PARAMS ";
  const auto at = source.find(directive);
  if (at == std::string::npos) return "NoParams";
  const auto begin = at + directive.size();
  const auto end = source.find_first_of(" \t\r\n", begin);
  return source.substr(begin, end - begin);
}

TEST(Interface, EachShaderReadsTheParameterStructOfItsKernelId) {
  for (std::size_t i = 0; i < kKernelCount; ++i) {
    const auto id = static_cast<KernelId>(i);
    const KernelSpec& spec = kernelSpec(id);
    SCOPED_TRACE(spec.name);
    const std::string source = read(kShaders / (std::string(spec.name) + ".comp"));
    ASSERT_FALSE(source.empty()) << "no shaders/" << spec.name << ".comp";
    EXPECT_EQ(paramsNamedIn(source), spec.paramsName);
    EXPECT_EQ(std::string(spec.paramsName) == "NoParams", spec.paramsBytes == 0);
    EXPECT_EQ(source.find("struct " + std::string(spec.paramsName)), std::string::npos)
        << "the .comp defines its own parameter struct instead of interface.h's";
    if (!cpuSpirv(id).empty()) {
      EXPECT_EQ(paramsNamedIn(read(kShaders / (std::string(spec.name) + "_cpu.comp"))), spec.paramsName)
          << "the CPU-device variant reads another struct";
    }
    ASSERT_FALSE(multiSpirv(id).empty());
    EXPECT_FALSE(std::equal(multiSpirv(id).begin(), multiSpirv(id).end(), spirv(id).begin(), spirv(id).end()))
        << "the multi-call module is the single-call one";
  }
}

TEST(Interface, EveryComputeShaderIsAKernelOrItsCpuVariant) {
  // The one other shader: vkrot selftest's harness of the GLSL library functions (src/selftest).
  std::set<std::string> known{"selftest_glsl.comp"};
  for (std::size_t i = 0; i < kKernelCount; ++i) {
    const auto id = static_cast<KernelId>(i);
    known.insert(std::string(kernelSpec(id).name) + ".comp");
    if (!cpuSpirv(id).empty()) known.insert(std::string(kernelSpec(id).name) + "_cpu.comp");
  }
  std::set<std::string> found;
  for (const auto& entry : std::filesystem::directory_iterator(kShaders)) {
    if (entry.path().extension() == ".comp") found.insert(entry.path().filename().string());
  }
  EXPECT_EQ(found, known);
}

}  // namespace
}  // namespace vkrot::gpu
