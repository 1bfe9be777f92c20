// The Vulkan layer's device paths: which kernel variant runs (device-tuned or plain), the
// caller's memory imported in place or copied through mapped buffers, the staged (discrete-GPU)
// path, descriptor reuse, and the on-disk pipeline cache. On one device and one kernel variant
// the path must not change a single bit; between variants the results agree within the bounds
// (tests/kernels_test.cpp checks each variant against the CPU reference, once per path).
// ctest runs this binary with synchronization validation on (tests/CMakeLists.txt).
#include <unistd.h>

#include <cfloat>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/engine_access.hpp"
#include "engine/environment.hpp"
#include "gpu/pipeline_cache.hpp"
#include "gpu/vk_error.hpp"
#include "support/engines.hpp"
#include "support/gpu_environment.hpp"
#include "support/temp_dir.hpp"
#include "support/kernel_inputs.hpp"
#include "support/random_data.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::test {
namespace {

using ::testing::EndsWith;
using ::testing::HasSubstr;


const gpu::CallInfo& lastCall(Engine& e) { return EngineAccess::runtime(e)->lastCall(); }

bool cpuDevice(Engine& e) { return EngineAccess::runtime(e)->deviceClass() == gpu::DeviceClass::Cpu; }

EngineOptions with(std::function<void(EngineOptions&)> change) {
  EngineOptions o = GpuEnvironment::options();
  o.forcePlainKernels = o.forceStaging = false;
  o.hostImport = true;
  change(o);
  return o;
}

// Page-aligned memory for `count` elements of T starting `offset` bytes into the allocation, so
// tests choose what the import path sees: aligned pages, a 16-byte boundary, or neither.
template <class T>
class Placed {
 public:
  Placed(std::size_t count, std::size_t offset)
      : bytes_((count * sizeof(T) + offset + 4095) / 4096 * 4096),
        memory_(static_cast<std::byte*>(std::aligned_alloc(4096, bytes_)), &std::free),
        count_(count),
        offset_(offset) {
    std::memset(memory_.get(), 0, bytes_);
  }
  std::span<T> span() const { return {reinterpret_cast<T*>(memory_.get() + offset_), count_}; }
  void assign(const std::vector<T>& v) { std::memcpy(span().data(), v.data(), count_ * sizeof(T)); }
  std::vector<T> copy() const { return std::vector<T>(span().begin(), span().end()); }

