// vkrot::Client::transformCloud: a PLY or XYZ file streamed through TransformCloud. A writer
// thread sends the file's bytes while this thread receives the output, so memory stays bounded
// by the stream's flow control whatever the file's size.
#include <atomic>
#include <thread>

#include "client_impl.hpp"

namespace vkrot {

Client::CloudSummary Client::transformCloud(
    const CloudRequest& request, const std::function<std::size_t(char*, std::size_t)>& read,
    const std::function<void(const char*, std::size_t)>& write) {
  v1::CloudChunk first;
  v1::CloudOptions* options = first.mutable_options();
  options->set_input_format(request.inputFormat);
  options->set_output_format(request.outputFormat);
  options->set_input_name(request.inputName);
  client::toProto(request.pose, options->mutable_pose());
  if (request.center) {
    for (double c : {request.center->x, request.center->y, request.center->z}) {
      options->add_center(c);
    }
  }
  auto ctx = impl_->context();
  auto rw = impl_->stub->TransformCloud(ctx.get());
  std::atomic<bool> stop{false};
  std::exception_ptr readFailure;
  std::thread writer([&] {
    try {
      std::string buffer(static_cast<std::size_t>(impl_->options.chunkBytes), '\0');
      v1::CloudChunk chunk = first;
      bool more = true;
      while (more && !stop) {
        const std::size_t n = read(buffer.data(), buffer.size());
        more = n > 0;
        chunk.set_data(buffer.data(), n);
        if ((more || chunk.has_options()) && !rw->Write(chunk)) break;
        chunk.clear_options();
      }
    } catch (...) {
      readFailure = std::current_exception();
      ctx->TryCancel();
    }
    rw->WritesDone();
  });
  std::exception_ptr failure;
  CloudSummary summary;
  bool summarised = false;
  try {
    v1::CloudOutput out;
    while (rw->Read(&out)) {
      if (!out.data().empty()) write(out.data().data(), out.data().size());
      if (out.has_summary()) {
        summary = {out.summary().points(), out.summary().bytes_in(), out.summary().bytes_out()};
        summarised = true;
      }
    }
  } catch (...) {
    failure = std::current_exception();
    stop = true;
    ctx->TryCancel();
  }
  writer.join();
  const grpc::Status status = rw->Finish();
  if (readFailure) std::rethrow_exception(readFailure);
  if (failure) std::rethrow_exception(failure);
  client::check(status, "TransformCloud");
  if (!summarised) {
    throw ServiceError(Error::Kind::Io, "vkrot service TransformCloud: the output ended without a summary", 13);
  }
  return summary;
}

}  // namespace vkrot
