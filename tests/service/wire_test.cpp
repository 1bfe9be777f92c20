// The client's wire-level unary path (src/client/wire.hpp), checked against protobuf's own
// parser: a request encoded with its large bytes fields appended parses to the message the
// setters build; a response scanned and copied from gRPC's buffer, cut into slices of every
// size, gives the fields and bytes protobuf's parser gives; and every truncation or corruption
// of a response is refused exactly when protobuf refuses it.
#include <gtest/gtest.h>

#include <grpcpp/support/byte_buffer.h>

#include <random>
#include <string>
#include <vector>

#include "client/wire.hpp"

namespace vkrot::client {
namespace {

std::string dump(const grpc::ByteBuffer& b) {
  std::vector<grpc::Slice> slices;
  EXPECT_TRUE(b.Dump(&slices).ok());
  std::string s;
  for (const auto& slice : slices) s.append(reinterpret_cast<const char*>(slice.begin()), slice.size());
  return s;
}

// `bytes` in gRPC's buffer, cut into slices of `piece` bytes.
grpc::ByteBuffer inSlices(const std::string& bytes, std::size_t piece) {
  std::vector<grpc::Slice> slices;
  for (std::size_t at = 0; at < bytes.size(); at += piece) {
    slices.emplace_back(bytes.data() + at, std::min(piece, bytes.size() - at));
  }
  return grpc::ByteBuffer(slices.data(), slices.size());
}

std::string varint(std::uint64_t v) {
  std::string s;
  for (; v >= 0x80; v >>= 7) s += static_cast<char>(v | 0x80);
  return s + static_cast<char>(v);
}

std::string randomBytes(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::string s(n, '\0');
  for (char& c : s) c = static_cast<char>(rng());
  return s;
}

TEST(Wire, ADeskewRequestWithAppendedPointsAndTimesParsesAsTheSettersBuildIt) {
  const std::string points = randomBytes(12 * 5000, 1), times = randomBytes(4 * 5000, 2);
  v1::DeskewRequest head;
  head.mutable_points()->set_layout(v1::POINT_LAYOUT_XYZW_F32);
  head.mutable_end()->mutable_quaternion()->add_components(0.5);
  head.set_end_time(0.1);
  head.set_base_time(7);
  v1::DeskewRequest expected = head;
  expected.mutable_points()->set_data(points);
  expected.set_times_f32(times);
  const BytesFields fields = {
      {v1::DeskewRequest::kPointsFieldNumber, v1::Points::kDataFieldNumber, points.data(), points.size()},
      {v1::DeskewRequest::kTimesF32FieldNumber, 0, times.data(), times.size()}};
  v1::DeskewRequest parsed;
  ASSERT_TRUE(parsed.ParseFromString(dump(encodeRequest(head, fields))));
  EXPECT_EQ(parsed.SerializeAsString(), expected.SerializeAsString());
  EXPECT_EQ(parsed.points().data(), points);
  EXPECT_EQ(parsed.times_f32(), times);
}

TEST(Wire, PerPointQuaternionsMergeIntoTheOneofMemberAndEmptyFieldsAreKept) {
  const std::string points = randomBytes(24 * 300, 3), quats = randomBytes(16 * 300, 4);
  v1::RotateRequest head;
  head.mutable_points()->set_layout(v1::POINT_LAYOUT_XYZ_F64);
  head.mutable_per_point_quaternions()->set_order(v1::QUAT_ORDER_WXYZ);
  v1::RotateRequest expected = head;
  expected.mutable_points()->set_data(points);
  expected.mutable_per_point_quaternions()->set_data(quats);
  v1::RotateRequest parsed;
  ASSERT_TRUE(parsed.ParseFromString(dump(encodeRequest(
      head, {{v1::RotateRequest::kPointsFieldNumber, v1::Points::kDataFieldNumber, points.data(), points.size()},
             {v1::RotateRequest::kPerPointQuaternionsFieldNumber, v1::PerPointQuaternions::kDataFieldNumber,
              quats.data(), quats.size()}}))));
  EXPECT_EQ(parsed.SerializeAsString(), expected.SerializeAsString());
  ASSERT_EQ(parsed.rotation_case(), v1::RotateRequest::kPerPointQuaternions);
  EXPECT_EQ(parsed.per_point_quaternions().order(), v1::QUAT_ORDER_WXYZ);
  // No points at all: the field is present and empty, as set_data("") makes it.
  v1::RotateRequest none;
  ASSERT_TRUE(none.ParseFromString(dump(encodeRequest(
      v1::RotateRequest(), {{v1::RotateRequest::kPointsFieldNumber, v1::Points::kDataFieldNumber, nullptr, 0}}))));
  EXPECT_TRUE(none.has_points());
  EXPECT_TRUE(none.points().data().empty());
}

// The scan and copy of `bytes` in slices of every size in `pieces`, against protobuf's parse.
void expectScanLikeProtobuf(const std::string& bytes, std::initializer_list<std::size_t> pieces) {
  v1::PointsResponse expected;
  const bool valid = expected.ParseFromString(bytes);
  for (std::size_t piece : pieces) {
    SCOPED_TRACE("slices of " + std::to_string(piece) + " bytes");
    grpc::ByteBuffer buffer = inSlices(bytes, piece);
    const auto scanned = scanPointsResponse(buffer);
    ASSERT_EQ(scanned.has_value(), valid);
    if (!valid) continue;
    EXPECT_EQ(scanned->head.count(), expected.count());
    EXPECT_EQ(scanned->head.has_points(), expected.has_points());
    EXPECT_EQ(scanned->head.points().layout(), expected.points().layout());
    ASSERT_EQ(scanned->dataBytes, expected.points().data().size());
    std::string out(scanned->dataBytes, '\0');
    copyPointsData(buffer, *scanned, out.data());
    EXPECT_EQ(out, expected.points().data());
  }
}

TEST(Wire, AResponseIsReadAsProtobufReadsIt) {
  v1::PointsResponse r;
  r.mutable_points()->set_layout(v1::POINT_LAYOUT_XYZ_F32);
  r.mutable_points()->set_data(randomBytes(12 * 2000, 5));
  r.set_count(2000);
  expectScanLikeProtobuf(r.SerializeAsString(), {1, 7, 4096, 1 << 20});
  // The count before the points, unknown fields in both messages, and the points twice: the
  // last occurrence's bytes and layout count.
  v1::PointsResponse first;
  first.mutable_points()->set_layout(v1::POINT_LAYOUT_XYZW_F32);
  first.mutable_points()->set_data(randomBytes(64, 6));
  std::string unknown;
  unknown += char(9 << 3 | 0);  // field 9, varint 300
  unknown += "\xac\x02";
  std::string points = r.points().SerializeAsString();
  points += char(5 << 3 | 5);  // field 5, fixed32, inside Points
  points += "abcd";
  std::string twice;
  twice += char(2 << 3 | 0);
  twice += char(17);
  twice += first.SerializeAsString() + unknown;
  twice += char(1 << 3 | 2);
  twice += varint(points.size());
  twice += points;
  expectScanLikeProtobuf(twice, {1, 3, 1000});
  // An empty response, and one whose points message is empty.
  expectScanLikeProtobuf("", {1});
  expectScanLikeProtobuf(std::string("\x0a\x00", 2), {1});
}

TEST(Wire, EveryTruncationAndCorruptionIsRefusedExactlyWhenProtobufRefusesIt) {
  v1::PointsResponse r;
  r.mutable_points()->set_layout(v1::POINT_LAYOUT_XYZ_F32);
  r.mutable_points()->set_data(randomBytes(12 * 20, 7));
  r.set_count(20);
  const std::string bytes = r.SerializeAsString();
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    SCOPED_TRACE("the first " + std::to_string(n) + " bytes");
    expectScanLikeProtobuf(bytes.substr(0, n), {1, 5});
  }
  std::mt19937 rng(8);
  for (int trial = 0; trial < 3000; ++trial) {
    std::string bad = bytes;
    for (int k = 0; k < 1 + trial % 3; ++k) bad[rng() % bad.size()] = static_cast<char>(rng());
    SCOPED_TRACE("trial " + std::to_string(trial));
    expectScanLikeProtobuf(bad, {2, 64});
  }
}

}  // namespace
}  // namespace vkrot::client
