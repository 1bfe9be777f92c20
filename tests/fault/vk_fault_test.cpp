// Vulkan fault injection through VK_LAYER_VKROT_fault (tests/fault/vk_fault_layer.cpp), a
// test-only layer above VK_LAYER_KHRONOS_validation (this binary enables both, in that order,
// through VK_INSTANCE_LAYERS, and finds the generated manifest through VK_ADD_LAYER_PATH). For each
// call kind and result -- vkAllocateMemory (OUT_OF_DEVICE_MEMORY, OUT_OF_HOST_MEMORY), vkMapMemory
// (MEMORY_MAP_FAILED), vkCreateComputePipelines (OUT_OF_HOST_MEMORY), vkQueueSubmit
// (DEVICE_LOST, OUT_OF_HOST_MEMORY), vkWaitForFences (DEVICE_LOST), vkCreateBuffer
// (OUT_OF_DEVICE_MEMORY) -- the k-th call fails, for every k that a small job makes (counted
// first): two Engines, one of them staged (EngineOptions::forceStaging), a few calls, one of
// them large enough to import the caller's memory. The public API only:
//   * the Engine throws vkrot::Error, Kind::Vulkan with that VkResult (Kind::NoDevice or
//     Kind::Vulkan while it is created), with a message; or, where the engine has a way round
//     the failure (host import falls back to mapped buffers), the job's results are the same
//     bits as without the fault;
//   * no hang: a watchdog ends the binary if a job takes more than 60 s;
//   * no validation message, including the objects still alive at vkDestroyDevice (leaks);
//   * the next Engine in the same process works and gives the same bits.
// vk_fault_cli_test.cpp runs the vkrot tool under the layer in the same binary.
#include <dlfcn.h>
#include <vulkan/vulkan.h>

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "fault/child_process.hpp"
#include "fault/vk_fault_cases.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/pose.hpp"

namespace {

namespace fs = std::filesystem;
using namespace vkrot::test;

// The layer's control functions, from the library the loader loads (opened here first, so
// that it stays loaded between instances).
struct Layer {
  void (*configure)(int, long, int) = nullptr;
  long (*count)(int) = nullptr;
  long (*injected)() = nullptr;
  void (*probe)(int) = nullptr;
};
const Layer& layer() {
  static const Layer l = [] {
    Layer r;
    void* handle = ::dlopen(VKROT_VK_FAULT_LAYER_PATH, RTLD_NOW | RTLD_LOCAL);
    if (!handle)
      throw std::runtime_error(std::string("cannot load the fault layer: ") + ::dlerror());
    r.configure =
        reinterpret_cast<void (*)(int, long, int)>(::dlsym(handle, "vkrotFaultConfigure"));
    r.count = reinterpret_cast<long (*)(int)>(::dlsym(handle, "vkrotFaultCount"));
    r.injected = reinterpret_cast<long (*)()>(::dlsym(handle, "vkrotFaultInjected"));
    r.probe = reinterpret_cast<void (*)(int)>(::dlsym(handle, "vkrotFaultProbe"));
    if (!r.configure || !r.count || !r.injected || !r.probe)
      throw std::runtime_error("fault layer symbols missing");
    return r;
  }();
  return l;
}

std::mutex gMessagesMutex;
std::vector<std::string> gMessages;
std::vector<std::string> takeMessages() {
  std::lock_guard lock(gMessagesMutex);
  return std::exchange(gMessages, {});
}

vkrot::EngineOptions engineOptions(bool staged) {
  vkrot::EngineOptions o;
  o.backend = vkrot::Backend::Vulkan;
  o.validation = true;
  o.onValidationMessage = [](const vkrot::ValidationMessage& m) {
    // The loader's notice that this binary's environment enables the two layers.
    if (m.text.starts_with("env var 'VK_INSTANCE_LAYERS' defined")) return;
    std::lock_guard lock(gMessagesMutex);
    gMessages.push_back(m.text);
  };
  o.pipelineCacheDir = cacheDir().string();  // warm after the first Engine: a faster test
  o.forceStaging = staged;
  return o;
}

// Ends the process if a job hangs (a test cannot be stopped from inside otherwise).
class Watchdog {
 public:
  explicit Watchdog(std::string what, std::chrono::seconds limit = std::chrono::seconds(60))
      : thread_([this, what = std::move(what), limit] {
          std::unique_lock lock(mutex_);
          if (!done_cv_.wait_for(lock, limit, [this] { return done_; })) {
            std::cerr << "HANG: " << what << " did not finish within " << limit.count() << " s\n";
            std::abort();
          }
        }) {}
  ~Watchdog() {
    {
      std::lock_guard lock(mutex_);
      done_ = true;
    }
    done_cv_.notify_all();
    thread_.join();
  }

