// vkrot::DeviceBuffer: a chain compose -> per-point rotate -> slerp on buffers that stay on the
// device gives the bits of the same chain on host arrays, binds the buffers themselves (no
// copy), and rejects wrong kinds and sizes.
#include <cstring>
#include <random>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/engine_access.hpp"
#include "support/gpu_environment.hpp"
#include "vkrot/device_buffer.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::test {
namespace {

using Kind = DeviceBuffer::Kind;

struct ChainData {
  std::vector<glm::quat> a, b;
  std::vector<glm::vec4> points;
  std::vector<float> t;
  explicit ChainData(std::size_t n) : a(n), b(n), points(n), t(n) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1, 1);
    for (std::size_t i = 0; i < n; ++i) {
      a[i] = ref::quatFromWxyz(u(rng) + 1.5f, u(rng), u(rng), u(rng));
      b[i] = ref::quatFromWxyz(u(rng), u(rng) + 1.5f, u(rng), u(rng));
      points[i] = glm::vec4(10 * u(rng), 10 * u(rng), 10 * u(rng), u(rng));
      t[i] = 0.5f + 0.5f * u(rng);
    }
  }
};

template <class T>
bool sameBits(const std::vector<T>& x, const std::vector<T>& y) {
  return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(T)) == 0;
}

void chainOnBothAndCompare(Engine& e, std::size_t n, bool vulkan) {
  const ChainData d(n);
  // On host arrays.
  std::vector<glm::quat> c(n), s(n);
  std::vector<glm::vec4> p = d.points;
  e.compose(d.a, d.b, c);
  e.rotate(c, p);
  e.slerp(d.a, c, d.t, s);
  // On device buffers: one upload each, one download each at the end.
  DeviceBuffer a(e, Kind::Quaternions, n), b(e, Kind::Quaternions, n), cb(e, Kind::Quaternions, n);
  DeviceBuffer pts(e, Kind::PointsXyzw, n), t(e, Kind::Floats, n), out(e, Kind::Quaternions, n);
  a.upload(std::span<const glm::quat>(d.a));
  b.upload(std::span<const glm::quat>(d.b));
  pts.upload(std::span<const glm::vec4>(d.points));
  t.upload(std::span<const float>(d.t));
  e.compose(a.quats(), b.quats(), cb.quats());
  if (vulkan) {
    const auto& call = EngineAccess::runtime(e)->lastCall();
    EXPECT_EQ(call.deviceBuffers, 3u) << "compose: a, b and the output bound in place";
    EXPECT_EQ(call.importedArrays, 0u);
  }
  e.rotate(cb.quats(), pts.points());
  if (vulkan) {
    EXPECT_EQ(EngineAccess::runtime(e)->lastCall().deviceBuffers, 2u) << "rotate in place: q, points";
  }
  e.slerp(a.quats(), cb.quats(), t.floats(), out.quats());
  if (vulkan) {
    EXPECT_EQ(EngineAccess::runtime(e)->lastCall().deviceBuffers, 4u);
  }
  std::vector<glm::quat> c2(n), s2(n);
  std::vector<glm::vec4> p2(n);
  cb.download(std::span<glm::quat>(c2));
  pts.download(std::span<glm::vec4>(p2));
  out.download(std::span<glm::quat>(s2));
  EXPECT_TRUE(sameBits(c, c2));
  EXPECT_TRUE(sameBits(p, p2));
  EXPECT_TRUE(sameBits(s, s2));
  // Async on buffers too.
  Future f = e.rotateAsync(ref::quatFromWxyz(0.0f, 0.0f, 0.0f, 1.0f), pts.points());
  f.wait();
  pts.download(std::span<glm::vec4>(p2));
  EXPECT_EQ(p2[0], glm::vec4(-p[0].x, -p[0].y, p[0].z, p[0].w));
}

class DeviceBufferGpu : public GpuTest {};

TEST_F(DeviceBufferGpu, AChainStaysOnTheDeviceAndGivesTheHostArraysBits) {
  Engine e(GpuEnvironment::options());
  chainOnBothAndCompare(e, 1000, true);
  chainOnBothAndCompare(e, 300000, true);  // beyond the import threshold, several chunks' worth
}

TEST(DeviceBufferCpu, TheSameOnTheCpuBackends) {
  for (Backend b : {Backend::Cpu, Backend::CpuFast}) {
    EngineOptions o;
    o.backend = b;
    Engine e(o);
    chainOnBothAndCompare(e, 1000, false);
  }
}

TEST(DeviceBufferCpu, WrongKindsAndSizesAreRejected) {
  EngineOptions o;
  o.backend = Backend::Cpu;
  Engine e(o);
  EXPECT_THROW(DeviceBuffer(e, Kind::Floats, 0), Error);
  DeviceBuffer q(e, Kind::Quaternions, 4);
  std::vector<glm::quat> three(3);
  std::vector<float> four(4);
  try {
    q.upload(std::span<const glm::quat>(three));
    ADD_FAILURE() << "no error";
  } catch (const Error& err) {
    EXPECT_EQ(err.kind(), Error::Kind::InvalidArgument);
    EXPECT_THAT(err.what(), ::testing::HasSubstr("3 elements for a buffer of 4"));
  }
  EXPECT_THROW(q.upload(std::span<const float>(four)), Error);
  EXPECT_THROW((void)q.points(), Error);
  EXPECT_THROW((void)q.floats(), Error);
  EXPECT_EQ(q.quats().size(), 4u);
}

}  // namespace
}  // namespace vkrot::test
