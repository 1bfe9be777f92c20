// The vkrot tool's text formats, flag values, whole-file input and row output (src/cli), without
// Vulkan.
#include <unistd.h>

#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "flags.hpp"
#include "io.hpp"
#include "io/output_file.hpp"
#include "support/temp_dir.hpp"
#include "text_format.hpp"
#include "vkrot/error.hpp"

namespace vkrot::cli {
namespace {

using ::testing::HasSubstr;

// The message of the vkrot::Error(Kind::Input) that parsing `text` throws ("" if none).
std::string parseError(const std::string& text, const char* source = "pts.xyz") {
  try {
    parsePoints(text, source);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::Input);
    return e.what();
  }
  return {};
}

std::string formatted(float v) {
  char buf[kMaxFloatChars];
  return std::string(buf, formatFloat(buf, v));
}

// ---- numbers

TEST(textFormat, ParsesDecimalNumbers) {
  float f = 0;
  EXPECT_EQ(parseFloat("1.5", f), NumberStatus::Ok);
  EXPECT_EQ(f, 1.5f);
  EXPECT_EQ(parseFloat("-2e3", f), NumberStatus::Ok);
  EXPECT_EQ(f, -2000.0f);
  EXPECT_EQ(parseFloat("+0.25", f), NumberStatus::Ok);
  EXPECT_EQ(f, 0.25f);
  EXPECT_EQ(parseFloat(".5", f), NumberStatus::Ok);
  EXPECT_EQ(f, 0.5f);
  EXPECT_EQ(parseFloat("-0", f), NumberStatus::Ok);
  EXPECT_TRUE(f == 0 && std::signbit(f));
  EXPECT_EQ(parseFloat("3.4028235e38", f), NumberStatus::Ok);
  EXPECT_EQ(f, FLT_MAX);
  EXPECT_EQ(parseFloat("1e-45", f), NumberStatus::Ok);  // the smallest denormal
  EXPECT_EQ(f, std::numeric_limits<float>::denorm_min());
}

TEST(textFormat, UnderflowRoundsToSignedZero) {
  float f = 1;
  EXPECT_EQ(parseFloat("1e-50", f), NumberStatus::Ok);
  EXPECT_TRUE(f == 0 && !std::signbit(f));
  EXPECT_EQ(parseFloat("-1e-400", f), NumberStatus::Ok);
  EXPECT_TRUE(f == 0 && std::signbit(f));
  double d = 1;
  EXPECT_EQ(parseDouble("-1e-400", d), NumberStatus::Ok);
  EXPECT_TRUE(d == 0 && std::signbit(d));
}

TEST(textFormat, RejectsWhatIsNotAFiniteNumber) {
  float f = 7;
  EXPECT_EQ(parseFloat("", f), NumberStatus::NotANumber);
  EXPECT_EQ(parseFloat("abc", f), NumberStatus::NotANumber);
  EXPECT_EQ(parseFloat("#", f), NumberStatus::NotANumber);
  EXPECT_EQ(parseFloat("-", f), NumberStatus::NotANumber);
  EXPECT_EQ(parseFloat("1.5x", f), NumberStatus::Malformed);
  EXPECT_EQ(parseFloat("1e", f), NumberStatus::Malformed);
  EXPECT_EQ(parseFloat("0x10", f), NumberStatus::Malformed);
  EXPECT_EQ(parseFloat("1.2.3", f), NumberStatus::Malformed);
  EXPECT_EQ(parseFloat("+-1", f), NumberStatus::Malformed);
  EXPECT_EQ(parseFloat("++1", f), NumberStatus::Malformed);
  EXPECT_EQ(parseFloat("1e39", f), NumberStatus::OutOfRange);
  EXPECT_EQ(parseFloat("-1e39", f), NumberStatus::OutOfRange);
  EXPECT_EQ(parseFloat("3.4028236e38", f), NumberStatus::OutOfRange);  // rounds past FLT_MAX
  EXPECT_EQ(parseFloat("1e400", f), NumberStatus::OutOfRange);
  EXPECT_EQ(parseFloat("nan", f), NumberStatus::NotFinite);
  EXPECT_EQ(parseFloat("-inf", f), NumberStatus::NotFinite);
  EXPECT_EQ(parseFloat("infinity", f), NumberStatus::NotFinite);
  EXPECT_EQ(f, 7);  // untouched by every failure
  double d = 0;
  EXPECT_EQ(parseDouble("1e39", d), NumberStatus::Ok);
  EXPECT_EQ(parseDouble("1e309", d), NumberStatus::OutOfRange);
}

TEST(textFormat, QuotesTokensPrintably) {
  EXPECT_EQ(quoteToken("abc"), "'abc'");
  EXPECT_EQ(quoteToken(std::string("a\x01\xff", 3)), "'a\\x01\\xff'");
  EXPECT_EQ(quoteToken(std::string(50, 'x')), "'" + std::string(40, 'x') + "...'");
}

TEST(textFormat, FormatsShortestRoundTripForm) {
  EXPECT_EQ(formatted(1.0f), "1");
  EXPECT_EQ(formatted(-0.0f), "-0");
  EXPECT_EQ(formatted(0.1f), "0.1");
  EXPECT_EQ(formatted(FLT_MAX), "3.4028235e+38");
  EXPECT_EQ(formatted(-FLT_MIN), "-1.1754944e-38");
  EXPECT_EQ(formatted(std::numeric_limits<float>::denorm_min()), "1e-45");
}

// parse(format(x)) == x bit for bit, over every kind of float: random bit patterns (so
// denormals and all exponents are covered), and the edge values.
TEST(textFormat, RoundTripsFloatsBitForBit) {
  std::mt19937 rng(20240611);
  std::vector<float> values = {0.0f,
                               -0.0f,
                               FLT_MAX,
                               -FLT_MAX,
                               FLT_MIN,
                               -FLT_MIN,
                               std::numeric_limits<float>::denorm_min(),
                               -std::numeric_limits<float>::denorm_min(),
                               std::nextafter(FLT_MIN, 0.0f),
                               FLT_EPSILON,
                               1.0f,
                               -1.0f,
                               std::nextafter(1.0f, 2.0f),
                               16777217.0f,
                               0.1f,
                               1e-10f};
  while (values.size() < 1'000'002) {  // a multiple of 3
    const float v = std::bit_cast<float>(static_cast<std::uint32_t>(rng()));
    if (std::isfinite(v)) values.push_back(v);
  }
  std::string text;
  text.reserve(values.size() * 16);
  char buf[kMaxFloatChars];
  for (std::size_t i = 0; i < values.size(); ++i) {
    text.append(buf, formatFloat(buf, values[i]));
    text += i % 3 == 2 ? '\n' : ' ';
  }
  const auto points = parsePoints(text, "roundtrip");
  ASSERT_EQ(points.size() * 3, values.size());
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const float expected = values[3 * i + static_cast<std::size_t>(c)];
      if (std::bit_cast<std::uint32_t>(points[i][c]) != std::bit_cast<std::uint32_t>(expected)) {
        if (++mismatches <= 5)
          ADD_FAILURE() << "value " << expected << " read back as " << points[i][c];
      }
    }
  }
  EXPECT_EQ(mismatches, 0u);
}

