#include "remote.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include "flags.hpp"
#include "io.hpp"
#include "io/output_file.hpp"
#include "report.hpp"
#ifdef VKROT_HAVE_SERVICE
#include "vkrot/client.hpp"
#endif

namespace vkrot::cli {
#ifdef VKROT_HAVE_SERVICE
namespace {

const char* cloudFormat(pointcloud::OutputFormat f) {
  using F = pointcloud::OutputFormat;
  switch (f) {
    case F::Same: return "";
    case F::PlyAscii: return "ply-ascii";
    case F::PlyBinaryLittleEndian: return "ply-binary";
    case F::Xyz: return "xyz";
    case F::PlyBinaryBigEndian: break;
  }
  throw UsageError("--remote: --format binary_big_endian is not available through the service; "
                   "use ascii, binary or xyz, or run without --remote");
}

void refuse(bool given, const char* flag) {
  if (given) {
    throw UsageError(std::string("--remote: ") + flag +
                     " is not available through the service; run without --remote");
  }
}

// The input file (or standard input), read in pieces.
class InputStream {
 public:
  explicit InputStream(const std::string& path) : name_(io::isStdStream(path) ? "<stdin>" : path) {
    if (io::isStdStream(path)) {
      file_ = stdin;
    } else {
      file_ = std::fopen(path.c_str(), "rb");
      if (!file_) {
        throw Error(Error::Kind::Io, "cannot open " + path + ": " + std::strerror(errno));
      }
      owned_ = true;
    }
  }
  ~InputStream() {
    if (owned_) std::fclose(file_);
  }
  InputStream(const InputStream&) = delete;
  InputStream& operator=(const InputStream&) = delete;

  std::size_t read(char* data, std::size_t size) {
    const std::size_t n = std::fread(data, 1, size, file_);
    if (n == 0 && std::ferror(file_)) {
      throw Error(Error::Kind::Io, "reading " + name_ + " failed: " + std::strerror(errno));
    }
    return n;
  }
  const std::string& name() const { return name_; }  // the path, or "<stdin>"

 private:
  std::string name_;
  std::FILE* file_ = nullptr;
  bool owned_ = false;
};

}  // namespace

int runRotateRemote(const RotateOptions& o, const pointcloud::JobOptions& job) {
  const auto* rigid = std::get_if<pointcloud::RigidSpec>(&job.transform);
  refuse(!rigid, "de-skew (--start-*/--end-*, --trajectory)");
  refuse(o.check, "--check");
  refuse(o.roundIntegerPositions, "--round-integer-positions");
  refuse(rigid->inverse, "--inverse");
  refuse(rigid->centerAtCentroid, "--center centroid");

  Client::CloudRequest request;
  request.outputFormat = cloudFormat(job.format);
  if (const auto* aa = std::get_if<pointcloud::AxisAngle>(&rigid->rotation)) {
    request.pose.rotation = Client::AxisAngle{aa->axis, aa->angle};
  } else {
    request.pose.rotation = std::get<glm::dquat>(rigid->rotation);
  }
  request.pose.translation = rigid->translation;
  request.center = rigid->center;

  Stopwatch clock;
  Client client(*o.remote);
  InputStream input(o.input);
  request.inputName = input.name();  // the server's messages name it ("<stdin>" for -)
  io::OutputFile output(o.output);
  Client::CloudSummary summary;
  try {
    summary = client.transformCloud(
        request, [&](char* data, std::size_t n) { return input.read(data, n); },
        [&](const char* data, std::size_t n) {
          output.write(reinterpret_cast<const std::byte*>(data), n);
        });
  } catch (const ServiceError& e) {
    // The server names the line or byte offset of bad input; a rejected transform was checked
    // here first, so INVALID_ARGUMENT is the input's fault (exit 3).
    const auto kind = e.kind() == Error::Kind::InvalidArgument ? Error::Kind::Input : e.kind();
    std::string message = e.what();
    if (output.startedStreaming()) message += " (the output on " + output.name() + " is incomplete)";
    throw Error(kind, message);
  }
  output.commit();
  if (o.stats) {
    Report report("vkrot rotate --remote " + *o.remote + ": " + count(summary.points, "point"));
    report.step("total", clock.total(),
                bytes(summary.bytesIn) + " in, " + bytes(summary.bytesOut) + " out" +
                    throughput(summary.bytesIn, clock.total()));
    report.print();
  }
  return kExitOk;
}

std::string remoteSlerp(const std::string& address, bool uniform, std::span<const glm::quat> q0,
                        std::span<const glm::quat> q1, std::span<const float> t,
                        std::span<glm::quat> out, ref::SlerpPath path) {
  Client client(address);
  if (!t.empty()) {
    if (uniform) {
      client.slerp(q0[0], q1[0], t, out, path);
    } else {
      client.slerp(q0, q1, t, out, path);
    }
  }
  return "the service at " + address;
}

#else
// Built without VKROT_SERVICE: --remote is refused.
int runRotateRemote(const RotateOptions&, const pointcloud::JobOptions&) {
  throw UsageError("--remote: this vkrot was built without the service (VKROT_SERVICE=OFF)");
}
std::string remoteSlerp(const std::string&, bool, std::span<const glm::quat>,
                        std::span<const glm::quat>, std::span<const float>, std::span<glm::quat>,
                        ref::SlerpPath) {
  throw UsageError("--remote: this vkrot was built without the service (VKROT_SERVICE=OFF)");
}
#endif

}  // namespace vkrot::cli
