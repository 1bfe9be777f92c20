// vkrot serve over TLS on 127.0.0.1: a self-signed certificate made with openssl in a temporary
// directory; plain-text clients refused; mutual TLS with --tls-client-ca; a non-loopback address
// accepted with a certificate.
#include <cstdlib>

#include <gtest/gtest.h>

#include "service/server_process.hpp"
#include "service/service_client.hpp"

namespace vkrot::test {
namespace {

using namespace std::chrono_literals;
namespace v1 = vkrot::v1;

// Makes <dir>/<name>.pem and <name>.key (self-signed, CN=localhost, SAN 127.0.0.1).
void makeCert(const std::filesystem::path& dir, const std::string& name) {
  const std::string cmd = "openssl req -x509 -newkey rsa:2048 -nodes -days 2 -subj /CN=localhost "
                          "-addext subjectAltName=IP:127.0.0.1,DNS:localhost -keyout '" +
                          (dir / (name + ".key")).string() + "' -out '" + (dir / (name + ".pem")).string() +
                          "' >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

std::shared_ptr<grpc::Channel> tlsChannel(const std::string& address, const std::string& rootPem,
                                          const std::string& keyPem = "", const std::string& certPem = "") {
  grpc::SslCredentialsOptions o;
  o.pem_root_certs = rootPem;
  o.pem_private_key = keyPem;
  o.pem_cert_chain = certPem;
  grpc::ChannelArguments args;
  args.SetSslTargetNameOverride("localhost");
  return grpc::CreateCustomChannel(address, grpc::SslCredentials(o), args);
}

grpc::Status empty(grpc::Channel& channel) {
  auto stub = v1::RotationService::NewStub(std::shared_ptr<grpc::Channel>(&channel, [](grpc::Channel*) {}));
  grpc::ClientContext ctx;
  ctx.set_deadline(in(5s));
  v1::EmptyResponse r;
  return stub->Empty(&ctx, v1::EmptyRequest(), &r);
}

TEST(ServiceTls, ServerCertificateOnLoopback) {
  TempDir dir("vkrot-tls");
  makeCert(dir.dir(), "server");
  ServerOptions o;
  o.unixSocket = false;
  o.flags = {"--backend", "cpu", "--tls-cert", (dir.dir() / "server.pem").string(), "--tls-key",
             (dir.dir() / "server.key").string()};
  ServerProcess server(o);
  ASSERT_TRUE(server.started()) << server.outcome().err;
  EXPECT_NE(server.startLine().find("\"tls\":true"), std::string::npos);
  const std::string root = readWholeFile(dir.dir() / "server.pem");
  auto channel = tlsChannel(server.tcpAddress(), root);
  const grpc::Status s = empty(*channel);
  EXPECT_TRUE(s.ok()) << s.error_message();
  // A plain-text client gets no answer.
  EXPECT_FALSE(empty(*channelTo(server.tcpAddress())).ok());
  const Outcome& out = server.stop();
  EXPECT_TRUE(out.exited && out.code == 0) << out.describe();
}

TEST(ServiceTls, MutualTlsNeedsAClientCertificate) {
  TempDir dir("vkrot-tls");
  makeCert(dir.dir(), "server");
  makeCert(dir.dir(), "client");
  ServerOptions o;
  o.unixSocket = false;
  o.flags = {"--backend", "cpu", "--tls-cert", (dir.dir() / "server.pem").string(), "--tls-key",
             (dir.dir() / "server.key").string(), "--tls-client-ca", (dir.dir() / "client.pem").string()};
  ServerProcess server(o);
  ASSERT_TRUE(server.started()) << server.outcome().err;
  const std::string root = readWholeFile(dir.dir() / "server.pem");
  EXPECT_FALSE(empty(*tlsChannel(server.tcpAddress(), root)).ok());
  const grpc::Status s = empty(*tlsChannel(server.tcpAddress(), root, readWholeFile(dir.dir() / "client.key"),
                                           readWholeFile(dir.dir() / "client.pem")));
  EXPECT_TRUE(s.ok()) << s.error_message();
}

TEST(ServiceTls, NonLoopbackAddressWithACertificateStarts) {
  TempDir dir("vkrot-tls");
  makeCert(dir.dir(), "server");
  ServerOptions o;
  o.tcp = false;
  o.flags = {"--backend", "cpu", "--listen", "0.0.0.0:0", "--tls-cert", (dir.dir() / "server.pem").string(),
             "--tls-key", (dir.dir() / "server.key").string()};
  ServerProcess server(o);
  ASSERT_TRUE(server.started()) << server.outcome().err;
  EXPECT_EQ(server.stderrText().find("\"event\":\"warning\""), std::string::npos);
}

}  // namespace
}  // namespace vkrot::test
