#include "service/regions.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace vkrot::service {
namespace {

using Reason = RegionError::Reason;

[[noreturn]] void fail(Reason reason, const std::string& message) {
  throw RegionError(reason, message);
}

void checkUid(const PeerIdentity& peer, const std::string& what) {
  if (peer.uid != getuid()) {
    fail(Reason::PermissionDenied,
         what + ": shared memory is only for clients running as the server's user (uid " +
             std::to_string(getuid()) + "); this peer is uid " + std::to_string(peer.uid));
  }
}

// Closes an fd on every path out of a register call.
struct FdGuard {
  int fd;
  ~FdGuard() {
    if (fd >= 0) close(fd);
  }
};

}  // namespace

// One mapped region; unmapped when the last View (or the registry) lets go of it.
struct RegionRegistry::Mapping {
  int fd = -1;  // kept open: view() checks the file's size now against the range asked for
  std::byte* data = nullptr;
  std::uint64_t size = 0;
  uid_t uid = 0;
  std::string what;  // "/dev/shm/x" or "memfd 5 of pid 1234", for messages
  ~Mapping() {
    if (data != nullptr) munmap(data, size);
    if (fd >= 0) close(fd);
  }
};

RegionRegistry::RegionRegistry(std::size_t maxRegions, std::uint64_t maxBytes)
    : maxRegions_(maxRegions), maxBytes_(maxBytes) {}

RegionRegistry::~RegionRegistry() = default;

std::uint64_t RegionRegistry::registerShmPath(const std::string& path, std::uint64_t size,
                                              const PeerIdentity& peer) {
  std::string name = path;
  if (name.starts_with("/dev/shm/")) {
    name.erase(0, 9);
  } else if (name.starts_with("/")) {
    name.erase(0, 1);
  }
  if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos ||
      name.find('\0') != std::string::npos) {
    fail(Reason::Invalid, "shm_path '" + path +
                              "' does not name a file directly under /dev/shm (/dev/shm/NAME, "
                              "/NAME or NAME)");
  }
  const std::string full = "/dev/shm/" + name;
  checkUid(peer, full);
  const int fd = open(full.c_str(), O_RDWR | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    fail(Reason::Invalid, "shm_path " + full + ": cannot open it read-write: " +
                              std::strerror(errno));
  }
  return add(fd, full, size, peer);
}

std::uint64_t RegionRegistry::registerMemfd(int fd, std::uint64_t size, const PeerIdentity& peer) {
  const std::string what =
      "memfd " + std::to_string(fd) + " of pid " + std::to_string(peer.pid);
  if (fd < 0) fail(Reason::Invalid, what + ": a descriptor number is not negative");
  if (peer.pid <= 0) fail(Reason::Invalid, what + ": the peer's pid is unknown");
  checkUid(peer, what);
  const std::string link = "/proc/" + std::to_string(peer.pid) + "/fd/" + std::to_string(fd);
  const int mine = open(link.c_str(), O_RDWR | O_CLOEXEC | O_NONBLOCK);
  if (mine < 0) {
    fail(Reason::Invalid, what + ": cannot open it read-write through " + link + ": " +
                              std::strerror(errno));
  }
  return add(mine, what, size, peer);
}