 private:
  std::size_t bytes_;
  std::unique_ptr<std::byte, decltype(&std::free)> memory_;
  std::size_t count_, offset_;
};

template <class T>
void expectSameBits(const std::vector<T>& a, const std::vector<T>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  std::size_t first = a.size();
  for (std::size_t i = 0; i < a.size() && first == a.size(); ++i) {
    if (std::memcmp(&a[i], &b[i], sizeof(T)) != 0) first = i;
  }
  EXPECT_EQ(first, a.size()) << what << ": first differing element " << first << " of " << a.size();
}


// Runs every kernel on `e`, out of place and in place, and returns all results.
struct Results {
  std::vector<std::vector<glm::vec3>> p3;
  std::vector<std::vector<glm::vec4>> p4;
  std::vector<std::vector<glm::quat>> qs;
};

Results runEveryKernel(Engine& e, const Inputs& in) {
  Results r;
  auto out3 = [&](auto&& run) {
    auto o = in.p3;
    run(ConstPointSpan(in.p3), PointSpan(o));
    r.p3.push_back(o);
    auto inPlace = in.p3;
    run(ConstPointSpan(inPlace), PointSpan(inPlace));
    r.p3.push_back(inPlace);
  };
  auto out4 = [&](auto&& run) {
    auto o = in.p4;
    run(ConstPointSpan(in.p4), PointSpan(o));
    r.p4.push_back(o);
    auto inPlace = in.p4;
    run(ConstPointSpan(inPlace), PointSpan(inPlace));
    r.p4.push_back(inPlace);
  };
  out3([&](ConstPointSpan a, PointSpan b) { e.rotate(in.r, a, b); });
  out4([&](ConstPointSpan a, PointSpan b) { e.rotate(in.r, a, b); });
  out3([&](ConstPointSpan a, PointSpan b) { e.rotate(in.qa, a, b); });
  out4([&](ConstPointSpan a, PointSpan b) { e.rotate(in.qa, a, b); });
  out3([&](ConstPointSpan a, PointSpan b) { e.rotateAxisAngle({1, 2, 3}, 0.7, a, b); });
  out4([&](ConstPointSpan a, PointSpan b) { e.rotateAxisAngle({1, 2, 3}, 0.7, a, b); });
  out3([&](ConstPointSpan a, PointSpan b) { e.rotateAxisAngle(in.aa, a, b); });
  out4([&](ConstPointSpan a, PointSpan b) { e.rotateAxisAngle(in.aa, a, b); });
  std::vector<glm::quat> o(in.qa.size());
  e.slerp(in.qa, in.qb, in.t, o);
  r.qs.push_back(o);
  auto inPlace = in.qa;
  e.slerp(inPlace, in.qb, in.t, inPlace);
  r.qs.push_back(inPlace);
  e.slerp(in.qa[0], in.qb[0], in.t, o);
  r.qs.push_back(o);
  e.compose(in.qa, in.qb, o);
  r.qs.push_back(o);
  inPlace = in.qb;
  e.compose(in.qa, inPlace, inPlace);
  r.qs.push_back(inPlace);
  e.compose(in.qa, in.qb[0], o);
  r.qs.push_back(o);
  return r;
}

void expectSameResults(const Results& a, const Results& b, const std::string& what) {
  for (std::size_t k = 0; k < a.p3.size(); ++k) expectSameBits(a.p3[k], b.p3[k], what + ", packed call " + std::to_string(k));
  for (std::size_t k = 0; k < a.p4.size(); ++k) expectSameBits(a.p4[k], b.p4[k], what + ", xyzw call " + std::to_string(k));
  for (std::size_t k = 0; k < a.qs.size(); ++k) expectSameBits(a.qs[k], b.qs[k], what + ", quaternion call " + std::to_string(k));
}

// ------------------------------------------------------------------ kernel variants

class VariantTest : public GpuTest {};

TEST_F(VariantTest, CpuDevicesGetTheTunedRotateKernelsAndTheKnobTurnsThemOff) {
  if (!cpuDevice(gpu()) && !GpuEnvironment::options().forcePlainKernels) {
    GTEST_SKIP() << "not a CPU device: every kernel runs its plain form";
  }
  Engine tuned(with([](EngineOptions&) {})), plain(with([](EngineOptions& o) { o.forcePlainKernels = true; }));
  if (!cpuDevice(tuned)) GTEST_SKIP() << "this device is no CPU device (or lacks shaderInt64)";
  Inputs in(4099, 11);
  struct Case {
    const char* plainName;
    std::function<void(Engine&, std::size_t)> run;
  };
  const std::vector<Case> cases{
      {"rotate_quat", [&](Engine& e, std::size_t n) { e.rotate(in.r, std::span(in.p3).first(n)); }},
      {"rotate_quat_each", [&](Engine& e, std::size_t n) { e.rotate(std::span<const glm::quat>(in.qa).first(n), std::span(in.p4).first(n)); }},
      {"rotate_axis_angle", [&](Engine& e, std::size_t n) { e.rotateAxisAngle({0, 0, 1}, 0.5, std::span(in.p4).first(n)); }},
      {"rotate_axis_angle_each", [&](Engine& e, std::size_t n) { e.rotateAxisAngle(std::span<const glm::vec4>(in.aa).first(n), std::span(in.p3).first(n)); }},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.plainName);
    c.run(tuned, 4096);  // whole blocks: one dispatch of the tuned kernel
    EXPECT_EQ(std::string(lastCall(tuned).variant), std::string(c.plainName) + "_cpu");
    EXPECT_EQ(lastCall(tuned).dispatches, 1u);
    c.run(tuned, 4099);  // the last 3 points by the plain kernel, in a second dispatch
    EXPECT_EQ(std::string(lastCall(tuned).variant), std::string(c.plainName) + "_cpu");
    EXPECT_EQ(lastCall(tuned).dispatches, 2u);
    c.run(tuned, 2048);  // the smallest call that is not batched, on the same path
    EXPECT_EQ(std::string(lastCall(tuned).variant), std::string(c.plainName) + "_cpu");
    c.run(tuned, 1027);  // small and ragged: the plain kernel alone is quicker
    EXPECT_STREQ(lastCall(tuned).variant, c.plainName);
    EXPECT_EQ(lastCall(tuned).dispatches, 1u);
    c.run(tuned, 100);  // a small call: batched, in the multi-call form of the plain kernel
    EXPECT_EQ(std::string(lastCall(tuned).variant), std::string(c.plainName) + "_multi");
    EXPECT_EQ(lastCall(tuned).dispatches, 1u);
    c.run(plain, 4096);
    EXPECT_STREQ(lastCall(plain).variant, c.plainName);
    c.run(plain, 1027);  // GPU-class kernels batch calls under 2048 elements
    EXPECT_EQ(std::string(lastCall(plain).variant), std::string(c.plainName) + "_multi");
  }
  // Kernels without a tuned variant run their plain form.
  std::vector<glm::quat> out(in.qa.size());
  tuned.compose(in.qa, in.qb, out);
  EXPECT_STREQ(lastCall(tuned).variant, "compose_each");
}

