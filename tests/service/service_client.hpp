// Helpers of the service tests: a channel and stub to a ServerProcess, requests built from
// arrays, responses read back, and raw calls of grpc.health.v1 / reflection (whose generated
// code Debian does not ship) through grpc::GenericStub.
#pragma once

#include <chrono>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>

#include "vkrot/v1/rotation.grpc.pb.h"

namespace vkrot::test {

inline std::shared_ptr<grpc::Channel> channelTo(const std::string& address) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(-1);
  args.SetMaxSendMessageSize(-1);
  return grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args);
}

template <class T>
std::string bytesOf(const std::vector<T>& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

template <class T>
std::vector<T> arrayOf(const std::string& bytes) {
  std::vector<T> v(bytes.size() / sizeof(T));
  if (!v.empty()) std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));
  return v;
}

inline std::vector<glm::vec3> randomPoints(std::size_t n, unsigned seed, float scale = 10.0f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-scale, scale);
  std::vector<glm::vec3> p(n);
  for (auto& v : p) v = glm::vec3(u(rng), u(rng), u(rng));
  return p;
}

inline std::chrono::system_clock::time_point in(std::chrono::milliseconds ms) {
  return std::chrono::system_clock::now() + ms;
}

// One unary call of `method` ("/grpc.health.v1.Health/Check") with raw request bytes.
inline grpc::Status rawUnary(grpc::Channel& channel, const std::string& method,
                             const std::string& request, std::string* response) {
  grpc::GenericStub stub(std::shared_ptr<grpc::Channel>(&channel, [](grpc::Channel*) {}));
  grpc::ClientContext ctx;
  ctx.set_deadline(in(std::chrono::milliseconds(5000)));
  grpc::CompletionQueue cq;
  grpc::Slice slice(request);
  grpc::ByteBuffer in(&slice, 1), out;
  auto call = stub.PrepareUnaryCall(&ctx, method, in, &cq);
  call->StartCall();
  grpc::Status status;
  call->Finish(&out, &status, reinterpret_cast<void*>(1));
  void* tag = nullptr;
  bool ok = false;
  cq.Next(&tag, &ok);
  std::vector<grpc::Slice> slices;
  if (status.ok() && out.Dump(&slices).ok()) {
    response->clear();
    for (const auto& s : slices) response->append(reinterpret_cast<const char*>(s.begin()), s.size());
  }
  cq.Shutdown();
  while (cq.Next(&tag, &ok)) {
  }
  return status;
}

// grpc.health.v1 status of `service` ("" = the server): 1 SERVING, 2 NOT_SERVING, 0 UNKNOWN, -1
// when the call failed.
inline int healthStatus(grpc::Channel& channel, const std::string& service = "") {
  std::string request;
  if (!service.empty()) {
    request.push_back(0x0a);
    request.push_back(static_cast<char>(service.size()));
    request += service;
  }
  std::string response;
  if (!rawUnary(channel, "/grpc.health.v1.Health/Check", request, &response).ok()) return -1;
  if (response.size() == 2 && response[0] == 0x08) return response[1];
  return response.empty() ? 0 : -2;
}

// The raw bytes of the reflection service's answer to list_services.
inline std::string reflectionListServices(grpc::Channel& channel) {
  grpc::GenericStub stub(std::shared_ptr<grpc::Channel>(&channel, [](grpc::Channel*) {}));
  grpc::ClientContext ctx;
  ctx.set_deadline(in(std::chrono::milliseconds(5000)));
  grpc::CompletionQueue cq;
  void* tag = nullptr;
  bool ok = false;
  auto call = stub.PrepareCall(&ctx, "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo", &cq);
  call->StartCall(reinterpret_cast<void*>(1));
  cq.Next(&tag, &ok);
  const std::string request("\x3a\x00", 2);  // list_services: ""
  grpc::Slice slice(request);
  grpc::ByteBuffer out(&slice, 1), in;
  call->Write(out, reinterpret_cast<void*>(2));
  cq.Next(&tag, &ok);
  call->Read(&in, reinterpret_cast<void*>(3));
  cq.Next(&tag, &ok);
  std::string answer;
  std::vector<grpc::Slice> slices;
  if (ok && in.Dump(&slices).ok()) {
    for (const auto& s : slices) answer.append(reinterpret_cast<const char*>(s.begin()), s.size());
  }
  call->WritesDone(reinterpret_cast<void*>(4));
  cq.Next(&tag, &ok);
  grpc::Status status;
  call->Finish(&status, reinterpret_cast<void*>(5));
  cq.Next(&tag, &ok);
  cq.Shutdown();
  while (cq.Next(&tag, &ok)) {
  }
  return answer;
}

}  // namespace vkrot::test