 private:
  std::mutex mutex_;
  std::condition_variable done_cv_;
  bool done_ = false;
  std::thread thread_;
};

// What the job computes.
struct JobResult {
  std::vector<glm::vec3> rotated;
  std::vector<glm::quat> slerped;
  std::vector<glm::vec4> imported;
  std::vector<glm::vec3> staged;
  bool operator==(const JobResult&) const = default;
};

// The job; `step` says how far it got (0, 4: creating an Engine).
JobResult runJob(int& step) {
  JobResult r;
  const glm::quat q = vkrot::ref::quatFromWxyz(0.9f, 0.1f, -0.3f, 0.2f);
  for (int i = 0; i < 1000; ++i) r.rotated.emplace_back(i * 0.5f, -i * 0.25f, 3.0f);
  for (int i = 0; i < 20000; ++i) r.imported.emplace_back(i * 0.001f, 2.0f, -i * 0.002f, 1.0f);
  for (int i = 0; i < 700; ++i) r.staged.emplace_back(1.0f, i * 0.1f, -2.0f);
  std::vector<float> t;
  for (int i = 0; i < 300; ++i) t.push_back(static_cast<float>(i) / 299.0f);
  r.slerped.resize(t.size());
  step = 0;
  vkrot::Engine engine(engineOptions(false));
  step = 1;
  engine.rotate(q, r.rotated);
  step = 2;
  engine.slerp(vkrot::ref::quatFromWxyz(1.0f, 0.0f, 0.0f, 0.0f), q, t, r.slerped);
  step = 3;
  engine.transform(vkrot::Pose(glm::dquat(0.8, 0.0, 0.6, 0.0), glm::dvec3(1.0, 2.0, 3.0)),
                   r.imported);
  step = 4;
  vkrot::Engine staged(engineOptions(true));
  step = 5;
  staged.rotate(q, r.staged);
  step = 6;
  return r;
}

// A second Engine after a failure: created and used, the same bits as `baseline`.
void expectNextEngineWorks(const std::vector<glm::vec3>& baseline) {
  std::vector<glm::vec3> points(baseline.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    points[i] = {static_cast<float>(i) * 0.5f, -static_cast<float>(i) * 0.25f, 3.0f};
  try {
    vkrot::Engine engine(engineOptions(false));
    engine.rotate(vkrot::ref::quatFromWxyz(0.9f, 0.1f, -0.3f, 0.2f), points);
    EXPECT_TRUE(points == baseline) << "the next Engine computes other values";
  } catch (const std::exception& e) {
    ADD_FAILURE() << "the next Engine failed: " << e.what();
  }
}

class VulkanFaults : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(kLayersEnabled);
    ASSERT_TRUE(vkrot::validationLayerAvailable()) << "the Khronos validation layer is needed";
    layer().configure(-1, 0, 0);
    takeMessages();
  }
  void TearDown() override { layer().configure(-1, 0, 0); }
};

