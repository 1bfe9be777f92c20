// vkrot_service_transport's shared-memory regions: memfds and /dev/shm files mapped in place,
// bounds checked without overflow, only the server's uid, the count and byte limits, and views
// that keep their mapping after the region is unregistered.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "service/regions.hpp"
#include "transport_test_support.hpp"

namespace {

using vkrot::service::PeerIdentity;
using vkrot::service::RegionError;
using vkrot::service::RegionRegistry;
using vkrot::service::test::errorOf;
using vkrot::service::test::reasonOf;

PeerIdentity self() { return PeerIdentity{getpid(), getuid(), getgid()}; }

// A memfd of `size` bytes holding byte i = i % 251, mapped here too.
struct TestMemfd {
  int fd;
  std::size_t size;
  std::byte* data;
  explicit TestMemfd(std::size_t bytes, const char* name = "vkrot-transport-test") : size(bytes) {
    fd = memfd_create(name, MFD_CLOEXEC);
    if (fd < 0 || ftruncate(fd, static_cast<off_t>(size)) != 0) throw std::runtime_error("memfd");
    void* p = mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    if (p == MAP_FAILED) throw std::runtime_error("mmap");
    data = static_cast<std::byte*>(p);
    for (std::size_t i = 0; i < size; ++i) data[i] = static_cast<std::byte>(i % 251);
  }
  ~TestMemfd() {
    munmap(data, size);
    close(fd);
  }
};

// How many mappings of memfds named `name` this process has.
int mappingsOf(const std::string& name) {
  FILE* maps = std::fopen("/proc/self/maps", "r");
  char line[4096];
  int n = 0;
  while (std::fgets(line, sizeof(line), maps)) {
    if (std::strstr(line, ("/memfd:" + name).c_str())) ++n;
  }
  std::fclose(maps);
  return n;
}

TEST(Regions, MemfdViewReadsAndWritesTheClientsMemory) {
  TestMemfd memfd(8192);
  RegionRegistry registry(4, 1 << 20);
  const std::uint64_t id = registry.registerMemfd(memfd.fd, 8192, self());
  EXPECT_NE(id, 0u);
  EXPECT_EQ(registry.count(), 1u);
  EXPECT_EQ(registry.bytes(), 8192u);
  RegionRegistry::View view = registry.view(id, 4096 + 7, 100, self());
  ASSERT_EQ(view.size, 100u);
  for (std::size_t i = 0; i < 100; ++i) {
    ASSERT_EQ(view.data[i], static_cast<std::byte>((4096 + 7 + i) % 251)) << i;
  }
  view.data[0] = std::byte{0xAB};  // written in place: the client sees it
  EXPECT_EQ(memfd.data[4096 + 7], std::byte{0xAB});
  memfd.data[4096 + 8] = std::byte{0xCD};
  EXPECT_EQ(view.data[1], std::byte{0xCD});
  // The whole region, and an empty view at its very end.
  EXPECT_EQ(registry.view(id, 0, 8192, self()).size, 8192u);
  EXPECT_EQ(registry.view(id, 8192, 0, self()).size, 0u);
  // A smaller region of the same file.
  const std::uint64_t part = registry.registerMemfd(memfd.fd, 100, self());
  EXPECT_NE(part, id);
  EXPECT_EQ(reasonOf([&] { registry.view(part, 50, 51, self()); }),
            RegionError::Reason::OutOfRange);
}

TEST(Regions, BoundsAreCheckedWithoutOverflow) {
  TestMemfd memfd(4096);
  RegionRegistry registry(4, 1 << 20);
  const std::uint64_t id = registry.registerMemfd(memfd.fd, 4096, self());
  constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
  using R = RegionError::Reason;
  EXPECT_EQ(reasonOf([&] { registry.view(id, 4096, 1, self()); }), R::OutOfRange);
  EXPECT_EQ(reasonOf([&] { registry.view(id, 0, 4097, self()); }), R::OutOfRange);
  EXPECT_EQ(reasonOf([&] { registry.view(id, 4097, 0, self()); }), R::OutOfRange);
  EXPECT_EQ(reasonOf([&] { registry.view(id, kMax, 2, self()); }), R::OutOfRange);
  EXPECT_EQ(reasonOf([&] { registry.view(id, 16, kMax - 8, self()); }), R::OutOfRange);
  EXPECT_EQ(reasonOf([&] { registry.view(id, kMax, kMax, self()); }), R::OutOfRange);
  const std::string message = errorOf([&] { registry.view(id, 4000, 200, self()); });
  EXPECT_NE(message.find("bytes [4000, 4000 + 200) pass the end of region"), std::string::npos)
      << message;
  EXPECT_NE(message.find("(4096 bytes)"), std::string::npos) << message;
  EXPECT_EQ(reasonOf([&] { registry.view(id + 1000, 0, 1, self()); }), R::NotFound);
  EXPECT_EQ(reasonOf([&] { registry.view(0, 0, 1, self()); }), R::NotFound);

  // Truncated by the client after registration: an error, not a SIGBUS.
  ASSERT_EQ(ftruncate(memfd.fd, 1000), 0);
  EXPECT_EQ(reasonOf([&] { registry.view(id, 0, 2000, self()); }), R::OutOfRange);
  EXPECT_EQ(registry.view(id, 0, 1000, self()).size, 1000u);
}

TEST(Regions, OnlyTheServersUid) {
  TestMemfd memfd(4096);
  RegionRegistry registry(4, 1 << 20);
  PeerIdentity other = self();
  other.uid = getuid() + 1;  // as SO_PEERCRED would report another user
  using R = RegionError::Reason;
  EXPECT_EQ(reasonOf([&] { registry.registerMemfd(memfd.fd, 4096, other); }),
            R::PermissionDenied);
  const std::string message = errorOf([&] { registry.registerMemfd(memfd.fd, 4096, other); });
  EXPECT_NE(message.find("uid " + std::to_string(other.uid)), std::string::npos) << message;
  EXPECT_EQ(registry.count(), 0u);
  const std::uint64_t id = registry.registerMemfd(memfd.fd, 4096, self());
  EXPECT_EQ(reasonOf([&] { registry.view(id, 0, 16, other); }), R::PermissionDenied);
  EXPECT_EQ(reasonOf([&] { registry.unregister(id, other); }), R::PermissionDenied);
  EXPECT_EQ(registry.count(), 1u);
}

TEST(Regions, BadSizesAndDescriptors) {
  TestMemfd memfd(4096);
  RegionRegistry registry(4, 1 << 20);
  using R = RegionError::Reason;
  EXPECT_EQ(reasonOf([&] { registry.registerMemfd(memfd.fd, 0, self()); }), R::Invalid);
  const std::string big = errorOf([&] { registry.registerMemfd(memfd.fd, 4097, self()); });
  EXPECT_NE(big.find("size 4097 is more than the file's 4096 bytes"), std::string::npos) << big;
  EXPECT_EQ(reasonOf([&] { registry.registerMemfd(-1, 16, self()); }), R::Invalid);
  EXPECT_EQ(reasonOf([&] { registry.registerMemfd(987654, 16, self()); }), R::Invalid);
  int pipeFds[2];
  ASSERT_EQ(pipe(pipeFds), 0);
  const std::string notFile = errorOf([&] { registry.registerMemfd(pipeFds[0], 16, self()); });
  EXPECT_NE(notFile.find("memfd " + std::to_string(pipeFds[0]) + " of pid"), std::string::npos)
      << notFile;
  close(pipeFds[0]);
  close(pipeFds[1]);
  EXPECT_EQ(registry.count(), 0u);
  EXPECT_EQ(registry.bytes(), 0u);
}

TEST(Regions, CountAndByteLimits) {
  TestMemfd memfd(4096);
  using R = RegionError::Reason;
  {
    RegionRegistry registry(2, 1 << 20);
    const std::uint64_t a = registry.registerMemfd(memfd.fd, 4096, self());
    registry.registerMemfd(memfd.fd, 4096, self());
    EXPECT_EQ(reasonOf([&] { registry.registerMemfd(memfd.fd, 16, self()); }), R::Exhausted);
    EXPECT_NE(errorOf([&] { registry.registerMemfd(memfd.fd, 16, self()); }).find("--max-regions"),
              std::string::npos);
    registry.unregister(a, self());
    EXPECT_NE(registry.registerMemfd(memfd.fd, 16, self()), 0u);
    EXPECT_EQ(registry.count(), 2u);
  }
  {
    RegionRegistry registry(100, 6000);
    const std::uint64_t a = registry.registerMemfd(memfd.fd, 4096, self());
    EXPECT_EQ(reasonOf([&] { registry.registerMemfd(memfd.fd, 4096, self()); }), R::Exhausted);
    registry.registerMemfd(memfd.fd, 6000 - 4096, self());  // exactly up to the limit
    EXPECT_EQ(registry.bytes(), 6000u);
    EXPECT_EQ(reasonOf([&] { registry.registerMemfd(memfd.fd, 1, self()); }), R::Exhausted);
    registry.unregister(a, self());
    EXPECT_EQ(registry.bytes(), 6000u - 4096u);
    registry.registerMemfd(memfd.fd, 4096, self());
  }
}

TEST(Regions, UnregisterWhileAViewLives) {
  const std::string name = "vkrot-transport-keepalive";
  TestMemfd memfd(4096, name.c_str());
  const int mappedByTest = mappingsOf(name);
  RegionRegistry registry(4, 1 << 20);
  const std::uint64_t id = registry.registerMemfd(memfd.fd, 4096, self());
  EXPECT_EQ(mappingsOf(name), mappedByTest + 1);
  RegionRegistry::View view = registry.view(id, 100, 10, self());
  registry.unregister(id, self());
  EXPECT_EQ(registry.count(), 0u);
  EXPECT_EQ(reasonOf([&] { registry.view(id, 100, 10, self()); }), RegionError::Reason::NotFound);
  EXPECT_EQ(reasonOf([&] { registry.unregister(id, self()); }), RegionError::Reason::NotFound);
  // Still mapped: the request that took the view finishes on it.
  EXPECT_EQ(mappingsOf(name), mappedByTest + 1);
  EXPECT_EQ(view.data[0], static_cast<std::byte>(100 % 251));
  view.data[9] = std::byte{0x5A};
  EXPECT_EQ(memfd.data[109], std::byte{0x5A});
  view = {};
  EXPECT_EQ(mappingsOf(name), mappedByTest) << "the mapping goes with the last view";
}

TEST(Regions, ShmPaths) {
  const std::string name = "vkrot-transport-test-" + std::to_string(getpid());
  const std::string full = "/dev/shm/" + name;
  const int fd = open(full.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  ASSERT_GE(fd, 0) << std::strerror(errno);
  ASSERT_EQ(ftruncate(fd, 4096), 0);
  ASSERT_EQ(pwrite(fd, "hello", 5, 64), 5);
  RegionRegistry registry(8, 1 << 20);
  for (const std::string& path : {full, name, "/" + name}) {
    const std::uint64_t id = registry.registerShmPath(path, 4096, self());
    const RegionRegistry::View view = registry.view(id, 64, 5, self());
    EXPECT_EQ(std::string(reinterpret_cast<const char*>(view.data), 5), "hello") << path;
  }
  using R = RegionError::Reason;
  EXPECT_EQ(reasonOf([&] { registry.registerShmPath("/dev/shm/../etc/passwd", 1, self()); }),
            R::Invalid);
  EXPECT_EQ(reasonOf([&] { registry.registerShmPath("../" + name, 1, self()); }), R::Invalid);
  EXPECT_EQ(reasonOf([&] { registry.registerShmPath("/tmp/" + name, 1, self()); }), R::Invalid);
  EXPECT_EQ(reasonOf([&] { registry.registerShmPath("", 1, self()); }), R::Invalid);
  EXPECT_EQ(reasonOf([&] { registry.registerShmPath("/dev/shm/", 1, self()); }), R::Invalid);
  EXPECT_EQ(reasonOf([&] { registry.registerShmPath(name + "-missing", 1, self()); }),
            R::Invalid);
  EXPECT_EQ(reasonOf([&] { registry.registerShmPath(full, 4097, self()); }), R::Invalid);
  PeerIdentity other = self();
  other.uid = getuid() + 1;
  EXPECT_EQ(reasonOf([&] { registry.registerShmPath(full, 16, other); }), R::PermissionDenied);
  // A symbolic link under /dev/shm is not followed.
  const std::string link = full + "-link";
  ASSERT_EQ(symlink(full.c_str(), link.c_str()), 0);
  const std::string linked = errorOf([&] { registry.registerShmPath(link, 16, self()); });
  EXPECT_NE(linked.find(link), std::string::npos) << linked;
  unlink(link.c_str());
  unlink(full.c_str());
  close(fd);
  EXPECT_EQ(registry.count(), 3u);
}

}  // namespace