TEST_F(VariantTest, TunedAndPlainAgreeWithinTheBoundAtBlockEdges) {
  // Sizes around the block (8 packed, 4 xyzw points per invocation) and around the plain-only
  // threshold; kernels_test checks each variant against the CPU reference on 2^20 points.
  Engine tuned(with([](EngineOptions&) {})), plain(with([](EngineOptions& o) { o.forcePlainKernels = true; }));
  Inputs in(70001, 12);
  for (std::size_t n : {2047u, 2048u, 2049u, 2055u, 2056u, 2057u, 4103u, 70001u}) {
    SCOPED_TRACE("N = " + std::to_string(n));
    auto compare = [&](auto p, auto&& run) {
      auto a = p, b = p;
      a.resize(n);
      b.resize(n);
      run(tuned, a);
      run(plain, b);
      double worst = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const glm::dvec3 x(p[i].x, p[i].y, p[i].z), u(a[i].x, a[i].y, a[i].z), v(b[i].x, b[i].y, b[i].z);
        worst = std::max(worst, glm::length(u - v) / (glm::length(x) * FLT_EPSILON));
        if constexpr (sizeof(p[0]) == 16) {
          EXPECT_EQ(0, std::memcmp(&a[i].w, &b[i].w, 4)) << "w of point " << i;
        }
      }
      EXPECT_LE(worst, 16.0) << "tuned vs plain, in eps |p| (each is within 8 of the exact value)";
    };
    compare(in.p3, [&](Engine& e, auto& p) { e.rotate(in.r, p); });
    compare(in.p4, [&](Engine& e, auto& p) { e.rotate(in.r, p); });
    compare(in.p3, [&](Engine& e, auto& p) { e.rotate(std::span<const glm::quat>(in.qa).first(n), p); });
    compare(in.p4, [&](Engine& e, auto& p) { e.rotate(std::span<const glm::quat>(in.qa).first(n), p); });
    compare(in.p3, [&](Engine& e, auto& p) { e.rotateAxisAngle({3, -1, 2}, 2.5, p); });
    compare(in.p4, [&](Engine& e, auto& p) { e.rotateAxisAngle({3, -1, 2}, 2.5, p); });
    compare(in.p3, [&](Engine& e, auto& p) { e.rotateAxisAngle(std::span<const glm::vec4>(in.aa).first(n), p); });
    compare(in.p4, [&](Engine& e, auto& p) { e.rotateAxisAngle(std::span<const glm::vec4>(in.aa).first(n), p); });
  }
}

// ------------------------------------------------------------------ the caller's memory in place

class ImportTest : public GpuTest {};