// VK_LAYER_KHRONOS_validation is active and between the fault layer and the driver: it sees
// (and reports) an invalid call that the fault layer itself makes.
TEST_F(VulkanFaults, ValidationSitsBelowTheFaultLayer) {
  layer().probe(1);
  int step = 0;
  EXPECT_NO_THROW(runJob(step));
  layer().probe(0);
  const auto messages = takeMessages();
  ASSERT_EQ(messages.size(), 1u) << "validation did not see the fault layer's own invalid call: "
                                 << ::testing::PrintToString(messages);
  EXPECT_NE(messages[0].find("VUID-VkBufferCreateInfo-size-00912"), std::string::npos)
      << messages[0];
}

TEST_F(VulkanFaults, EveryCallOfEachKindFailsCleanly) {
  int step = 0;
  JobResult baseline;
  {
    Watchdog watchdog("the job without faults");
    baseline = runJob(step);
  }
  for (const std::string& m : takeMessages()) ADD_FAILURE() << "validation without faults: " << m;
  if (HasFailure()) return;
  std::map<int, long> counts;
  for (int k = 0; k < 6; ++k) counts[k] = layer().count(k);
  for (int k = 0; k < 6; ++k) {
    std::cout << "[ counts   ] " << kKindNames[k] << ": " << counts[k] << "\n";
    EXPECT_GT(counts[k], 0) << kKindNames[k] << " is never called by the job";
  }

  std::string summary;
  for (const FaultCase& c : kCases) {
    Tally t;
    for (long k = 1; k <= counts[c.kind]; ++k) {
      const std::string what =
          std::string(kKindNames[c.kind]) + " #" + std::to_string(k) + " -> " + c.resultName;
      SCOPED_TRACE(what);
      const int failuresBefore =
          ::testing::UnitTest::GetInstance()->current_test_info()->result()->total_part_count();
      layer().configure(c.kind, k, c.result);
      std::optional<vkrot::Error> error;
      JobResult result;
      {
        Watchdog watchdog(what);
        try {
          result = runJob(step);
        } catch (const vkrot::Error& e) {
          error = e;
        } catch (const std::exception& e) {
          ADD_FAILURE() << "not a vkrot::Error: " << e.what();
        }
      }
      const long injected = layer().injected();
      layer().configure(-1, 0, 0);
      ++t.injected;
      EXPECT_EQ(injected, 1) << "the layer failed no call (the job's calls changed?)";
      if (error) {
        ++t.thrown;
        const bool creating = step == 0 || step == 4;
        if (creating) {
          EXPECT_TRUE(error->kind() == vkrot::Error::Kind::Vulkan ||
                      error->kind() == vkrot::Error::Kind::NoDevice)
              << "kind " << static_cast<int>(error->kind()) << ": " << error->what();
        } else {
          EXPECT_EQ(error->kind(), vkrot::Error::Kind::Vulkan) << error->what();
        }
        if (error->kind() == vkrot::Error::Kind::Vulkan) {
          EXPECT_EQ(error->vkResult(), c.result) << error->what();
        }
        EXPECT_GT(std::string(error->what()).size(), 10u);
      } else {
        ++t.recovered;
        EXPECT_TRUE(result == baseline) << "the job succeeded after the fault with other values";
      }
      for (const std::string& m : takeMessages()) ADD_FAILURE() << "validation: " << m;
      {
        Watchdog watchdog("the next Engine after " + what);
        expectNextEngineWorks(baseline.rotated);
      }
      for (const std::string& m : takeMessages())
        ADD_FAILURE() << "validation (next Engine): " << m;
      const int failuresAfter =
          ::testing::UnitTest::GetInstance()->current_test_info()->result()->total_part_count();
      if (failuresAfter == failuresBefore) ++t.clean;
    }
    const std::string line = std::string(kKindNames[c.kind]) + " " + c.resultName + ": " +
                             std::to_string(t.injected) + " injected, " + std::to_string(t.thrown) +
                             " thrown, " + std::to_string(t.recovered) + " recovered, " +
                             std::to_string(t.clean) + " clean";
    std::cout << "[ faults   ] " << line << "\n";
    RecordProperty(std::string(kKindNames[c.kind]) + "_" + c.resultName, line);
  }
}

}  // namespace
