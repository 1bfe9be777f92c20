// The unary path for large inline point calls, at the wire level: the request's large bytes
// fields are copied once, from the caller's arrays straight into gRPC's buffer (the message
// path copies them into the message and again when gRPC serialises it), and the response's
// points are copied once, from gRPC's buffer straight into the caller's output (the message
// path parses them into a string and copies them out again).
#pragma once

#include <grpcpp/support/byte_buffer.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "vkrot/v1/rotation.pb.h"

namespace vkrot::client {

// A bytes field of a request, sent from the caller's memory: `field` of the request, or, when
// `inner` is not 0, field `inner` of the request's message field `field`. On the wire it
// follows the rest of the request, and a parser merges it into the message already there.
struct BytesField {
  std::uint32_t field;
  std::uint32_t inner;
  const char* data;
  std::size_t size;
};
using BytesFields = std::vector<BytesField>;

// The wire bytes of `head` followed by `fields`, in one buffer gRPC owns.
grpc::ByteBuffer encodeRequest(const google::protobuf::MessageLite& head, const BytesFields& fields);

// A PointsResponse as read from the wire without its points' bytes: `head` has every other
// field, `dataBytes` is how many bytes of points it carries (in the last of its `dataFields`
// occurrences, which is the one a parser keeps).
struct PointsResponseHead {
  v1::PointsResponse head;
  std::size_t dataBytes = 0;
  std::size_t dataFields = 0;
};

// Reads the response in `buffer`, without copying its points; nullopt if it is not a valid
// PointsResponse.
std::optional<PointsResponseHead> scanPointsResponse(grpc::ByteBuffer& buffer);

// Copies the points' bytes of the response in `buffer`, which `scanned` describes, to `out`
// (scanned.dataBytes of them).
void copyPointsData(grpc::ByteBuffer& buffer, const PointsResponseHead& scanned, char* out);

}  // namespace vkrot::client