TEST_F(ImportTest, AlignedSixteenByteAndUnalignedArraysGiveTheMappedPathsBits) {
  Engine direct(with([](EngineOptions&) {})), mapped(with([](EngineOptions& o) { o.hostImport = false; }));
  const bool canImport = EngineAccess::runtime(direct)->context().hostImportAlignment() > 0;
  const std::size_t n = 100003;  // 1.6 MB of xyzw: large enough to be imported
  RandomData rnd(21);
  std::vector<glm::vec4> points(n), quats(n);
  std::vector<glm::quat> qs(n);
  for (std::size_t i = 0; i < n; ++i) {
    points[i] = glm::vec4(rnd.point(), float(i));
    qs[i] = rnd.quat(0.5, 2);
  }
  std::vector<glm::vec4> want(n);
  mapped.rotate(qs, ConstPointSpan(points), PointSpan(want));
  EXPECT_EQ(lastCall(mapped).importedArrays, 0u);
  // page-aligned, 16 bytes past a page (as malloc returns large blocks), 4 bytes past (no import)
  for (std::size_t offset : {0u, 16u, 4u}) {
    SCOPED_TRACE("offset " + std::to_string(offset));
    Placed<glm::vec4> in(n, offset), out(n, offset + 32);
    Placed<glm::quat> rot(n, offset);
    in.assign(points);
    rot.span().size();
    std::memcpy(rot.span().data(), qs.data(), n * sizeof(glm::quat));
    direct.rotate(std::span<const glm::quat>(rot.span()), ConstPointSpan(std::span<const glm::vec4>(in.span())),
                  PointSpan(out.span()));
    expectSameBits(out.copy(), want, "out of place");
    EXPECT_EQ(lastCall(direct).importedArrays, canImport && offset % 16 == 0 ? 3u : 0u);
    direct.rotate(std::span<const glm::quat>(rot.span()), PointSpan(in.span()));
    expectSameBits(in.copy(), want, "in place");
    EXPECT_EQ(lastCall(direct).importedArrays, canImport && offset % 16 == 0 ? 2u : 0u);
  }
  // Packed xyz, whose 12-byte points straddle pages.
  std::vector<glm::vec3> p3(n), want3(n);
  for (auto& p : p3) p = rnd.point();
  mapped.rotateAxisAngle({1, 1, 0}, -1.25, ConstPointSpan(p3), PointSpan(want3));
  Placed<glm::vec3> in3(n, 0);
  in3.assign(p3);
  direct.rotateAxisAngle({1, 1, 0}, -1.25, PointSpan(in3.span()));
  expectSameBits(in3.copy(), want3, "packed, in place");
  EXPECT_EQ(lastCall(direct).importedArrays, canImport ? 1u : 0u);
}

TEST_F(ImportTest, SmallArraysAreCopiedNotImported) {
  Engine e(with([](EngineOptions&) {}));
  std::vector<glm::vec4> p(1000, glm::vec4(1, 2, 3, 4));
  e.rotate(q(0, 0, 0, 1), p);
  EXPECT_EQ(lastCall(e).importedArrays, 0u);
  EXPECT_FLOAT_EQ(p[0].x, -1.0f);
}

TEST_F(ImportTest, OutOfMemoryWhileImportingIsReported) {
  Engine e(with([](EngineOptions&) {}));
  if (EngineAccess::runtime(e)->context().hostImportAlignment() == 0) GTEST_SKIP() << "no host import";
  Placed<glm::vec4> p(100000, 0);
  for (auto& x : p.span()) x = glm::vec4(1, 0, 0, 7);
  gpu::testing::injectFault(gpu::FaultPoint::AllocateMemory, vk::Result::eErrorOutOfDeviceMemory);
  try {
    e.rotate(q(0, 0, 0, 1), p.span());
    ADD_FAILURE() << "no error";
  } catch (const Error& err) {
    EXPECT_THAT(err.what(), HasSubstr("VK_ERROR_OUT_OF_DEVICE_MEMORY"));
  }
  gpu::testing::clearFaults();
  EXPECT_FLOAT_EQ(p.span()[0].x, 1.0f) << "output touched";
  e.rotate(q(0, 0, 0, 1), p.span());
  EXPECT_FLOAT_EQ(p.span()[0].x, -1.0f);
  EXPECT_EQ(lastCall(e).importedArrays, 1u);
}

// ------------------------------------------------------------------ the staged path

class StagingTest : public GpuTest {};

TEST_F(StagingTest, EveryKernelGivesTheDirectPathsBitsInChunksInAndOutOfPlace) {
  // 64 KiB per binding and chunk: 4096 xyzw points, so 30001 points make 8 chunks, more than
  // the ring of device buffers is deep (3); sizes that end in partial blocks and chunks.
  Engine direct(with([](EngineOptions&) {}));
  for (bool import : {true, false}) {
    SCOPED_TRACE(import ? "imported sources" : "mapped sources");
    Engine staged(with([&](EngineOptions& o) {
      o.forceStaging = true;
      o.hostImport = import;
      o.maxStorageBufferRange = 64 << 10;
    }));
    for (std::size_t n : {5u, 4099u, 30001u}) {
      SCOPED_TRACE("N = " + std::to_string(n));
      const Inputs in(n, 30 + n);
      const Results a = runEveryKernel(direct, in);
      const Results b = runEveryKernel(staged, in);
      expectSameResults(a, b, "staged vs direct");
      EXPECT_TRUE(lastCall(staged).staged);
      if (n == 30001) {
        EXPECT_GE(lastCall(staged).chunks, 4u);
      }
    }
  }
}

