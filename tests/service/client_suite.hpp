// A fixture with one `vkrot serve` for a whole test suite of client tests: the server on
// `Suite::kBackend` ("vulkan": lavapipe in CI; "cpu-fast"), on its Unix socket and TCP loopback,
// and the vkrot::Client options for either address.
#pragma once

#include <chrono>
#include <string>

#include <gtest/gtest.h>

#include "service/server_process.hpp"
#include "vkrot/client.hpp"

namespace vkrot::test {

template <class Suite>
class ClientServerSuite : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ServerOptions o;
    o.flags = {"--backend", Suite::kBackend};
    startSuiteServer(server_, o);
  }
  static void TearDownTestSuite() { stopSuiteServer(server_); }
  // A 20 s deadline per call.
  static ClientOptions options(const std::string& address) {
    ClientOptions o;
    o.address = address;
    o.timeout = std::chrono::seconds(20);
    return o;
  }
  static inline ServerProcess* server_ = nullptr;
};

}  // namespace vkrot::test
