#include "support/gpu_environment.hpp"

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "support/engines.hpp"

namespace vkrot::test {
namespace {

struct State {
  std::unique_ptr<Engine> engine;
  std::string error;
  bool validation = false;
  std::mutex mutex;
  std::vector<ValidationMessage> messages;
  bool usedDevice = false;  // by the running test
};

State& state() {
  static State s;
  return s;
}

const char* severityName(ValidationMessage::Severity s) {
  return s == ValidationMessage::Severity::Error ? "error" : "warning";
}

// Fails each test for its deviceProblems(). Its OnTestEnd runs before the default printer's
// (end events reach listeners in reverse order of registration), so the failure is printed
// with the test and counted in its result.
class ValidationListener : public ::testing::EmptyTestEventListener {
 public:
  void OnTestStart(const ::testing::TestInfo&) override { state().usedDevice = false; }
  void OnTestEnd(const ::testing::TestInfo&) override {
    for (const auto& p : GpuEnvironment::deviceProblems()) ADD_FAILURE() << p;
    state().usedDevice = false;
  }
};

// Validation messages outside any test (while the shared engine is made or destroyed): a
// failure of the whole binary.
void failForMessages(const char* when) {
  for (const auto& m : GpuEnvironment::takeMessages()) {
    ADD_FAILURE() << "validation " << severityName(m.severity) << " " << when << ": " << m.text;
  }
}

bool envFlag(const char* name) {
  const char* v = std::getenv(name);
  return v && *v && std::string(v) != "0";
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

std::vector<std::string> GpuEnvironment::deviceProblems() {
  std::vector<std::string> problems;
  for (const auto& m : takeMessages()) {
    problems.push_back(std::string("validation ") + severityName(m.severity) + ": " + m.text);
  }
  if (state().usedDevice && !validationActive()) {
    problems.push_back(
        "this test used the Vulkan device without the validation layer's callback (layer not "
        "installed: Debian package vulkan-validationlayers); its reports cannot be checked");
  }
  return problems;
}

bool GpuEnvironment::usedDevice() { return state().usedDevice; }

EngineOptions GpuEnvironment::options() {
  state().usedDevice = true;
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
  const bool used = state().usedDevice;
  const auto o = options();
  state().usedDevice = used;
  std::string s = o.forcePlainKernels ? "plain kernels" : "device-tuned kernels";
  s += o.forceStaging ? ", staged" : ", direct";
  s += o.hostImport ? ", host import allowed" : ", no host import";
  return s;
}

void GpuEnvironment::SetUp() {
  auto& s = state();
  // The staged path is always run under synchronization validation. The variable is set here,
  // before the first instance exists, because ctest's ENVIRONMENT property of tests found by
  // gtest_discover_tests carries one variable only (CMake 3.25 splits the list).
  if (envFlag("VKROT_TEST_STAGING")) {
    ::setenv("VK_LAYER_ENABLES", "VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT", 0);
  }
  s.validation = validationLayerAvailable();
  try {
    s.engine = std::make_unique<Engine>(options());
    std::printf("[ device   ] %s; validation layer %s; %s\n", s.engine->describe().c_str(),
                s.validation ? "on" : "NOT INSTALLED", paths().c_str());
  } catch (const std::exception& e) {
    s.error = e.what();
    std::printf("[ device   ] none: %s\n", e.what());
  }
  s.usedDevice = false;
  failForMessages("while the shared engine was made");
}

void GpuEnvironment::TearDown() {
  state().engine.reset();
  failForMessages("while the shared engine was destroyed");
}

Engine* GpuEnvironment::engine() {
  state().usedDevice = true;
  return state().engine.get();
}
const std::string& GpuEnvironment::setupError() { return state().error; }
bool GpuEnvironment::validationActive() { return state().validation && state().engine; }

void GpuTest::SetUp() {
  ASSERT_NE(GpuEnvironment::engine(), nullptr)
      << "no Vulkan device to run on: " << GpuEnvironment::setupError();
}

Engine* engineFor(Backend backend) {
  switch (backend) {
    case Backend::Vulkan: return GpuEnvironment::engine();
    case Backend::CpuFast: return &cpuFastEngine();
    case Backend::Cpu: return &cpuEngine();
    default: return nullptr;
  }
}

std::string backendName(const ::testing::TestParamInfo<Backend>& info) {
  switch (info.param) {
    case Backend::Vulkan: return "Vulkan";
    case Backend::CpuFast: return "CpuFast";
    case Backend::Cpu: return "Cpu";
    default: return "Other";
  }
}

void BackendTest::SetUp() {
  ASSERT_NE(engineFor(GetParam()), nullptr)
      << "no Vulkan device to run on: " << GpuEnvironment::setupError();
}

}  // namespace vkrot::test

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ::testing::AddGlobalTestEnvironment(new vkrot::test::GpuEnvironment);
  ::testing::UnitTest::GetInstance()->listeners().Append(new vkrot::test::ValidationListener);
  return RUN_ALL_TESTS();
}