TEST_F(StagingTest, LargeCallsAreStagedInSeveralChunks) {
  Engine staged(with([](EngineOptions& o) { o.forceStaging = true; }));
  Engine direct(with([](EngineOptions&) {}));
  const std::size_t n = (std::size_t(5) << 20) + 3;  // 80 MB of xyzw: several 32 MiB chunks
  RandomData rnd(31);
  std::vector<glm::vec4> p(n);
  for (auto& x : p) x = glm::vec4(rnd.point(), 1.0f);
  auto a = p, b = p;
  const glm::quat r = rnd.unitQuat();
  direct.rotate(r, a);
  staged.rotate(r, b);
  expectSameBits(a, b, "staged vs direct, 5 M points");
  EXPECT_TRUE(lastCall(staged).staged);
  EXPECT_GE(lastCall(staged).chunks, 3u);
}

// ------------------------------------------------------------------ descriptor reuse

class DescriptorTest : public GpuTest {};

TEST_F(DescriptorTest, RepeatedCallsWriteNoDescriptorSets) {
  // Calls through the mapped buffers (no import): each kernel, buffer and range set is kept.
  Engine e(with([](EngineOptions& o) { o.hostImport = false; }));
  std::vector<glm::vec4> a(4096, glm::vec4(1, 2, 3, 4)), b(5000, glm::vec4(1, 2, 3, 4));
  e.rotate(q(1, 0, 0, 0), b);  // the larger first: the buffers are not regrown below
  e.rotate(q(1, 0, 0, 0), a);
  EXPECT_EQ(lastCall(e).descriptorWrites, 1u) << "new ranges";
  e.rotate(q(0, 1, 0, 0), a);
  EXPECT_EQ(lastCall(e).descriptorWrites, 0u) << "same kernel, buffers and ranges: the set is reused";
  e.rotate(q(1, 0, 0, 0), b);
  EXPECT_EQ(lastCall(e).descriptorWrites, 0u) << "both sets are kept";
  e.rotate(q(1, 0, 0, 0), a);
  EXPECT_EQ(lastCall(e).descriptorWrites, 0u);
  EXPECT_FLOAT_EQ(a[0].x, 1.0f);
  EXPECT_FLOAT_EQ(a[0].y, -2.0f);
}

TEST_F(DescriptorTest, SmallCallsOfAnySizeShareOneSet) {
  // Small calls are packed into the same buffers and bound over the same ranges whatever their
  // size: one set per kernel and layout, written once.
  Engine e(with([](EngineOptions&) {}));
  std::vector<glm::vec4> a(64, glm::vec4(1, 2, 3, 4)), b(100, glm::vec4(1, 2, 3, 4));
  e.rotate(q(1, 0, 0, 0), b);
  EXPECT_STREQ(lastCall(e).variant, "rotate_quat_multi");
  EXPECT_EQ(lastCall(e).descriptorWrites, 1u) << "the first small call";
  e.rotate(q(0, 1, 0, 0), a);
  EXPECT_EQ(lastCall(e).descriptorWrites, 0u) << "another size, the same set";
  e.rotate(q(1, 0, 0, 0), b);
  EXPECT_EQ(lastCall(e).descriptorWrites, 0u);
  EXPECT_EQ(a[0], glm::vec4(1, -2, -3, 4));  // pi about x
  EXPECT_EQ(b[0], glm::vec4(1, 2, 3, 4));    // the identity, twice
}

// ------------------------------------------------------------------ the pipeline cache on disk

class PipelineCacheTest : public GpuTest {
 protected:

