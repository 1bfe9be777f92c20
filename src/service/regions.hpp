// Shared-memory regions registered by local clients (proto: RegisterRegion / SharedPoints): a
// memfd of the client's, reopened through /proc/<pid>/fd/<n>, or a file under /dev/shm, mapped
// read-write and shared, so that requests naming the region are rotated in place.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "service/unix_listener.hpp"
#include "vkrot/error.hpp"

namespace vkrot::service {

// A region call refused. It is a vkrot::Error(Kind::InvalidArgument) whose reason() says which
// gRPC status fits (the message names the region, the field and the limit).
class RegionError : public vkrot::Error {
 public:
  enum class Reason {
    Invalid,           // a bad path, size, fd or file (INVALID_ARGUMENT)
    NotFound,          // no region with that id (NOT_FOUND)
    PermissionDenied,  // the peer's uid is not the server's or the region's (PERMISSION_DENIED)
    OutOfRange,        // bytes past the region's end (OUT_OF_RANGE)
    Exhausted,         // the count or byte limit is reached (RESOURCE_EXHAUSTED)
  };
  RegionError(Reason reason, const std::string& message)
      : vkrot::Error(Kind::InvalidArgument, message), reason_(reason) {}
  Reason reason() const noexcept { return reason_; }

 private:
  Reason reason_;
};

// The registered regions of one server. Thread-safe.
class RegionRegistry {
 public:
  // At most `maxRegions` regions and `maxBytes` bytes mapped for them at once.
  RegionRegistry(std::size_t maxRegions, std::uint64_t maxBytes);
  ~RegionRegistry();
  RegionRegistry(const RegionRegistry&) = delete;
  RegionRegistry& operator=(const RegionRegistry&) = delete;

  // Opens and maps the first `size` bytes of a file under /dev/shm: `path` is "/dev/shm/NAME",
  // or NAME / "/NAME" as shm_open and Python's multiprocessing.shared_memory name it (NAME
  // without '/', not "." or ".."; symbolic links are not followed). Checks that peer.uid is the
  // server's uid and owns the file, that it is a regular file of at least `size` (> 0) bytes,
  // and the limits. Returns the region id (never 0). Throws RegionError.
  std::uint64_t registerShmPath(const std::string& path, std::uint64_t size,
                                const PeerIdentity& peer);
  // The same for descriptor `fd` in the process peer.pid (a memfd, or any regular file),
  // reopened read-write through /proc/<pid>/fd/<fd>.
  std::uint64_t registerMemfd(int fd, std::uint64_t size, const PeerIdentity& peer);
  // Forgets region `id`; only a peer with the uid that registered it may. Views already taken
  // keep their mapping until they are dropped. Throws RegionError (NotFound, PermissionDenied).
  void unregister(std::uint64_t id, const PeerIdentity& peer);

  // Bytes [offset, offset + bytes) of a region, mapped as long as keepAlive lives, even if the
  // region is unregistered meanwhile.
  struct View {
    std::byte* data = nullptr;
    std::uint64_t size = 0;
    std::shared_ptr<void> keepAlive;
  };
  // Checks (without overflow) that the range lies within the region as registered and within
  // the file as it is now (a client that truncated its file gets an error, not a SIGBUS, unless
  // it truncates while the request runs), and that peer.uid registered it. bytes may be 0.
  // Throws RegionError (NotFound, PermissionDenied, OutOfRange).
  View view(std::uint64_t id, std::uint64_t offset, std::uint64_t bytes,
            const PeerIdentity& peer) const;

  // Regions registered now, and the bytes mapped for them.
  std::size_t count() const;
  std::uint64_t bytes() const;
  // The limits given at construction.
  std::size_t maxRegions() const { return maxRegions_; }
  std::uint64_t maxBytes() const { return maxBytes_; }

 private:
  struct Mapping;
  std::uint64_t add(int fd, const std::string& what, std::uint64_t size, const PeerIdentity& peer);

  std::size_t maxRegions_;
  std::uint64_t maxBytes_;
  mutable std::mutex mutex_;
  std::map<std::uint64_t, std::shared_ptr<Mapping>> regions_;
  std::uint64_t bytes_ = 0;
  std::uint64_t nextId_ = 1;
};

}  // namespace vkrot::service
