// vkrot::Client::SharedRegion: a memfd mapped into this process and registered with the server
// once (RegisterRegion with the descriptor's number; the server opens it through /proc/<pid>/fd
// after checking the peer's uid on the Unix socket).
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "client_impl.hpp"

namespace vkrot {

struct Client::SharedRegion::State {
  std::shared_ptr<Client::Impl> impl;
  int fd = -1;
  std::byte* data = nullptr;
  std::uint64_t size = 0;
  std::uint64_t id = 0;

  ~State() {
    if (id != 0) {
      // Best effort: a server that is gone has forgotten the region anyway.
      grpc::ClientContext ctx;
      ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(2));
      v1::UnregisterRegionRequest req;
      req.set_region_id(id);
      v1::UnregisterRegionResponse r;
      (void)impl->stub->UnregisterRegion(&ctx, req, &r);
    }
    if (data) ::munmap(data, size);
    if (fd >= 0) ::close(fd);
  }
};

Client::SharedRegion::SharedRegion(std::unique_ptr<State> state) : state_(std::move(state)) {}
Client::SharedRegion::SharedRegion(SharedRegion&&) noexcept = default;
Client::SharedRegion& Client::SharedRegion::operator=(SharedRegion&&) noexcept = default;
Client::SharedRegion::~SharedRegion() = default;

std::uint64_t Client::SharedRegion::id() const { return state_->id; }
std::byte* Client::SharedRegion::data() const { return state_->data; }
std::uint64_t Client::SharedRegion::size() const { return state_->size; }

RegionPoints Client::SharedRegion::points(PointLayout layout, std::uint64_t count,
                                          std::uint64_t offsetBytes) const {
  return RegionPoints{state_->id, offsetBytes, count, layout};
}

RegionTimes Client::SharedRegion::times(TimeEncoding encoding, std::uint64_t count,
                                        std::uint64_t offsetBytes) const {
  return RegionTimes{state_->id, offsetBytes, count, encoding};
}

Client::SharedRegion Client::createRegion(std::uint64_t bytes) {
  if (bytes == 0) client::invalid("createRegion: a region needs at least 1 byte");
  auto state = std::make_unique<SharedRegion::State>();
  state->impl = impl_;
  const auto fail = [](const char* what) {
    throw Error(Error::Kind::Io, std::string("vkrot::Client::createRegion: ") + what + ": " +
                                     std::strerror(errno));
  };
  state->fd = ::memfd_create("vkrot-region", MFD_CLOEXEC);
  if (state->fd < 0) fail("memfd_create");
  if (::ftruncate(state->fd, static_cast<off_t>(bytes)) != 0) fail("ftruncate");
  void* p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_SHARED, state->fd, 0);
  if (p == MAP_FAILED) fail("mmap");
  state->data = static_cast<std::byte*>(p);
  state->size = bytes;
  auto ctx = impl_->context();
  v1::RegisterRegionRequest req;
  req.set_memfd(state->fd);
  req.set_size(bytes);
  v1::RegisterRegionResponse r;
  client::check(impl_->stub->RegisterRegion(ctx.get(), req, &r), "RegisterRegion");
  state->id = r.region_id();
  return SharedRegion(std::move(state));
}

}  // namespace vkrot