  EngineOptions cached() {
    return with([&](EngineOptions& o) { o.pipelineCacheDir = dir_ + "/nested"; });
  }
  static std::string cachePath(Engine& e) { return EngineAccess::runtime(e)->pipelineCache().path(); }
  static bool loaded(Engine& e) { return EngineAccess::runtime(e)->pipelineCache().loaded(); }
  static std::vector<std::byte> read(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::vector<char> c((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::vector<std::byte> b(c.size());
    if (!c.empty()) std::memcpy(b.data(), c.data(), c.size());
    return b;
  }
  TempDir cacheDir_{"vkrot-cache-test"};
  std::string dir_ = cacheDir_.string();
};

TEST_F(PipelineCacheTest, SecondEngineFindsTheFileTheFirstWrote) {
  std::string path;
  {
    Engine first(cached());
    path = cachePath(first);
    EXPECT_FALSE(loaded(first));
    EXPECT_THAT(path, HasSubstr(dir_ + "/nested/pipelines-"));
    std::vector<glm::vec3> p(10, glm::vec3(1, 0, 0));
    first.rotate(q(0, 0, 0, 1), p);  // creates a pipeline, so the cache is written
    ASSERT_TRUE(std::filesystem::exists(path));
  }
  const auto& device = EngineAccess::runtime(gpu())->context().properties();
  EXPECT_TRUE(gpu::pipelineCacheHeaderMatches(read(path), device));
  Engine second(cached());
  EXPECT_TRUE(loaded(second));
  // No temporary file is left behind.
  for (const auto& entry : std::filesystem::directory_iterator(dir_ + "/nested")) {
    EXPECT_THAT(entry.path().string(), EndsWith(".bin"));
  }
}

TEST_F(PipelineCacheTest, CorruptTruncatedAndForeignFilesAreIgnored) {
  std::string path;
  {
    Engine first(cached());
    path = cachePath(first);
    std::vector<glm::vec3> p(10, glm::vec3(1, 0, 0));
    first.rotate(q(0, 0, 0, 1), p);
  }
  const auto good = read(path);
  ASSERT_GE(good.size(), 32u);
  auto foreign = good;
  foreign[16] = std::byte(std::to_integer<int>(foreign[16]) ^ 0xff);  // another pipelineCacheUUID
  const std::vector<std::vector<std::byte>> bad{
      std::vector<std::byte>(100, std::byte(0x5a)),  // garbage
      std::vector<std::byte>(good.begin(), good.begin() + 20),  // truncated header
      foreign,
      {},  // empty
  };
  for (std::size_t k = 0; k < bad.size(); ++k) {
    SCOPED_TRACE("bad file " + std::to_string(k));
    {
      std::ofstream out(path, std::ios::binary | std::ios::trunc);
      out.write(reinterpret_cast<const char*>(bad[k].data()), static_cast<std::streamsize>(bad[k].size()));
    }
    Engine e(cached());  // no error, no validation message (GpuTest checks)
    EXPECT_FALSE(loaded(e));
    std::vector<glm::vec3> p(10, glm::vec3(1, 0, 0));
    e.rotate(q(0, 0, 0, 1), p);
    EXPECT_FLOAT_EQ(p[0].x, -1.0f);
  }
  // The last engine wrote a good file again.
  Engine after(cached());
  EXPECT_TRUE(loaded(after));
}

TEST_F(PipelineCacheTest, DirectoryChoiceAndOff) {
  {
    Engine off(with([](EngineOptions& o) { o.pipelineCacheDir = "-"; }));
    EXPECT_EQ(cachePath(off), "");
  }
  auto env = [](const char* name, const char* value) {
    value ? setenv(name, value, 1) : unsetenv(name);
  };
  const char* names[] = {"VKROT_CACHE_DIR", "XDG_CACHE_HOME", "HOME"};
  std::vector<std::optional<std::string>> saved;
  for (const char* n : names) saved.push_back(std::getenv(n) ? std::optional<std::string>(std::getenv(n)) : std::nullopt);
  env("VKROT_CACHE_DIR", "/a");
  env("XDG_CACHE_HOME", "/b");
  env("HOME", "/c");
  EXPECT_EQ(engine::defaultPipelineCacheDir(), "/a");
  env("VKROT_CACHE_DIR", nullptr);
  EXPECT_EQ(engine::defaultPipelineCacheDir(), "/b/vkrot");
  env("XDG_CACHE_HOME", nullptr);
  EXPECT_EQ(engine::defaultPipelineCacheDir(), "/c/.cache/vkrot");
  env("VKROT_CACHE_DIR", dir_.c_str());
  {
    Engine e(with([](EngineOptions& o) { o.pipelineCacheDir.clear(); }));
    EXPECT_THAT(cachePath(e), HasSubstr(dir_ + "/pipelines-"));
  }
  for (std::size_t k = 0; k < 3; ++k) env(names[k], saved[k] ? saved[k]->c_str() : nullptr);
}

}  // namespace
}  // namespace vkrot::test