// ---- rows

TEST(textFormat, AcceptsSpacesTabsAndCommas) {
  const auto points = parsePoints("1 2 3\n4,5,6\n7, 8,\t9\n  10\t11 ,12  \n+13,-14 ,  .5\n", "s");
  ASSERT_EQ(points.size(), 5u);
  EXPECT_EQ(points[0], glm::vec3(1, 2, 3));
  EXPECT_EQ(points[1], glm::vec3(4, 5, 6));
  EXPECT_EQ(points[2], glm::vec3(7, 8, 9));
  EXPECT_EQ(points[3], glm::vec3(10, 11, 12));
  EXPECT_EQ(points[4], glm::vec3(13, -14, 0.5f));
}

TEST(textFormat, SkipsBlankAndCommentLines) {
  const auto points = parsePoints("# header\n\n   \n\t# indented comment\n1 2 3\n\n#\n4 5 6", "s");
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[1], glm::vec3(4, 5, 6));  // the last line needs no line break
  EXPECT_TRUE(parsePoints("", "s").empty());
  EXPECT_TRUE(parsePoints("# only a comment\n\n", "s").empty());
}

TEST(textFormat, AcceptsCrlfLineEndings) {
  const auto points = parsePoints("# c\r\n1 2 3\r\n\r\n4,5,6\r\n", "s");
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0], glm::vec3(1, 2, 3));
  EXPECT_EQ(points[1], glm::vec3(4, 5, 6));
}

