#include "support/gpu_environment.hpp"

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

namespace vkrot::test {
namespace {

struct State {
  std::unique_ptr<Engine> engine;
  std::string error;
  bool validation = false;
  std::mutex mutex;
  std::vector<ValidationMessage> messages;
};

State& state() {
  static State s;
  return s;
}

}  // namespace

void GpuEnvironment::record(const ValidationMessage& message) {
  if (message.severity == ValidationMessage::Severity::Info) return;
  std::lock_guard lock(state().mutex);
  state().messages.push_back(message);
}

std::vector<ValidationMessage> GpuEnvironment::takeMessages() {
  std::lock_guard lock(state().mutex);
  return std::exchange(state().messages, {});
}

namespace {
bool envFlag(const char* name) {
  const char* v = std::getenv(name);
  return v && *v && std::string(v) != "0";
}
}  // namespace

EngineOptions GpuEnvironment::options() {
  EngineOptions options;
  options.backend = Backend::Vulkan;
  options.validation = state().validation;
  options.onValidationMessage = &GpuEnvironment::record;
  options.pipelineCacheDir = "-";  // tests leave no files behind (PipelineCacheTest uses its own)
  options.forcePlainKernels = envFlag("VKROT_TEST_PLAIN_KERNELS");
  options.forceStaging = envFlag("VKROT_TEST_STAGING");
  options.hostImport = !envFlag("VKROT_TEST_NO_IMPORT");
  return options;
}

std::string GpuEnvironment::paths() {
  const auto o = options();
  std::string s = o.forcePlainKernels ? "plain kernels" : "device-tuned kernels";
  s += o.forceStaging ? ", staged" : ", direct";
  s += o.hostImport ? ", host import allowed" : ", no host import";
  return s;
}

void GpuEnvironment::SetUp() {
  auto& s = state();
  s.validation = validationLayerAvailable();
  try {
    s.engine = std::make_unique<Engine>(options());
    std::printf("[ device   ] %s; validation layer %s; %s\n", s.engine->describe().c_str(),
                s.validation ? "on" : "NOT INSTALLED", paths().c_str());
  } catch (const std::exception& e) {
    s.error = e.what();
    std::printf("[ device   ] none: %s\n", e.what());
  }
}

void GpuEnvironment::TearDown() { state().engine.reset(); }

Engine* GpuEnvironment::engine() { return state().engine.get(); }
const std::string& GpuEnvironment::setupError() { return state().error; }
bool GpuEnvironment::validationActive() { return state().validation; }

void GpuTest::SetUp() {
  ASSERT_NE(GpuEnvironment::engine(), nullptr)
      << "no Vulkan device to run on: " << GpuEnvironment::setupError();
  GpuEnvironment::takeMessages();
}

void GpuTest::TearDown() {
  for (const auto& m : GpuEnvironment::takeMessages()) {
    ADD_FAILURE() << "validation "
                  << (m.severity == ValidationMessage::Severity::Error ? "error" : "warning")
                  << ": " << m.text;
  }
}

}  // namespace vkrot::test

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ::testing::AddGlobalTestEnvironment(new vkrot::test::GpuEnvironment);
  return RUN_ALL_TESTS();
}