std::uint64_t RegionRegistry::add(int fd, const std::string& what, std::uint64_t size,
                                  const PeerIdentity& peer) {
  FdGuard guard{fd};
  struct stat st {};
  if (fstat(fd, &st) != 0) fail(Reason::Invalid, what + ": fstat: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) {
    fail(Reason::Invalid, what + " is not a regular file (a memfd or a file under /dev/shm)");
  }
  if (st.st_uid != peer.uid) {
    fail(Reason::PermissionDenied, what + " belongs to uid " + std::to_string(st.st_uid) +
                                       ", not to the peer (uid " + std::to_string(peer.uid) + ")");
  }
  if (size == 0) fail(Reason::Invalid, what + ": size is 0; give the region's size in bytes");
  const auto fileSize = static_cast<std::uint64_t>(st.st_size);
  if (size > fileSize) {
    fail(Reason::Invalid, what + ": size " + std::to_string(size) + " is more than the file's " +
                              std::to_string(fileSize) + " bytes");
  }
  if (size > static_cast<std::uint64_t>(SIZE_MAX)) {
    fail(Reason::Invalid, what + ": size " + std::to_string(size) + " does not fit in memory");
  }

  {  // The limits, checked before mapping and again when inserting.
    std::lock_guard lock(mutex_);
    if (regions_.size() >= maxRegions_) {
      fail(Reason::Exhausted, what + ": " + std::to_string(regions_.size()) +
                                  " regions are registered, the most allowed (--max-regions)");
    }
    if (size > maxBytes_ - bytes_) {
      fail(Reason::Exhausted, what + ": " + std::to_string(size) + " more bytes would pass the " +
                                  std::to_string(maxBytes_) + " bytes of shared memory allowed (" +
                                  std::to_string(bytes_) + " registered)");
    }
  }

  void* data = mmap(nullptr, static_cast<std::size_t>(size), PROT_READ | PROT_WRITE, MAP_SHARED,
                    fd, 0);
  if (data == MAP_FAILED) fail(Reason::Invalid, what + ": mmap: " + std::strerror(errno));
  auto mapping = std::make_shared<Mapping>();
  mapping->fd = fd;
  guard.fd = -1;
  mapping->data = static_cast<std::byte*>(data);
  mapping->size = size;
  mapping->uid = peer.uid;
  mapping->what = what;

  std::lock_guard lock(mutex_);
  if (regions_.size() >= maxRegions_ || size > maxBytes_ - bytes_) {
    fail(Reason::Exhausted, what + ": the region limits were reached meanwhile (--max-regions)");
  }
  const std::uint64_t id = nextId_++;
  regions_.emplace(id, std::move(mapping));
  bytes_ += size;
  return id;
}

void RegionRegistry::unregister(std::uint64_t id, const PeerIdentity& peer) {
  std::shared_ptr<Mapping> dropped;  // unmapped outside the lock (if no View holds it)
  std::lock_guard lock(mutex_);
  const auto found = regions_.find(id);
  if (found == regions_.end()) {
    fail(Reason::NotFound, "region_id " + std::to_string(id) + " is not registered");
  }
  if (found->second->uid != peer.uid) {
    fail(Reason::PermissionDenied, "region_id " + std::to_string(id) +
                                       " was registered by another user (uid " +
                                       std::to_string(peer.uid) + " may not unregister it)");
  }
  dropped = std::move(found->second);
  bytes_ -= dropped->size;
  regions_.erase(found);
}

RegionRegistry::View RegionRegistry::view(std::uint64_t id, std::uint64_t offset,
                                          std::uint64_t bytes, const PeerIdentity& peer) const {
  std::shared_ptr<Mapping> mapping;
  {
    std::lock_guard lock(mutex_);
    const auto found = regions_.find(id);
    if (found == regions_.end()) {
      fail(Reason::NotFound, "region_id " + std::to_string(id) + " is not registered");
    }
    mapping = found->second;
  }
  if (mapping->uid != peer.uid) {
    fail(Reason::PermissionDenied, "region_id " + std::to_string(id) +
                                       " was registered by another user (this peer is uid " +
                                       std::to_string(peer.uid) + ")");
  }
  const auto range = [&] {
    return "bytes [" + std::to_string(offset) + ", " + std::to_string(offset) + " + " +
           std::to_string(bytes) + ")";
  };
  if (offset > mapping->size || bytes > mapping->size - offset) {
    fail(Reason::OutOfRange, range() + " pass the end of region " + std::to_string(id) + " (" +
                                 std::to_string(mapping->size) + " bytes)");
  }
  // The client may have shrunk its file since: touching a page past its end would be SIGBUS.
  struct stat st {};
  if (bytes != 0 && (fstat(mapping->fd, &st) != 0 ||
                     static_cast<std::uint64_t>(st.st_size) < offset + bytes)) {
    fail(Reason::OutOfRange, range() + " of region " + std::to_string(id) +
                                 " pass the end of its file, now " + std::to_string(st.st_size) +
                                 " bytes (it was truncated after registration)");
  }
  View out;
  out.data = mapping->data + offset;
  out.size = bytes;
  out.keepAlive = std::move(mapping);
  return out;
}

std::size_t RegionRegistry::count() const {
  std::lock_guard lock(mutex_);
  return regions_.size();
}

std::uint64_t RegionRegistry::bytes() const {
  std::lock_guard lock(mutex_);
  return bytes_;
}

}  // namespace vkrot::service