TEST(textFormat, ReportsTheLineOfAWrongCount) {
  EXPECT_EQ(parseError("1 2 3\n# c\n\n1 2\n"), "pts.xyz:4: expected 3 numbers (x y z), found 2");
  EXPECT_EQ(parseError("1 2 3\n1 2 3 4\n"), "pts.xyz:2: expected 3 numbers (x y z), found 4");
  EXPECT_EQ(parseError("1\r\n"), "pts.xyz:1: expected 3 numbers (x y z), found 1");
}

TEST(textFormat, ReportsLineAndColumnOfABadToken) {
  EXPECT_EQ(parseError("1 2 3\n1 two 3\n"), "pts.xyz:2:3: expected a number, found 'two'");
  EXPECT_EQ(parseError("\n\n1 1.5x 3\n"), "pts.xyz:3:3: malformed number '1.5x'");
  EXPECT_EQ(parseError("1 2 1e39\n"),
            "pts.xyz:1:5: number '1e39' is out of float range (magnitude above 3.4028235e38)");
  EXPECT_EQ(parseError("1 2 3\n1 2 3\nnan 0 0\n"), "pts.xyz:3:1: 'nan' is not a finite number");
  EXPECT_EQ(parseError("0 -inf 0\n"), "pts.xyz:1:3: '-inf' is not a finite number");
  EXPECT_EQ(parseError("1 2 3 # trailing comment\n"), "pts.xyz:1:7: expected a number, found '#'");
  EXPECT_EQ(parseError("1 2 3\n1,,2,3\n"), "pts.xyz:2:3: unexpected ',' (an empty field)");
  EXPECT_EQ(parseError(",1,2,3\n"), "pts.xyz:1:1: unexpected ',' (an empty field)");
  EXPECT_EQ(parseError("1,2,3,\n"), "pts.xyz:1:6: unexpected ',' at the end of the line");
  // A bad token is reported before the count.
  EXPECT_EQ(parseError("1 x\n"), "pts.xyz:1:3: expected a number, found 'x'");
}

TEST(textFormat, RowReaderReadsAnyWidth) {
  RowReader reader("# slerp\n1 0 0 0 0 0 0 1 0.5\n\n1 0 0 0 1 0 0 0 1\n", "in", 9, "w0..t");
  EXPECT_GE(reader.maxRows(), 2u);
  float v[9];
  ASSERT_TRUE(reader.next(v));
  EXPECT_EQ(reader.line(), 2u);
  EXPECT_EQ(v[7], 1.0f);
  EXPECT_EQ(v[8], 0.5f);
  ASSERT_TRUE(reader.next(v));
  EXPECT_EQ(reader.line(), 4u);
  EXPECT_FALSE(reader.next(v));
}

