// vkrot_io against inputs that used to give wrong or lost points without an error: a UTF-8
// byte-order mark, a corrupt first XYZ row taken for a header, lone CR line ends; and the PLY
// header's version, the unknown words of old exporters, integer positions.
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "io/ply.hpp"
#include "io/point_stream.hpp"
#include "io/xyz.hpp"
#include "support/io_helpers.hpp"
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
using vkrot::test::readAll;

constexpr vkrot::test::Feed kFeeds[] = {kFile, kPipe, kTrickle};

void quarterTurn(Chunk& chunk) {
  for (glm::dvec3& p : chunk.positions) p = glm::dvec3(-p.y, p.x, p.z);
}

std::vector<glm::dvec3> points(std::initializer_list<glm::dvec3> p) { return p; }

// ---- XYZ: the first line

TEST(XyzFirstLine, ByteOrderMarkIsSkippedAndKept) {
  const std::string bom = "\xEF\xBB\xBF";
  for (const auto feed : kFeeds) {
    EXPECT_EQ(readAll(bom + "1 2 3\n4 5 6\n", 1000, feed).positions,
              points({{1, 2, 3}, {4, 5, 6}}));
    // The point is transformed, and the mark written back where it was.
    EXPECT_EQ(convert(bom + "1 2 3\n", {}, 1000, quarterTurn, feed), bom + "-2 1 3\n");
    // Before a header line, the header still names the columns.
    const std::string text = bom + "x y z t\n1 2 3 4\n";  // MemorySource does not copy it
    vkrot::io::MemorySource source(text, feed.sizeKnown, feed.maxRead);
    vkrot::io::XyzReader reader(source);
    EXPECT_EQ(reader.headerLine(), "x y z t");
    EXPECT_EQ(readAll(bom + "x y z t\n1 2 3 4\n", 1000, feed).positions, points({{1, 2, 3}}));
  }
  // A mark alone, or before a blank line, is no point and no error.
  EXPECT_TRUE(readAll(bom).positions.empty());
  EXPECT_EQ(convert(bom + "\n"), bom + "\n");
}

TEST(XyzFirstLine, CorruptFirstRowIsAnErrorNotAHeader) {
  for (const char* row : {"1e 2 3", ". 2 3", "0x1p0 2 3", "1;2;3", "1_000 2 3"}) {
    for (const std::string& prefix : {std::string(), std::string("# comment\n\n")}) {
      const std::string line = prefix.empty() ? "line 1: " : "line 3: ";
      EXPECT_THAT(errorOf(prefix + row + "\n4 5 6\n"), HasSubstr("test.ply: " + line))
          << row;
    }
    // The same text on a later line, as before.
    EXPECT_THAT(errorOf(std::string("4 5 6\n") + row + "\n"), HasSubstr("line 2: ")) << row;
  }
  // A header is a first line with no number at all.
  EXPECT_EQ(readAll("x,y,z,intensity\n1 2 3 4\n").positions, points({{1, 2, 3}}));
  EXPECT_EQ(readAll("//X Y Z Rf Gf Bf\n1 2 3 4 5 6\n").positions, points({{1, 2, 3}}));
  EXPECT_THAT(errorOf("x y z 2\n1 2 3 4\n"), HasSubstr("line 1: x is \"x\", not a number"));
}

TEST(XyzLineEnds, LoneCrEndsALine) {
  for (const auto feed : kFeeds) {
    EXPECT_EQ(readAll("1 2 3\r4 5 6\r", 1000, feed).positions, points({{1, 2, 3}, {4, 5, 6}}));
    EXPECT_EQ(readAll("1 2 3\r4 5 6", 1000, feed).positions, points({{1, 2, 3}, {4, 5, 6}}));
    // Mixed with LF and CRLF: each "\r\n" is one line end.
    EXPECT_EQ(readAll("1 2 3\r\n4 5 6\r7 8 9\n10 11 12", 1000, feed).positions,
              points({{1, 2, 3}, {4, 5, 6}, {7, 8, 9}, {10, 11, 12}}));
    // Every byte passes through, with each point transformed.
    EXPECT_EQ(convert("x y z\r1 2 3\r# c\r4 5 6\r", {}, 1, quarterTurn, feed),
              "x y z\r-2 1 3\r# c\r-5 4 6\r");
  }
  // Lines are numbered by lone CRs too, in errors and in Chunk::where.
  EXPECT_THAT(errorOf("1 2 3\r4 5\r"), HasSubstr("line 2: expected three numbers"));
  EXPECT_THAT(errorOf("1 2 3\r\n4 5 6\r7 x 9\r"), HasSubstr("line 3: y is \"x\""));
  vkrot::io::MemorySource source("x y z t\r1 2 3 4\r5 6 7\r");
  vkrot::io::XyzReader reader(source);
  EXPECT_EQ(reader.columns(), (std::vector<std::string>{"x", "y", "z", "t"}));
  Chunk chunk;
  ASSERT_TRUE(reader.read(chunk, 10));
  ASSERT_EQ(chunk.size(), 2u);
  EXPECT_EQ(chunk.where(1), "line 3");
  std::vector<double> t;
  EXPECT_THAT([&] { chunk.scalar("t", t); },
              ::testing::ThrowsMessage<Error>(HasSubstr("line 3: column \"t\" is missing")));
}

// ---- PLY headers

const std::string kBody =
    "element vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n";

TEST(PlyHeaderVersion, Only1Point0IsAccepted) {
  EXPECT_EQ(readAll("ply\nformat ascii 1.0\n" + kBody).positions, points({{1, 2, 3}}));
  for (const char* version : {"2.0", "1.1", "1", "1.00", "x"}) {
    EXPECT_THAT(errorOf("ply\nformat ascii " + std::string(version) + "\n" + kBody),
                HasSubstr("test.ply: line 2: PLY version \"" + std::string(version) +
                          "\" is not supported: only 1.0"));
  }
}

TEST(PlyHeaderOldExporters, AnUnknownLineBeforeTheFirstElementBecomesAComment) {
  const std::string blender = "Created by Blender3D 247 - www.blender.org, source file: 'a.blend'";
  const std::string text = "ply\nformat ascii 1.0\ncomment c\n" + blender + "\n" + kBody;
  vkrot::io::MemorySource source(text, true, 0, "old.ply");
  vkrot::io::PlyReader reader(source);
  ASSERT_EQ(reader.warnings().size(), 1u);
  EXPECT_THAT(reader.warnings()[0], HasSubstr("old.ply: line 4: unknown header line \"Created by"));
  EXPECT_THAT(reader.warnings()[0], HasSubstr("kept as a comment"));
  ASSERT_EQ(reader.header().comments.size(), 2u);
  EXPECT_EQ(reader.header().comments[1].line, "comment " + blender);
  // Written back as a comment line in its place.
  EXPECT_EQ(convert(text), "ply\nformat ascii 1.0\ncomment c\ncomment " + blender + "\n" + kBody);
  // Anywhere else, an unknown word is an error.
  EXPECT_THAT(errorOf("ply\nformat ascii 1.0\nelement vertex 1\nfoo bar\nproperty float x\n"
                      "property float y\nproperty float z\nend_header\n1 2 3\n"),
              HasSubstr("line 4: unknown header keyword \"foo\""));
  EXPECT_THAT(errorOf("ply\nfoo bar\nformat ascii 1.0\n" + kBody),
              HasSubstr("line 2: unknown header keyword \"foo\" before the format line"));
}

}  // namespace
