// The wire-level encoding of large point requests and decoding of their responses (wire.hpp).
#include "wire.hpp"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/wire_format_lite.h>
#include <grpc/slice.h>
#include <grpcpp/support/proto_buffer_reader.h>

#include <climits>
#include <cstring>

namespace vkrot::client {
namespace {

using google::protobuf::io::CodedInputStream;
using google::protobuf::io::CodedOutputStream;
using google::protobuf::internal::WireFormatLite;

std::uint32_t lengthTag(std::uint32_t field) {
  return WireFormatLite::MakeTag(static_cast<int>(field), WireFormatLite::WIRETYPE_LENGTH_DELIMITED);
}

// The bytes of a field's value: the data, or the inner message holding it.
std::size_t valueSize(const BytesField& f) {
  if (f.inner == 0) return f.size;
  return CodedOutputStream::VarintSize32(lengthTag(f.inner)) + CodedOutputStream::VarintSize64(f.size) +
         f.size;
}

std::size_t fieldSize(const BytesField& f) {
  const std::size_t value = valueSize(f);
  return CodedOutputStream::VarintSize32(lengthTag(f.field)) + CodedOutputStream::VarintSize64(value) +
         value;
}

// The fields of a Points message and of a PointsResponse, as rotation.proto numbers them.
constexpr std::uint32_t kResponsePoints = v1::PointsResponse::kPointsFieldNumber;
constexpr std::uint32_t kResponseCount = v1::PointsResponse::kCountFieldNumber;
constexpr std::uint32_t kPointsLayout = v1::Points::kLayoutFieldNumber;
constexpr std::uint32_t kPointsData = v1::Points::kDataFieldNumber;

std::uint32_t fieldOf(std::uint32_t tag) { return tag >> 3; }
bool isLength(std::uint32_t tag) {
  return WireFormatLite::GetTagWireType(tag) == WireFormatLite::WIRETYPE_LENGTH_DELIMITED;
}
bool isVarint(std::uint32_t tag) {
  return WireFormatLite::GetTagWireType(tag) == WireFormatLite::WIRETYPE_VARINT;
}

// Walks a PointsResponse: calls `onData(in, size)` at each points-data field, positioned at
// its `size` bytes, which it must consume. Returns false if the bytes are not a valid message.
template <class OnData>
bool walk(grpc::ByteBuffer& buffer, PointsResponseHead& r, const OnData& onData) {
  grpc::ProtoBufferReader reader(&buffer);
  CodedInputStream in(&reader);
  in.SetTotalBytesLimit(INT_MAX);
  for (std::uint32_t tag; (tag = in.ReadTag()) != 0;) {
    if (fieldOf(tag) == kResponsePoints && isLength(tag)) {
      int length = 0;
      if (!in.ReadVarintSizeAsInt(&length)) return false;
      const auto limit = in.PushLimit(length);
      v1::Points* points = r.head.mutable_points();
      for (std::uint32_t t; (t = in.ReadTag()) != 0;) {
        if (fieldOf(t) == kPointsLayout && isVarint(t)) {
          std::uint32_t layout = 0;
          if (!in.ReadVarint32(&layout)) return false;
          points->set_layout(static_cast<v1::PointLayout>(layout));
        } else if (fieldOf(t) == kPointsData && isLength(t)) {
          int size = 0;
          if (!in.ReadVarintSizeAsInt(&size) || !onData(in, static_cast<std::size_t>(size))) {
            return false;
          }
        } else if (!WireFormatLite::SkipField(&in, t)) {
          return false;
        }
      }
      // The inner message must end exactly at its length (not at the end of the buffer).
      if (!in.ConsumedEntireMessage() || in.BytesUntilLimit() != 0) return false;
      in.PopLimit(limit);
    } else if (fieldOf(tag) == kResponseCount && isVarint(tag)) {
      std::uint64_t count = 0;
      if (!in.ReadVarint64(&count)) return false;
      r.head.set_count(count);
    } else if (!WireFormatLite::SkipField(&in, tag)) {
      return false;
    }
  }
  // ReadTag gives 0 at the end and on a malformed tag: only the end has read every byte.
  return in.ConsumedEntireMessage() &&
         static_cast<std::size_t>(in.CurrentPosition()) == buffer.Length();
}

}  // namespace

grpc::ByteBuffer encodeRequest(const google::protobuf::MessageLite& head, const BytesFields& fields) {
  const std::size_t headBytes = head.ByteSizeLong();
  std::size_t total = headBytes;
  for (const BytesField& f : fields) total += fieldSize(f);
  grpc_slice slice = grpc_slice_malloc(total);
  std::uint8_t* p = GRPC_SLICE_START_PTR(slice);
  p = head.SerializeWithCachedSizesToArray(p);
  for (const BytesField& f : fields) {
    p = CodedOutputStream::WriteVarint32ToArray(lengthTag(f.field), p);
    p = CodedOutputStream::WriteVarint64ToArray(valueSize(f), p);
    if (f.inner != 0) {
      p = CodedOutputStream::WriteVarint32ToArray(lengthTag(f.inner), p);
      p = CodedOutputStream::WriteVarint64ToArray(f.size, p);
    }
    if (f.size != 0) std::memcpy(p, f.data, f.size);
    p += f.size;
  }
  grpc::Slice owned(slice, grpc::Slice::STEAL_REF);
  return grpc::ByteBuffer(&owned, 1);
}

std::optional<PointsResponseHead> scanPointsResponse(grpc::ByteBuffer& buffer) {
  PointsResponseHead r;
  const bool ok = walk(buffer, r, [&](CodedInputStream& in, std::size_t size) {
    // As a parser would, the last occurrence of the bytes is the one that counts.
    r.dataBytes = size;
    ++r.dataFields;
    return in.Skip(static_cast<int>(size));
  });
  if (!ok) return std::nullopt;
  return r;
}

void copyPointsData(grpc::ByteBuffer& buffer, const PointsResponseHead& scanned, char* out) {
  PointsResponseHead again;
  std::size_t seen = 0;
  walk(buffer, again, [&](CodedInputStream& in, std::size_t size) {
    if (++seen < scanned.dataFields) return in.Skip(static_cast<int>(size));
    return in.ReadRaw(out, static_cast<int>(size));
  });
}

}  // namespace vkrot::client
