// vkrot_io's XYZ / CSV reader and writer: separators, extra columns and every other byte passed
// through, header lines, comments and blank lines in place, CRLF, chunk boundaries, pipes, format
// recognition, bad lines named by number, and XYZ written as PLY (expected bytes from
// support/ply_files.hpp, which encodes values itself).
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "io/ply.hpp"
#include "io/point_stream.hpp"
#include "io/xyz.hpp"
#include "support/io_helpers.hpp"
#include "support/ply_files.hpp"
#include "vkrot/error.hpp"

namespace {

using ::testing::HasSubstr;
using vkrot::Error;
using vkrot::io::Chunk;
using vkrot::test::convert;
using vkrot::test::errorOf;
using vkrot::test::kFile;
using vkrot::test::kPipe;
using vkrot::test::kTrickle;
using vkrot::test::PlyElem;
using vkrot::test::PlyFile;
using vkrot::test::readAll;

void quarterTurn(Chunk& chunk) {
  for (glm::dvec3& p : chunk.positions) p = glm::dvec3(-p.y, p.x, p.z);
}

TEST(XyzRead, SpacesTabsCommasAndExtraColumns) {
  const std::string text =
      "1 2 3\n"
      "  4\t5\t6\n"
      "7,8,9,0.5,extra text\n"
      "10 , 11 ,12 intensity=3\n"
      "-1.5e3 +2 .25\n";
  const auto r = readAll(text);
  ASSERT_EQ(r.positions.size(), 5u);
  EXPECT_EQ(r.positions[1], glm::dvec3(4, 5, 6));
  EXPECT_EQ(r.positions[2], glm::dvec3(7, 8, 9));
  EXPECT_EQ(r.positions[3], glm::dvec3(10, 11, 12));
  EXPECT_EQ(r.positions[4], glm::dvec3(-1500, 2, 0.25));
  // Unchanged: byte for byte. Rotated: only the numbers change; separators and the rest stay.
  EXPECT_EQ(convert(text), text);
  EXPECT_EQ(convert(text, {}, 2, quarterTurn),
            "-2 1 3\n"
            "  -5\t4\t6\n"
            "-8,7,9,0.5,extra text\n"
            "-11 , 10 ,12 intensity=3\n"
            "-2 -1500 .25\n");
}

TEST(XyzRead, HeaderCommentsBlankLinesAndCrlfPassThroughInPlace) {
  const std::string text =
      "# exported by a scanner\r\n"
      "\r\n"
      "x,y,z,intensity,time\r\n"
      "1,2,3,40,0.5\r\n"
      "# a comment between points\r\n"
      "   \r\n"
      "4,5,6,41,0.75\r\n";
  vkrot::io::MemorySource source(text);
  vkrot::io::XyzReader reader(source);
  EXPECT_EQ(reader.headerLine(), "x,y,z,intensity,time");
  EXPECT_THAT(reader.columns(), ::testing::ElementsAre("x", "y", "z", "intensity", "time"));
  EXPECT_THAT(reader.points().scalarNames, ::testing::ElementsAre("intensity", "time"));
  Chunk chunk;
  ASSERT_TRUE(reader.read(chunk, 100));
  ASSERT_EQ(chunk.size(), 2u);
  EXPECT_EQ(chunk.positions[1], glm::dvec3(4, 5, 6));
  std::vector<double> time;
  chunk.scalar("time", time);
  EXPECT_THAT(time, ::testing::ElementsAre(0.5, 0.75));
  EXPECT_THROW(chunk.scalar("x", time), Error);
  EXPECT_FALSE(reader.read(chunk, 100));
  EXPECT_EQ(convert(text, {}, 1, quarterTurn),
            "# exported by a scanner\r\n\r\nx,y,z,intensity,time\r\n-2,1,3,40,0.5\r\n"
            "# a comment between points\r\n   \r\n-5,4,6,41,0.75\r\n");
  const std::string cloudCompare = "//X Y Z Rf Gf Bf\n1 2 3 0.1 0.2 0.3\n";
  vkrot::io::MemorySource cc(cloudCompare);
  vkrot::io::XyzReader ccReader(cc);
  EXPECT_THAT(ccReader.columns(), ::testing::ElementsAre("X", "Y", "Z", "Rf", "Gf", "Bf"));
  EXPECT_EQ(readAll(cloudCompare).positions.at(0), glm::dvec3(1, 2, 3));
}

TEST(XyzRead, NoFinalNewlineAndOnlyComments) {
  EXPECT_EQ(convert("1 2 3\n4 5 6", {}, 10, quarterTurn), "-2 1 3\n-5 4 6");
  const auto r = readAll("# nothing but a comment\n\n");
  EXPECT_TRUE(r.positions.empty());
  EXPECT_EQ(convert("# nothing but a comment\n\n"), "# nothing but a comment\n\n");
}

TEST(XyzWrite, ChangedValuesRoundTripAsDoubleOrFloat) {
  const std::string text = "0.1 0.2 0.3 rest\n";
  auto third = [](Chunk& c) { for (auto& p : c.positions) p /= 3.0; };
  const std::string asDouble = convert(text, {}, 10, third);
  double x = 0, y = 0, z = 0;
  ASSERT_EQ(std::sscanf(asDouble.c_str(), "%lf %lf %lf", &x, &y, &z), 3);
  EXPECT_EQ(x, 0.1 / 3.0);
  EXPECT_EQ(y, 0.2 / 3.0);
  EXPECT_EQ(z, 0.3 / 3.0);
  EXPECT_THAT(asDouble, ::testing::EndsWith(" rest\n"));
  vkrot::io::WriteOptions options;
  options.xyzTextType = vkrot::io::ScalarType::Float32;
  const std::string asFloat = convert(text, options, 10, third);
  float fx = 0, fy = 0, fz = 0;
  ASSERT_EQ(std::sscanf(asFloat.c_str(), "%f %f %f", &fx, &fy, &fz), 3);
  EXPECT_EQ(fx, static_cast<float>(0.1 / 3.0));
  EXPECT_EQ(fz, static_cast<float>(0.3 / 3.0));
  EXPECT_LT(asFloat.size(), asDouble.size());  // float text is shorter (at most 9 digits)
}

TEST(XyzChunks, SizesAndOrderAtEveryBoundary) {
  for (std::size_t count : {0, 1, 1000, 10001}) {
    std::string text = "x y z id\n";
    for (std::size_t i = 0; i < count; ++i) {
      text += std::to_string(i) + " " + std::to_string(i) + ".5 -1 " + std::to_string(i) + "\n";
      if (i % 100 == 0) text += "# mark\n";
    }
    for (std::size_t n : {1, 7, 1000}) {
      SCOPED_TRACE(std::to_string(count) + " points, chunks of " + std::to_string(n));
      const auto feed = n == 7 ? kTrickle : kFile;
      const auto r = readAll(text, n, feed);
      ASSERT_EQ(r.positions.size(), count);
      std::size_t seen = 0;
      for (std::size_t k = 0; k < r.chunkSizes.size(); ++k) {
        // Every chunk is full except the last (which may hold only trailing lines).
        if (seen + r.chunkSizes[k] < count) {
          EXPECT_EQ(r.chunkSizes[k], n);
        }
        seen += r.chunkSizes[k];
      }
      for (std::size_t i = 0; i < count; i += 101) {
        EXPECT_EQ(r.positions[i], glm::dvec3(i, i + 0.5, -1));
      }
      EXPECT_EQ(convert(text, {}, n, {}, feed), text);
    }
  }
}

TEST(XyzPipe, TrickledInputGivesTheSameResult) {
  std::string text;
  for (int i = 0; i < 500; ++i) text += std::to_string(i * 0.25) + "\t1\t2\tcolumn " + std::to_string(i) + "\n";
  const std::string expected = convert(text, {}, 64, quarterTurn, kFile);
  EXPECT_EQ(convert(text, {}, 64, quarterTurn, kTrickle), expected);
  EXPECT_EQ(convert(text, {}, 64, quarterTurn, kPipe), expected);
}

TEST(XyzFormat, RecognisedFromContent) {
  vkrot::io::MemorySource ply("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
                              "property float y\nproperty float z\nend_header\n");
  EXPECT_EQ(vkrot::io::openReader(ply)->format(), vkrot::io::FileFormat::Ply);
  vkrot::io::MemorySource xyz("1 2 3\n");
  EXPECT_EQ(vkrot::io::openReader(xyz)->format(), vkrot::io::FileFormat::Xyz);
  vkrot::io::MemorySource plyish("plywood 1 2\n3 4 5\n");  // a header line, not PLY
  auto reader = vkrot::io::openReader(plyish);
  EXPECT_EQ(reader->format(), vkrot::io::FileFormat::Xyz);
}

TEST(XyzErrors, BadLinesAreNamed) {
  EXPECT_THAT(errorOf("1 2 3\n4 5\n"), HasSubstr("test.ply: line 2: expected three numbers x y z, found 2: \"4 5\""));
  EXPECT_THAT(errorOf("x y z\n1 2 3\n4 five 6\n"), HasSubstr("line 3: y is \"five\", not a number"));
  EXPECT_THAT(errorOf("1 2 3\nx y z\n"), HasSubstr("line 2: x is \"x\", not a number"));
  EXPECT_THAT(errorOf("1 2 nan\n"), HasSubstr("line 1: z is \"nan\": coordinates must be finite"));
  EXPECT_THAT(errorOf("# c\n1 -inf 2\n"), HasSubstr("line 2: y is \"-inf\": coordinates must be finite"));
  EXPECT_THAT(errorOf("1 2 3abc\n"), HasSubstr("line 1: z is \"3abc\", not a number"));
  EXPECT_THAT(errorOf("1 2 1e999\n"), HasSubstr("line 1: z is \"1e999\", out of range for double"));
  EXPECT_THAT(errorOf("", kPipe), HasSubstr("empty input"));
  vkrot::io::MemorySource empty(std::string_view{});
  EXPECT_THAT([&] { vkrot::io::XyzReader r(empty); }, ::testing::ThrowsMessage<Error>(HasSubstr("empty input")));
  // A named column that is missing on a line.
  vkrot::io::MemorySource source("x y z t\n1 2 3 4\n5 6 7\n");
  vkrot::io::XyzReader reader(source);
  Chunk chunk;
  ASSERT_TRUE(reader.read(chunk, 10));
  std::vector<double> t;
  EXPECT_THAT([&] { chunk.scalar("t", t); }, ::testing::ThrowsMessage<Error>(HasSubstr("line 3: column \"t\" is missing")));
}

// ---- XYZ written as PLY

using vkrot::io::PlyFormat;

// XYZ text with a header naming two columns after x, y, z, an unnamed column on one line,
// comments, blank lines and CRLF, all of whose coordinates are float32 text.
const std::string kNamedColumns =
    "# scanner export\n"
    "x y z intensity t\n"
    "1 2 3 0.5 100 unnamed\n"
    "\n"
    "-4.25,0.125,8,7,101.000001\r\n"
    "# between points\n"
    "0.1\t0.2\t0.3\t-1\t1e-300\n";

// The PLY file the writer should make of kNamedColumns after quarterTurn, built by the tests'
// own encoder: x y z in `xyzType`, then the two named columns as double.
PlyFile expectedPly(const std::string& format, const char* xyzType,
                    const std::vector<std::vector<double>>& xyz) {
  PlyFile f;
  f.format = format;
  f.comments = {"comment written by vkrot from the XYZ file test.ply"};
  PlyElem v{"vertex",
            {{xyzType, "x"}, {xyzType, "y"}, {xyzType, "z"}, {"double", "intensity"},
             {"double", "t"}},
            {}};
  const double columns[][2] = {{0.5, 100}, {7, 101.000001}, {-1, 1e-300}};
  for (std::size_t i = 0; i < xyz.size(); ++i) {
    v.rows.push_back({xyz[i][0], xyz[i][1], xyz[i][2], columns[i][0], columns[i][1]});
  }
  f.elements = {v};
  return f;
}

TEST(XyzToPly, BinaryBytesAsTheTestsEncoderWritesThem) {
  // quarterTurn of each point: (-y, x, z).
  const std::vector<std::vector<double>> turned = {{-2, 1, 3}, {-0.125, -4.25, 8}, {-0.2, 0.1, 0.3}};
  for (const PlyFormat format : {PlyFormat::BinaryLittleEndian, PlyFormat::BinaryBigEndian}) {
    const std::string name(vkrot::io::plyFormatName(format));
    for (std::size_t n : {1, 2, 1000}) {
      for (const auto feed : {kFile, kTrickle}) {
        SCOPED_TRACE(name + ", chunks of " + std::to_string(n));
        const std::string out =
            convert(kNamedColumns, {.plyFormat = format}, n, quarterTurn, feed);
        EXPECT_EQ(out, vkrot::test::plyText(expectedPly(name, "float", turned)));
      }
    }
  }
}

TEST(XyzToPly, OneCoordinateThatIsNotFloatTextMakesEveryCoordinateDouble) {
  std::string text = kNamedColumns;
  text.replace(text.find("0.125"), 5, "0.1250000001");
  const std::vector<std::vector<double>> turned = {
      {-2, 1, 3}, {-0.1250000001, -4.25, 8}, {-0.2, 0.1, 0.3}};
  const std::string out = convert(text, {.plyFormat = PlyFormat::BinaryBigEndian}, 2, quarterTurn);
  EXPECT_EQ(out, vkrot::test::plyText(expectedPly("binary_big_endian", "double", turned)));
  // A new value beyond float range also needs double.
  auto huge = [](Chunk& c) { for (auto& p : c.positions) p *= 1e300; };
  const auto big = readAll(convert("1 2 3\n", {.plyFormat = PlyFormat::Ascii}, 10, huge));
  ASSERT_EQ(big.positions.size(), 1u);
  EXPECT_EQ(big.positions[0], glm::dvec3(1e300, 2e300, 3e300));
}

TEST(XyzToPly, AsciiValueForValue) {
  const std::string out = convert(kNamedColumns, {.plyFormat = PlyFormat::Ascii}, 2, quarterTurn);
  const std::string header = vkrot::test::plyHeader(expectedPly("ascii", "float", {}));
  // The header's count is the point count, known only at the end.
  std::string withCount = header;
  withCount.replace(withCount.find("vertex 0"), 8, "vertex 3");
  ASSERT_EQ(out.substr(0, withCount.size()), withCount);
  // Shortest text of each value: float for x y z, double for the columns.
  EXPECT_EQ(out.substr(withCount.size()),
            "-2 1 3 0.5 100\n-0.125 -4.25 8 7 101.000001\n-0.2 0.1 0.3 -1 1e-300\n");
}

TEST(XyzToPly, NoHeaderNoColumnsAndNoPoints) {
  const auto out = convert("1 2 3 4 5\n", {.plyFormat = PlyFormat::Ascii});
  EXPECT_EQ(out, "ply\nformat ascii 1.0\ncomment written by vkrot from the XYZ file test.ply\n"
                 "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                 "end_header\n1 2 3\n");
  const auto none = convert("# nothing\n", {.plyFormat = PlyFormat::BinaryLittleEndian});
  EXPECT_THAT(none, HasSubstr("element vertex 0\n"));
  EXPECT_THAT(none, ::testing::EndsWith("end_header\n"));
}

TEST(XyzToPly, BadColumnsAndSpoolDirectoryAreNamed) {
  const vkrot::io::WriteOptions ply{.plyFormat = PlyFormat::BinaryLittleEndian};
  auto errorWith = [&](const std::string& text, const vkrot::io::WriteOptions& options,
                       Error::Kind kind) -> std::string {
    try {
      convert(text, options, 2);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), kind) << e.what();
      return e.what();
    }
    ADD_FAILURE() << "no error";
    return {};
  };
  EXPECT_EQ(errorWith("x y z i\n1 2 3 4\n1 2 3 4\n5 6 7 four\n", ply, Error::Kind::Input),
            "test.ply: line 4: column \"i\" is \"four\", not a number");
  EXPECT_EQ(errorWith("x y z i\n1 2 3 4\n5 6 7\n", ply, Error::Kind::Input),
            "test.ply: line 3: column \"i\" is missing");
  EXPECT_THAT(errorWith("a b c x\n1 2 3 4\n", ply, Error::Kind::Input),
              HasSubstr("test.ply: the header line's column 4, \"x\", repeats a PLY property name"));
  EXPECT_THAT(errorWith("x y z i i\n1 2 3 4 5\n", ply, Error::Kind::Input),
              HasSubstr("column 5, \"i\", repeats"));
  vkrot::io::WriteOptions nowhere = ply;
  nowhere.spoolDirectory = "/nonexistent/vkrot-spool";
  EXPECT_EQ(errorWith("1 2 3\n", nowhere, Error::Kind::Io),
            "cannot create a temporary file in /nonexistent/vkrot-spool: No such file or directory");
}

}  // namespace
