// TransformCloud through vkrot serve (lavapipe): an XYZ file and a binary PLY streamed in small
// chunks, the output the same file `vkrot rotate` writes for the same pose (the CLI run as a
// child on the same input), a summary at the end; bad input is INVALID_ARGUMENT naming the
// client's file (CloudOptions.input_name, sanitised) and the line or byte offset.
#include <cmath>
#include <sstream>

#include <gtest/gtest.h>

#include "service/server_process.hpp"
#include "service/service_client.hpp"
#include "service/suite_server.hpp"

namespace vkrot::test {
namespace {

using namespace std::chrono_literals;
namespace v1 = vkrot::v1;

struct CloudResult {
  grpc::Status status;
  std::string data;
  v1::CloudSummary summary;
  bool hasSummary = false;
};

CloudResult transformCloud(v1::RotationService::Stub& stub, const std::string& file, std::size_t chunk,
                           const std::string& outputFormat = "", const std::string& inputName = "") {
  grpc::ClientContext ctx;
  ctx.set_deadline(in(30s));
  auto stream = stub.TransformCloud(&ctx);
  v1::CloudChunk first;
  auto* q = first.mutable_options()->mutable_pose()->mutable_quaternion();
  q->set_order(v1::QUAT_ORDER_WXYZ);
  for (double c : {std::sqrt(0.5), 0.0, 0.0, std::sqrt(0.5)}) q->add_components(c);
  for (double t : {1.0, 2.0, 3.0}) first.mutable_options()->mutable_pose()->add_translation(t);
  first.mutable_options()->set_output_format(outputFormat);
  first.mutable_options()->set_input_name(inputName);
  CloudResult r;
  std::thread writer([&] {
    bool ok = stream->Write(first);
    for (std::size_t at = 0; ok && at < file.size(); at += chunk) {
      v1::CloudChunk c;
      c.set_data(file.substr(at, chunk));
      ok = stream->Write(c);
    }
    stream->WritesDone();
  });
  v1::CloudOutput out;
  while (stream->Read(&out)) {
    r.data += out.data();
    if (out.has_summary()) {
      r.summary = out.summary();
      r.hasSummary = true;
    }
  }
  writer.join();
  r.status = stream->Finish();
  return r;
}

std::string xyzFile(int n) {
  std::ostringstream s;
  s << "# a comment\n";
  for (int i = 0; i < n; ++i) s << i * 0.5 << " " << -i * 0.25 << " " << (i % 7) << " extra" << i << "\n";
  return s.str();
}

// `vkrot rotate` on the same input and pose: the reference output.
std::string cliOutput(const std::string& file, const std::string& format) {
  TempDir dir("vkrot-cloud");
  writeWholeFile(dir.dir() / "in", file);
  ChildOptions o;
  o.argv = {VKROT_CLI_PATH, "rotate", "--backend", "vulkan", "--quat-wxyz", "0.7071067811865476,0,0,0.7071067811865476",
            "--translate", "1,2,3", (dir.dir() / "in").string(), "-o", (dir.dir() / "out").string()};
  if (!format.empty()) o.argv.insert(o.argv.end(), {"--format", format});
  o.captureDir = dir.dir();
  const Outcome r = runChild(o);
  EXPECT_TRUE(r.exited && r.code == 0) << r.describe() << r.err;
  return readWholeFile(dir.dir() / "out");
}

// The file without its PLY header's comment lines.
std::string withoutComments(const std::string& ply) {
  std::string out;
  std::size_t at = 0;
  const std::size_t end = ply.find("end_header\n");
  while (at < end) {
    const std::size_t nl = ply.find('\n', at);
    if (ply.compare(at, 8, "comment ") != 0) out += ply.substr(at, nl + 1 - at);
    at = nl + 1;
  }
  return out + ply.substr(at);
}

class CloudTest : public UnixServerSuite<CloudTest> {};

TEST_F(CloudTest, XyzMatchesTheCli) {
  const std::string file = xyzFile(3000);
  const CloudResult r = transformCloud(*stub_, file, 777);
  ASSERT_TRUE(r.status.ok()) << r.status.error_message();
  ASSERT_TRUE(r.hasSummary);
  EXPECT_EQ(r.summary.points(), 3000u);
  EXPECT_EQ(r.summary.bytes_in(), file.size());
  EXPECT_EQ(r.summary.bytes_out(), r.data.size());
  EXPECT_EQ(r.data, cliOutput(file, ""));
}

TEST_F(CloudTest, XyzToBinaryPlyMatchesTheCli) {
  const std::string file = xyzFile(500);
  const CloudResult r = transformCloud(*stub_, file, 4096, "ply-binary");
  ASSERT_TRUE(r.status.ok()) << r.status.error_message();
  EXPECT_EQ(r.data.rfind("ply\n", 0), 0u);
  // The header's provenance comment names the input file (the CLI's path, the stream's pipe
  // here); everything else is the same bytes.
  const std::string cli = cliOutput(file, "binary");
  EXPECT_TRUE(withoutComments(r.data) == withoutComments(cli)) << r.data.size() << " vs " << cli.size() << " bytes";
  EXPECT_GT(r.data.size(), 500u * 12);
}

TEST_F(CloudTest, BadInputNamesTheLine) {
  const std::string file = "1 2 3\n4 5 6\n7 x 9\n";
  const CloudResult r = transformCloud(*stub_, file, 5);
  EXPECT_EQ(r.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(r.status.error_message().find("line 3"), std::string::npos) << r.status.error_message();
  EXPECT_EQ(r.status.error_message().find("/proc/self/fd"), std::string::npos) << r.status.error_message();
}

// A binary little-endian PLY of `declared` xyz float32 vertices holding only `bytes` bytes of data.
std::string truncatedBinaryPly(int declared, std::size_t bytes) {
  std::string file = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(declared) +
                     "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  for (std::size_t i = 0; i < bytes; ++i) file += static_cast<char>(i % 7);
  return file;
}

TEST_F(CloudTest, CorruptPlyNamesTheClientsFileAndByteOffset) {
  // 10 vertices declared, 5.5 records' worth of bytes: the input ends inside record 5, at the
  // file's last byte offset.
  const std::string file = truncatedBinaryPly(10, 66);
  const CloudResult r = transformCloud(*stub_, file, 40, "", "scans/frame 0001.ply");
  ASSERT_EQ(r.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << r.status.error_message();
  const std::string& m = r.status.error_message();
  EXPECT_EQ(m.rfind("scans/frame 0001.ply: byte offset " + std::to_string(file.size()) + ": ", 0), 0u) << m;
  EXPECT_NE(m.find("record 5 of 10"), std::string::npos) << m;
  EXPECT_EQ(m.find("/proc/self/fd"), std::string::npos) << m;
  EXPECT_EQ(m.find("<input stream>"), std::string::npos) << m;
}

TEST_F(CloudTest, CorruptAsciiPlyNamesTheClientsFileAndLine) {
  const std::string file =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "end_header\n1 2 3\n4 5 6\n7 eight 9\n";
  const CloudResult r = transformCloud(*stub_, file, 16, "", "cloud.ply");
  ASSERT_EQ(r.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << r.status.error_message();
  EXPECT_EQ(r.status.error_message().rfind("cloud.ply: line 10: ", 0), 0u) << r.status.error_message();
}

TEST_F(CloudTest, TheInputNameIsSanitisedAndBounded) {
  const std::string file = truncatedBinaryPly(4, 13);
  // Control characters (a forged second line) become '?'; a 1000-byte name is cut to 256
  // bytes and "...". No name: "<input stream>", as older clients get.
  CloudResult r = transformCloud(*stub_, file, 64, "", "a\nfake: line 1\r\tb.ply");
  ASSERT_EQ(r.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(r.status.error_message().rfind("a?fake: line 1??b.ply: byte offset ", 0), 0u) << r.status.error_message();
  EXPECT_EQ(r.status.error_message().find('\n'), std::string::npos);
  r = transformCloud(*stub_, file, 64, "", std::string(1000, 'n'));
  ASSERT_EQ(r.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(r.status.error_message().rfind(std::string(256, 'n') + "...: byte offset ", 0), 0u)
      << r.status.error_message();
  r = transformCloud(*stub_, file, 64);
  ASSERT_EQ(r.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(r.status.error_message().rfind("<input stream>: byte offset ", 0), 0u) << r.status.error_message();
}

}  // namespace
}  // namespace vkrot::test