TEST(textFormat, CountsLineBreaksExactly) {
  // Bytes near '\n' (0x0a) and with the high bit set are where a word-wise count could slip.
  const unsigned char alphabet[] = {'\n', 0x0b, 0x09, 0x8a, 0x0a ^ 0x80, 0x00, 0xff, '1', ' '};
  std::mt19937 rng(7);
  for (int round = 0; round < 2000; ++round) {
    std::string s(rng() % 70, ' ');
    for (char& c : s) c = static_cast<char>(alphabet[rng() % sizeof alphabet]);
    EXPECT_EQ(countLineBreaks(s), static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n')))
        << ::testing::PrintToString(s);
  }
  // Long runs cross the word-lane flush every 255 words.
  for (std::size_t size : {2039u, 2040u, 2048u, 100003u}) {
    const std::string newlines(size, '\n');
    EXPECT_EQ(countLineBreaks(newlines), size);
    std::string mixed(size, 'x');
    for (std::size_t i = 0; i < size; i += 3) mixed[i] = '\n';
    EXPECT_EQ(countLineBreaks(mixed), (size + 2) / 3);
  }
}

TEST(textFormat, LineOfRowSkipsCommentsAndBlanks) {
  const std::string text = "# c\n1 2 3\n\n  # d\n4 5 6\n7 8 9";
  EXPECT_EQ(lineOfRow(text, 0), 2u);
  EXPECT_EQ(lineOfRow(text, 1), 5u);
  EXPECT_EQ(lineOfRow(text, 2), 6u);
  EXPECT_EQ(lineOfRow(text, 3), 0u);
}

// ---- flag values

std::string usageError(auto&& f) {
  try {
    f();
  } catch (const UsageError& e) {
    return e.what();
  }
  return {};
}

TEST(textFlags, ParsesQuaternionsInTheNamedOrder) {
  using A = std::array<double, 4>;
  EXPECT_EQ(parseQuaternion("--quat-wxyz", "-0.5,0.5,-0.5,0.5", QuatOrder::Wxyz),
            (A{-0.5, 0.5, -0.5, 0.5}));
  EXPECT_EQ(parseQuaternion("--quat-xyzw", "1, 2, 3, 4", QuatOrder::Xyzw), (A{4, 1, 2, 3}));
  EXPECT_EQ(parseQuaternion("--quat-wxyz", "0,0,0,1e-300", QuatOrder::Wxyz), (A{0, 0, 0, 1e-300}));
}

TEST(textFlags, RejectsBadQuaternions) {
  const auto q = [](const char* v) {
    return usageError([&] { parseQuaternion("--quat-wxyz", v, QuatOrder::Wxyz); });
  };
  EXPECT_EQ(q(""), "--quat-wxyz: empty value; expected 4 comma-separated numbers w,x,y,z");
  EXPECT_EQ(q("1,0,0"),
            "--quat-wxyz: expected 4 comma-separated numbers w,x,y,z, found 3 in '1,0,0'");
  EXPECT_EQ(q("1,0,0,0,0"),
            "--quat-wxyz: expected 4 comma-separated numbers w,x,y,z, found 5 in "
            "'1,0,0,0,0'");
  EXPECT_THAT(q("1,,0,0"), HasSubstr("--quat-wxyz: empty element 2"));
  EXPECT_EQ(q("1,0,0,x"), "--quat-wxyz: 'x' is not a number");
  EXPECT_EQ(q("1,0,0,1.5x"), "--quat-wxyz: '1.5x' is not a number");
  EXPECT_EQ(q("nan,0,0,1"), "--quat-wxyz: 'nan' is not a finite number");
  EXPECT_EQ(q("1,inf,0,1"), "--quat-wxyz: 'inf' is not a finite number");
  EXPECT_EQ(q("1e999,0,0,0"), "--quat-wxyz: '1e999' is out of double range");
  EXPECT_EQ(q("0,0,-0,0"), "--quat-wxyz: the zero quaternion is not a rotation");
}

TEST(textFlags, ParsesAxisAngles) {
  const auto deg = parseAxisAngle("--axis-angle-deg", "0,0,1,30", AngleUnit::Degrees);
  EXPECT_EQ(deg.axis, (std::array<double, 3>{0, 0, 1}));
  EXPECT_EQ(deg.angle, 30);
  EXPECT_DOUBLE_EQ(deg.radians, std::numbers::pi / 6);
  // Degrees are reduced modulo 360 (exactly) before they become radians.
  EXPECT_DOUBLE_EQ(parseAxisAngle("--axis-angle-deg", "0,0,1,-390", AngleUnit::Degrees).radians,
                   -std::numbers::pi / 6);
  EXPECT_EQ(parseAxisAngle("--axis-angle-rad", "1,1,0,-2.5", AngleUnit::Radians).radians, -2.5);
  // A zero axis is fine with a zero angle: the identity.
  EXPECT_EQ(parseAxisAngle("--axis-angle-rad", "0,0,0,0", AngleUnit::Radians).radians, 0);
}

TEST(textFlags, RejectsBadAxisAngles) {
  EXPECT_EQ(usageError([] { parseAxisAngle("--axis-angle-deg", "0,0,0,30", AngleUnit::Degrees); }),
            "--axis-angle-deg: a zero axis with a non-zero angle is not a rotation");
  EXPECT_EQ(usageError([] { parseAxisAngle("--axis-angle-rad", "0,0,1", AngleUnit::Radians); }),
            "--axis-angle-rad: expected 4 comma-separated numbers ax,ay,az,radians, found 3 in "
            "'0,0,1'");
  EXPECT_EQ(usageError([] { parseAxisAngle("--axis-angle-deg", "0,0,1,inf", AngleUnit::Degrees); }),
            "--axis-angle-deg: 'inf' is not a finite number");
}

TEST(textFlags, ParsesFloatLists) {
  EXPECT_EQ(parseFloatList("--t", "-0.5,1.5"), (std::vector<float>{-0.5f, 1.5f}));
  EXPECT_EQ(parseFloatList("--t", "0"), (std::vector<float>{0.0f}));
  EXPECT_EQ(parseFloatList("--t", " 0 , 0.25,1 "), (std::vector<float>{0, 0.25f, 1}));
  EXPECT_THAT(usageError([] { parseFloatList("--t", ""); }), HasSubstr("--t: empty value"));
  EXPECT_THAT(usageError([] { parseFloatList("--t", "0,,1"); }), HasSubstr("--t: empty element 2"));
  EXPECT_THAT(usageError([] { parseFloatList("--t", "0,1,"); }), HasSubstr("--t: empty element 3"));
  EXPECT_EQ(usageError([] { parseFloatList("--t", "0,half"); }), "--t: 'half' is not a number");
  EXPECT_EQ(usageError([] { parseFloatList("--t", "1e39"); }), "--t: '1e39' is out of float range");
  EXPECT_EQ(usageError([] { parseFloatList("--t", "nan"); }), "--t: 'nan' is not a finite number");
}

// ---- files

using textIo = vkrot::test::TempDirTest;
using vkrot::test::ioError;

TEST_F(textIo, ReadsAWholeFile) {
  const std::string text(3'000'000, 'x');
  write(path("in.xyz"), text);
  EXPECT_EQ(Input(path("in.xyz")).text(), text);
  EXPECT_EQ(Input(path("in.xyz")).name(), path("in.xyz"));
  write(path("empty.xyz"), "");
  EXPECT_EQ(Input(path("empty.xyz")).text(), "");
}

TEST_F(textIo, ReadErrorsNameTheFileAndTheReason) {
  const std::string missing = path("missing.xyz");
  EXPECT_EQ(ioError([&] { Input in(missing); }),
            "cannot read '" + missing + "': No such file or directory");
  EXPECT_EQ(ioError([&] { Input in(dir_.string()); }),
            "cannot read '" + dir_.string() + "': Is a directory");
  EXPECT_EQ(inputName("-"), "<stdin>");
  EXPECT_EQ(inputName(""), "<stdin>");
  EXPECT_EQ(inputName("a.xyz"), "a.xyz");
}

TEST_F(textIo, RowsReachTheOutputFileOnlyOnCommit) {
  const std::string target = path("out.xyz");
  {
    io::OutputFile out(target);
    RowWriter rows(out);
    rows.write("1 2 3\n");
    const float row[3] = {0.5f, -0.0f, 1e-45f};
    rows.writeRow(row);
    rows.flush();
    EXPECT_FALSE(std::filesystem::exists(target));
    out.commit();
    EXPECT_EQ(out.bytesWritten(), 19u);
  }
  EXPECT_EQ(contents(target), "1 2 3\n0.5 -0 1e-45\n");
  EXPECT_EQ(fileCount(), 1u);  // no temporary file left
}

TEST_F(textIo, RowsAreHandedOverInBlocksAndAllOnFlush) {
  // A sink that records the size of every write.
  struct Sizes : io::ByteSink {
    std::vector<std::size_t> writes;
    std::string text;
    void write(const std::byte* data, std::size_t size) override {
      writes.push_back(size);
      text.append(reinterpret_cast<const char*>(data), size);
    }
  } sink;
  RowWriter rows(sink);
  std::string expected;
  const float row[4] = {0.1f, -2.5f, 3e38f, 1.17549435e-38f};
  for (int i = 0; i < 100'000; ++i) {
    rows.writeRow(row);
    expected += "0.1 -2.5 3e+38 1.1754944e-38\n";
  }
  EXPECT_EQ(sink.writes.size(), 2u);  // 2.9 MB: two full blocks so far, the rest buffered
  rows.flush();
  EXPECT_EQ(sink.text, expected);
  for (std::size_t i = 0; i + 1 < sink.writes.size(); ++i) {
    // A block is full but for the worst case of one more row (each float at its longest).
    EXPECT_GT(sink.writes[i], (std::size_t{1} << 20) - 4 * (kMaxFloatChars + 1) - 1);
    EXPECT_LE(sink.writes[i], std::size_t{1} << 20);
  }
}

}  // namespace
}  // namespace vkrot::cli
