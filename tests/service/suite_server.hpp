// A fixture with one `vkrot serve` for a whole test suite (startSuiteServer), giving each test a
// stub to it over the Unix socket.
#pragma once

#include <memory>

#include <gtest/gtest.h>

#include "service/server_process.hpp"
#include "service/service_client.hpp"

namespace vkrot::test {

// A suite's fixture: one server on the Vulkan backend (lavapipe in CI), Unix socket only, and
// a fresh stub for each test. `Suite` only makes each suite's server its own.
template <class Suite>
class UnixServerSuite : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ServerOptions o;
    o.flags = {"--backend", "vulkan"};
    o.tcp = false;
    startSuiteServer(server_, o);
  }
  static void TearDownTestSuite() { stopSuiteServer(server_); }
  void SetUp() override { stub_ = vkrot::v1::RotationService::NewStub(channelTo(server_->unixAddress())); }
  static inline ServerProcess* server_ = nullptr;
  std::unique_ptr<vkrot::v1::RotationService::Stub> stub_;
};

}  // namespace vkrot::test
