// vkrot_io's PLY reader and writer: every scalar type under both spellings in every encoding,
// byte-exact passthrough of untouched properties and other elements, the header shapes of five
// common writers, chunk boundaries, conversion between encodings, pipes, and bad input with the
// line or byte offset in the message. Expected bytes come from support/ply_files.hpp, which
// encodes values itself.
#include <unistd.h>

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <streambuf>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "io/ply.hpp"
#include "io/point_stream.hpp"
#include "support/io_helpers.hpp"
#include "support/ply_files.hpp"
#include "support/ply_shapes.hpp"
#include "vkrot/error.hpp"

namespace {

using ::testing::HasSubstr;
using vkrot::Error;
using vkrot::io::Chunk;
using vkrot::io::PlyFormat;
using vkrot::io::ScalarType;
using vkrot::test::convert;
using vkrot::test::errorOf;
using vkrot::test::kFile;
using vkrot::test::kPipe;
using vkrot::test::kTrickle;
using vkrot::test::PlyElem;
using vkrot::test::PlyFile;
using vkrot::test::PlyProp;
using vkrot::test::readAll;

const char* const kFormats[] = {"ascii", "binary_little_endian", "binary_big_endian"};

PlyFormat formatOf(const std::string& name) {
  if (name == "ascii") return PlyFormat::Ascii;
  if (name == "binary_big_endian") return PlyFormat::BinaryBigEndian;
  return PlyFormat::BinaryLittleEndian;
}

// 90 degrees about z, exact in any precision.
void quarterTurn(Chunk& chunk) {
  for (glm::dvec3& p : chunk.positions) p = glm::dvec3(-p.y, p.x, p.z);
  for (glm::dvec3& n : chunk.normals) n = glm::dvec3(-n.y, n.x, n.z);
}

struct TypeCase {
  const char* classic;
  const char* sized;
  ScalarType type;
  std::vector<double> values;  // extremes and an ordinary value
};

std::vector<TypeCase> typeCases() {
  return {
      {"char", "int8", ScalarType::Int8, {-128, 127, -5}},
      {"uchar", "uint8", ScalarType::UInt8, {0, 255, 7}},
      {"short", "int16", ScalarType::Int16, {-32768, 32767, 300}},
      {"ushort", "uint16", ScalarType::UInt16, {0, 65535, 4000}},
      {"int", "int32", ScalarType::Int32, {-2147483648.0, 2147483647.0, -70000}},
      {"uint", "uint32", ScalarType::UInt32, {0, 4294967295.0, 123456789}},
      {"float", "float32", ScalarType::Float32, {-FLT_MAX, static_cast<double>(0.1f), 0x1p-149}},
      {"double", "float64", ScalarType::Float64, {-DBL_MAX, 0.1, 0x1p-1074}},
  };
}

// A vertex element with float x, y, z and one property of every type.
PlyFile everyTypeFile(const std::string& format, bool sized) {
  PlyFile f;
  f.format = format;
  PlyElem v{"vertex", {{"float", "x"}, {"float32", "y"}, {"float", "z"}}, {}};
  const auto cases = typeCases();
  for (const TypeCase& c : cases) v.props.push_back({sized ? c.sized : c.classic, std::string("p_") + c.classic});
  for (int r = 0; r < 3; ++r) {
    std::vector<double> row{r + 0.5, -0.25 * r, 1024.0 + r};
    for (const TypeCase& c : cases) row.push_back(c.values[r]);
    v.rows.push_back(row);
  }
  f.elements.push_back(v);
  return f;
}

TEST(PlyTypes, EveryScalarTypeUnderBothSpellingsInEveryFormat) {
  for (const char* format : kFormats) {
    for (bool sized : {false, true}) {
      SCOPED_TRACE(std::string(format) + (sized ? " sized names" : " classic names"));
      const PlyFile f = everyTypeFile(format, sized);
      const std::string text = vkrot::test::plyText(f);
      vkrot::io::MemorySource source(text);
      vkrot::io::PlyReader reader(source);
      EXPECT_EQ(reader.header().format, formatOf(format));
      const auto cases = typeCases();
      const vkrot::io::PlyElement& e = reader.header().elements.at(0);
      ASSERT_EQ(e.properties.size(), 3 + cases.size());
      for (std::size_t i = 0; i < cases.size(); ++i) {
        EXPECT_EQ(e.properties[3 + i].type, cases[i].type);
        EXPECT_EQ(e.properties[3 + i].typeName, sized ? cases[i].sized : cases[i].classic);
      }
      EXPECT_EQ(reader.points().positionTypes[1], ScalarType::Float32);
      EXPECT_EQ(reader.points().count, 3u);
      Chunk chunk;
      ASSERT_TRUE(reader.read(chunk, 100));
      ASSERT_EQ(chunk.size(), 3u);
      for (int r = 0; r < 3; ++r) {
        EXPECT_EQ(chunk.positions[r], glm::dvec3(r + 0.5, -0.25 * r, 1024.0 + r));
      }
      std::vector<double> values;
      for (const TypeCase& c : cases) {
        chunk.scalar(std::string("p_") + c.classic, values);
        for (int r = 0; r < 3; ++r) {
          const double expected = c.type == ScalarType::Float32
                                      ? static_cast<double>(static_cast<float>(c.values[r]))
                                      : c.values[r];
          EXPECT_EQ(values[r], expected) << c.classic << " row " << r;
        }
      }
      EXPECT_FALSE(reader.read(chunk, 100));
      // Unchanged, the file is written back byte for byte.
      EXPECT_EQ(convert(text), text);
    }
  }
}

TEST(PlyConvert, EveryEncodingToEveryOtherValueForValue) {
  for (const char* from : kFormats) {
    for (const char* to : kFormats) {
      SCOPED_TRACE(std::string(from) + " -> " + to);
      const std::string input = vkrot::test::plyText(everyTypeFile(from, false));
      const std::string output = convert(input, {.plyFormat = formatOf(to)});
      if (std::string(to) != "ascii") {
        // Binary output is fully determined by the values: compare with the test's own encoding.
        EXPECT_EQ(output, vkrot::test::plyText(everyTypeFile(to, false)));
        continue;
      }
      // Ascii output: reading it back gives every value exactly, floats in shortest form.
      vkrot::io::MemorySource source(output);
      vkrot::io::PlyReader reader(source);
      EXPECT_EQ(reader.header().format, PlyFormat::Ascii);
      Chunk chunk;
      ASSERT_TRUE(reader.read(chunk, 10));
      std::vector<double> values;
      for (const TypeCase& c : typeCases()) {
        chunk.scalar(std::string("p_") + c.classic, values);
        for (int r = 0; r < 3; ++r) {
          const double expected = c.type == ScalarType::Float32
                                      ? static_cast<double>(static_cast<float>(c.values[r]))
                                      : c.values[r];
          EXPECT_EQ(values[r], expected) << c.classic;
        }
      }
      if (std::string(from) != "ascii") {
        // Row 1 holds float 0.1f and double 0.1; row 2 the smallest denormals.
        EXPECT_THAT(output, HasSubstr(" 4294967295 0.1 0.1\n"));
        EXPECT_THAT(output, HasSubstr(" 1e-45 5e-324\n"));
      }
    }
  }
}

TEST(PlyTypes, ListsOfEveryCountAndItemTypeInEveryEncoding) {
  const auto cases = typeCases();
  for (const TypeCase& count : cases) {
    if (count.type == ScalarType::Float32 || count.type == ScalarType::Float64) continue;
    for (const TypeCase& item : cases) {
      PlyFile f;
      f.elements.push_back({"vertex", {{"float", "x"}, {"float", "y"}, {"float", "z"}}, {{1, 2, 3}}});
      f.elements.push_back({"lists",
                            {{item.sized, "values", count.classic}, {"uchar", "after"}},
                            {{3, item.values[0], item.values[1], item.values[2], 9},
                             {0, 10},
                             {1, item.values[2], 11}}});
      for (const char* from : kFormats) {
        for (const char* to : kFormats) {
          SCOPED_TRACE(std::string("list ") + count.classic + " " + item.sized + ": " + from +
                       " -> " + to);
          f.format = from;
          const std::string input = vkrot::test::plyText(f);
          const std::string output = convert(input, {.plyFormat = formatOf(to)});
          // Through any encoding and back to little-endian binary, the bytes are the test's own.
          f.format = "binary_little_endian";
          EXPECT_EQ(convert(output, {.plyFormat = PlyFormat::BinaryLittleEndian}),
                    vkrot::test::plyText(f));
          if (std::string(to) != "ascii") {
            f.format = to;
            EXPECT_EQ(output, vkrot::test::plyText(f));
          }
        }
      }
    }
  }
}

// Vertices between a "material" element and faces and edges: every element kept.
PlyFile meshFile(const std::string& format, bool rotated) {
  PlyFile f;
  f.format = format;
  f.comments = {"comment a test mesh", "obj_info made by hand"};
  f.elements.push_back({"material",
                        {{"char", "tags", "uchar"}, {"float", "shininess"}},
                        {{2, -3, 4, 0.5}, {0, 8.25}}});
  PlyElem v{"vertex",
            {{"float", "x"}, {"float", "y"}, {"float", "z"}, {"float", "nx"}, {"float", "ny"},
             {"float", "nz"}, {"uchar", "red"}, {"uchar", "green"}, {"uchar", "blue"},
             {"double", "time"}},
            {}};
  for (int i = 0; i < 4; ++i) {
    const double x = 1.25 + i, y = -2.5 * (i + 1), z = 0.75 * i;
    const double nx = 0.5, ny = -0.25 * (i + 1), nz = 0.125;
    std::vector<double> row = rotated ? std::vector<double>{-y, x, z, -ny, nx, nz}
                                      : std::vector<double>{x, y, z, nx, ny, nz};
    for (double c : {10.0 * i, 200.0, 255.0, 1234.5 + i / 8.0}) row.push_back(c);
    v.rows.push_back(row);
  }
  f.elements.push_back(v);
  f.elements.push_back({"face",
                        {{"int", "vertex_indices", "uchar"}},
                        {{3, 0, 1, 2}, {4, 0, 1, 2, 3}, {0}}});
  f.elements.push_back({"edge", {{"int", "vertex1"}, {"int", "vertex2"}}, {{0, 1}, {2, 3}}});
  return f;
}

TEST(PlyPassthrough, ChangedPositionsAndNormalsEverythingElseByteForByte) {
  for (const char* format : kFormats) {
    SCOPED_TRACE(format);
    const std::string input = vkrot::test::plyText(meshFile(format, false));
    const std::string expected = vkrot::test::plyText(meshFile(format, true));
    const std::string expectedHeader = vkrot::test::plyHeader(meshFile(format, true));
    for (std::size_t n : {1, 3, 1000}) {
      const std::string output = convert(input, {}, n, quarterTurn);
      EXPECT_EQ(output.substr(0, expectedHeader.size()), expectedHeader);
      EXPECT_EQ(output, expected) << "chunk size " << n;
    }
    const vkrot::test::ReadPoints r = readAll(input);
    EXPECT_EQ(r.chunks, 4u);  // material, vertex, face, edge
  }
}

TEST(PlyPassthrough, ConvertingAMeshKeepsEveryElementValueForValue) {
  for (const char* from : kFormats) {
    for (const char* to : kFormats) {
      SCOPED_TRACE(std::string(from) + " -> " + to);
      const std::string input = vkrot::test::plyText(meshFile(from, false));
      const std::string output = convert(input, {.plyFormat = formatOf(to)}, 2, quarterTurn);
      // The mesh's values are short binary fractions, printed alike by %g and shortest form.
      EXPECT_EQ(output, vkrot::test::plyText(meshFile(to, true)));
    }
  }
}

TEST(PlyPassthrough, RawRecordBytesAndNamedScalars) {
  const std::string input = vkrot::test::plyText(meshFile("binary_big_endian", false));
  vkrot::io::MemorySource source(input);
  vkrot::io::PlyReader reader(source);
  EXPECT_TRUE(reader.points().hasNormals);
  EXPECT_THAT(reader.points().scalarNames,
              ::testing::ElementsAre("nx", "ny", "nz", "red", "green", "blue", "time"));
  Chunk chunk;
  ASSERT_TRUE(reader.read(chunk, 10));  // material
  EXPECT_EQ(chunk.element(), 0u);
  EXPECT_FALSE(chunk.hasPositions());
  // A record with a list: count (uchar 2), items (char -3, 4), float 0.5 — in host order.
  const auto rec = chunk.record(0);
  ASSERT_EQ(rec.size(), 1u + 2u + 4u);
  EXPECT_EQ(static_cast<int>(rec[0]), 2);
  EXPECT_EQ(static_cast<std::int8_t>(rec[1]), -3);
  float shininess = 0;
  std::memcpy(&shininess, rec.data() + 3, 4);
  EXPECT_EQ(shininess, 0.5f);
  ASSERT_TRUE(reader.read(chunk, 10));  // vertex
  EXPECT_EQ(chunk.element(), 1u);
  ASSERT_EQ(chunk.records().size(), 4u * (6 * 4 + 3 + 8));
  std::vector<double> time;
  chunk.scalar("time", time);
  EXPECT_THAT(time, ::testing::ElementsAre(1234.5, 1234.625, 1234.75, 1234.875));
  EXPECT_EQ(chunk.normals[1], glm::dvec3(0.5, -0.5, 0.125));
  EXPECT_THROW(chunk.scalar("missing", time), Error);
  ASSERT_TRUE(reader.read(chunk, 10));  // face
  EXPECT_THROW(chunk.scalar("vertex_indices", time), Error);  // a list
}

// --- Header shapes of common writers (property order, spellings, comments, extra elements), from
// support/ply_shapes.hpp.

TEST(PlyWriters, BlenderMeshWithUvColoursAndFaces) {
  const PlyFile f = vkrot::test::blenderMesh();
  const std::string text = vkrot::test::plyText(f);
  const auto r = readAll(text);
  ASSERT_EQ(r.positions.size(), 4u);
  EXPECT_EQ(r.positions[3], glm::dvec3(3, 2, -3));
  EXPECT_EQ(r.normals[0], glm::dvec3(0, 0, 1));
  EXPECT_EQ(convert(text), text);
  PlyFile turned = f;
  for (auto& row : turned.elements[0].rows) {
    row = {-row[1], row[0], row[2], -row[4], row[3], row[5], row[6], row[7], row[8], row[9],
           row[10], row[11]};
  }
  EXPECT_EQ(convert(text, {}, 3, quarterTurn), vkrot::test::plyText(turned));
}

TEST(PlyWriters, MeshLabVcgAsciiWithTrailingSpaces) {
  // VCG's ascii writer ends every value, the last included, with a space.
  const std::string text =
      "ply\n"
      "format ascii 1.0\n"
      "comment VCGLIB generated\n"
      "element vertex 3\n"
      "property float x\n"
      "property float y\n"
      "property float z\n"
      "property float nx\n"
      "property float ny\n"
      "property float nz\n"
      "property uchar red\n"
      "property uchar green\n"
      "property uchar blue\n"
      "property uchar alpha\n"
      "element face 1\n"
      "property list uchar int vertex_indices\n"
      "end_header\n"
      "0.5 1 -2 0 1 0 255 0 0 255 \n"
      "1.5 1 -2 0 1 0 0 255 0 255 \n"
      "2.5 1 -2 0 1 0 0 0 255 255 \n"
      "3 0 1 2 \n";
  EXPECT_EQ(vkrot::test::plyText(vkrot::test::meshlabVcgMesh()), text);  // the shared shape
  const auto r = readAll(text);
  ASSERT_EQ(r.positions.size(), 3u);
  EXPECT_EQ(r.positions[2], glm::dvec3(2.5, 1, -2));
  // Written back with single separators, every value's text unchanged.
  const std::string out = convert(text, {}, 2, quarterTurn);
  EXPECT_THAT(out, HasSubstr("comment VCGLIB generated\n"));
  EXPECT_THAT(out, HasSubstr("end_header\n-1 0.5 -2 -1 0 0 255 0 0 255\n-1 1.5 -2 -1 0 0 0 255 0 255\n"
                             "-1 2.5 -2 -1 0 0 0 0 255 255\n3 0 1 2\n"));
}

TEST(PlyWriters, PclPointNormalWithEmptyFaceAndCameraElement) {
  for (const char* format : {"binary_little_endian", "ascii"}) {
    const std::string text = vkrot::test::plyText(vkrot::test::pclPointNormal(format));
    EXPECT_THAT(text, HasSubstr("element face 0\nelement camera 1\n"));
    const auto r = readAll(text);
    EXPECT_EQ(r.positions.size(), 5u);
    EXPECT_EQ(r.normals[4], glm::dvec3(0.5, 128, 0.5));
    EXPECT_EQ(convert(text), text);
  }
}

TEST(PlyWriters, Open3dDoublePositionsAndNormals) {
  const std::string text = vkrot::test::plyText(vkrot::test::open3dPointCloud());
  vkrot::io::MemorySource source(text);
  vkrot::io::PlyReader reader(source);
  EXPECT_EQ(reader.points().positionTypes[0], ScalarType::Float64);
  EXPECT_EQ(reader.points().normalTypes[2], ScalarType::Float64);
  Chunk chunk;
  ASSERT_TRUE(reader.read(chunk, 8));
  EXPECT_EQ(chunk.positions[0], glm::dvec3(0.1, 0.2, 0.3));  // doubles exactly
  EXPECT_EQ(chunk.positions[1], glm::dvec3(4e6 + 0.001, -4e6, 1e-300));
  // Double storage keeps a double result exactly; the ascii conversion prints it round-trip.
  const std::string ascii = convert(text, {.plyFormat = PlyFormat::Ascii}, 8, quarterTurn);
  EXPECT_THAT(ascii, HasSubstr("\n-0.2 0.1 0.3 -0 1 0 1 2 3\n4e+06 4000000.001 1e-300 -1 0 0 4 5 6\n"));
}

TEST(PlyWriters, CloudCompareObjInfoAndScalarFields) {
  const std::string text = vkrot::test::plyText(vkrot::test::cloudCompareCloud());
  vkrot::io::MemorySource source(text);
  vkrot::io::PlyReader reader(source);
  ASSERT_EQ(reader.header().comments.size(), 2u);
  EXPECT_EQ(reader.header().comments[1].line, "obj_info Generated by CloudCompare!");
  Chunk chunk;
  ASSERT_TRUE(reader.read(chunk, 100));
  std::vector<double> intensity;
  chunk.scalar("scalar_Intensity", intensity);
  EXPECT_THAT(intensity, ::testing::ElementsAre(0, 0.5, 1, 1.5, 2, 2.5));
  EXPECT_EQ(convert(text), text);
}

TEST(PlyHeader, CrlfLinesCommentsAnywhereAndBlankLines) {
  PlyFile f;
  f.eol = "\r\n";
  f.elements = {{"vertex", {{"float", "x"}, {"float", "y"}, {"float", "z"}}, {{1, 2, 3}, {4, 5, 6}}}};
  for (const char* format : kFormats) {
    f.format = format;
    std::string text = vkrot::test::plyText(f);
    if (std::string(format) == "ascii") {  // CRLF data lines as well
      text = vkrot::test::plyHeader(f) + "1 2 3\r\n4 5 6\r\n";
    }
    const auto r = readAll(text);
    ASSERT_EQ(r.positions.size(), 2u) << format;
    EXPECT_EQ(r.positions[1], glm::dvec3(4, 5, 6));
  }
  const std::string mixed =
      "ply\nformat ascii 1.0\ncomment first\nelement vertex 1\ncomment inside\n\nproperty float x\n"
      "property float y\nproperty float z\nobj_info last\nend_header\n7 8 9\n";
  EXPECT_EQ(convert(mixed),
            "ply\nformat ascii 1.0\ncomment first\nelement vertex 1\ncomment inside\n"
            "property float x\nproperty float y\nproperty float z\nobj_info last\nend_header\n7 8 9\n");
}

// --- Chunk boundaries.

TEST(PlyChunks, SizesAndOrderAtEveryBoundary) {
  for (std::size_t count : {0, 1, 1000, 10001}) {
    PlyFile f;
    PlyElem v{"vertex", {{"float", "x"}, {"float", "y"}, {"float", "z"}, {"uchar", "tag"}}, {}};
    for (std::size_t i = 0; i < count; ++i) {
      v.rows.push_back({static_cast<double>(i), -0.5 * static_cast<double>(i), 1.0, static_cast<double>(i % 256)});
    }
    f.elements = {v, {"face", {{"int", "vertex_indices", "uchar"}}, {{3, 0, 0, 0}}}};
    for (const char* format : {"binary_little_endian", "binary_big_endian", "ascii"}) {
      if (std::string(format) == "ascii" && count > 1000) continue;  // keep the test fast
      f.format = format;
      const std::string text = vkrot::test::plyText(f);
      for (std::size_t n : {1, 7, 1000}) {
        SCOPED_TRACE(std::string(format) + ", " + std::to_string(count) + " vertices, chunks of " +
                     std::to_string(n));
        const auto feed = n == 7 ? kTrickle : kFile;
        const auto r = readAll(text, n, feed);
        ASSERT_EQ(r.positions.size(), count);
        std::uint64_t next = 0;
        for (std::size_t k = 0; k < r.chunkSizes.size(); ++k) {
          EXPECT_EQ(r.firstRecords[k], next);
          EXPECT_EQ(r.chunkSizes[k], std::min<std::size_t>(n, count - next));
          next += r.chunkSizes[k];
        }
        for (std::size_t i = 0; i < count; i += 97) {
          EXPECT_EQ(r.positions[i], glm::dvec3(i, -0.5 * i, 1.0));
        }
        EXPECT_EQ(convert(text, {}, n, {}, feed), text);
      }
    }
  }
}

// --- Sources that cannot seek.

// A stream buffer that hands out a few bytes at a time and refuses to seek, like a pipe.
class PipeBuf : public std::streambuf {
 public:
  explicit PipeBuf(std::string data) : data_(std::move(data)) {}

 protected:
  int_type underflow() override {
    if (pos_ >= data_.size()) return traits_type::eof();
    const std::size_t n = std::min<std::size_t>(5, data_.size() - pos_);
    std::memcpy(piece_, data_.data() + pos_, n);
    pos_ += n;
    setg(piece_, piece_, piece_ + n);
    return traits_type::to_int_type(piece_[0]);
  }
  pos_type seekoff(off_type, std::ios_base::seekdir, std::ios_base::openmode) override {
    ADD_FAILURE() << "the reader tried to seek";
    return pos_type(off_type(-1));
  }

 private:
  std::string data_;
  std::size_t pos_ = 0;
  char piece_[5];
};

TEST(PlyPipe, NonSeekableIstream) {
  const std::string text = vkrot::test::plyText(meshFile("binary_little_endian", false));
  PipeBuf buf(text);
  std::istream in(&buf);
  vkrot::io::StreamSource source(in, "<pipe>");
  auto reader = vkrot::io::openReader(source, {.blockSize = 64});
  vkrot::io::StringSink sink;
  auto writer = vkrot::io::openWriter(sink, *reader);
  Chunk chunk;
  while (reader->read(chunk, 3)) writer->write(chunk);
  writer->finish();
  EXPECT_EQ(sink.text, text);
}

TEST(PlyPipe, RealPipeThroughFileDescriptors) {
  const std::string text = vkrot::test::plyText(meshFile("binary_big_endian", false));
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  std::thread feeder([&] {
    for (std::size_t i = 0; i < text.size(); i += 11) {
      const std::size_t n = std::min<std::size_t>(11, text.size() - i);
      ASSERT_EQ(::write(fds[1], text.data() + i, n), static_cast<ssize_t>(n));
    }
    ::close(fds[1]);
  });
  vkrot::io::FileSource source(fds[0], "<pipe>");
  EXPECT_FALSE(source.size().has_value());
  std::string out;
  {
    auto reader = vkrot::io::openReader(source);
    vkrot::io::StringSink sink;
    auto writer = vkrot::io::openWriter(sink, *reader);
    Chunk chunk;
    while (reader->read(chunk, 2)) {
      quarterTurn(chunk);
      writer->write(chunk);
    }
    writer->finish();
    out = sink.text;
  }
  feeder.join();
  ::close(fds[0]);
  EXPECT_EQ(out, vkrot::test::plyText(meshFile("binary_big_endian", true)));
}

// --- Bad input: each error names the problem and where.

std::string simpleHeader(const std::string& format, std::uint64_t count) {
  return "ply\nformat " + format + " 1.0\nelement vertex " + std::to_string(count) +
         "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
}

std::string floats(std::initializer_list<float> values) {
  std::string out;
  for (float v : values) vkrot::test::appendValue(out, "float", v, false);
  return out;
}

TEST(PlyErrors, TruncatedBinaryOnAFileAndOnAPipe) {
  const std::string header = simpleHeader("binary_little_endian", 10);
  std::string body;
  for (int i = 0; i < 10; ++i) body += floats({1, 2, 3});
  const std::string text = header + body.substr(0, 5 * 12 + 7);
  const std::size_t h = header.size();
  // Known size: refused at the header, before any record is read.
  EXPECT_THAT(errorOf(text, kFile),
              HasSubstr("test.ply: byte offset " + std::to_string(h) +
                        ": element \"vertex\" declares 10 records of at least 12 bytes each, but "
                        "only 67 bytes"));
  // A pipe: the reader fails where the data ends.
  for (auto feed : {kPipe, kTrickle}) {
    EXPECT_THAT(errorOf(text, feed),
                HasSubstr("byte offset " + std::to_string(h + 67) +
                          ": the input ends inside element \"vertex\" record 5 of 10 (which starts "
                          "at byte offset " + std::to_string(h + 60) + ")"));
  }
}

TEST(PlyErrors, CountSmallerThanTheData) {
  const std::string header = simpleHeader("binary_big_endian", 2);
  const std::string text = header + std::string(3 * 12, '\0');
  EXPECT_THAT(errorOf(text, kFile), HasSubstr("byte offset " + std::to_string(header.size() + 24) +
                                              ": 12 bytes follow the last element's data"));
  EXPECT_THAT(errorOf(text, kPipe), HasSubstr("byte offset " + std::to_string(header.size() + 24) +
                                              ": data follows the last element"));
  const std::string ascii = simpleHeader("ascii", 1) + "1 2 3\n4 5 6\n";
  EXPECT_THAT(errorOf(ascii, kPipe), HasSubstr("line 9: data follows the last element: \"4\""));
}

TEST(PlyErrors, HugeCountsAreCheckedBeforeAnyAllocation) {
  const std::string huge = simpleHeader("binary_little_endian", 1'000'000'000'000'000) + floats({1, 2, 3});
  EXPECT_THAT(errorOf(huge, kFile), HasSubstr("declares 1000000000000000 records"));
  EXPECT_THAT(errorOf(huge, kPipe), HasSubstr("the input ends inside element \"vertex\" record 1 of"));
  const std::string maxCount = simpleHeader("ascii", std::numeric_limits<std::uint64_t>::max()) + "1 2 3\n";
  EXPECT_THAT(errorOf(maxCount, kFile), HasSubstr("line 7: element \"vertex\" declares 18446744073709551615"));
  EXPECT_THAT(errorOf(maxCount, kPipe), HasSubstr("line 9: the input ends inside element \"vertex\" record 1"));
}

TEST(PlyErrors, ListLongerThanTheInput) {
  const std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n";
  std::string body = floats({1, 2, 3});
  vkrot::test::appendValue(body, "uint", 4'000'000'000.0, false);
  body += std::string(8, '\0');
  const std::string text = header + body;
  const std::string at = "byte offset " + std::to_string(header.size() + 12);
  EXPECT_THAT(errorOf(text, kFile),
              HasSubstr(at + ": element \"face\" record 0 of 1: list \"vertex_indices\" has length "
                             "4000000000 (16000000000 bytes), more than the 8 bytes left"));
  EXPECT_THAT(errorOf(text, kPipe), HasSubstr("the input ends inside element \"face\" record 0 of 1 "
                                              "(which starts at " + at + ")"));
  const std::string ascii =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uint int vertex_indices\nend_header\n1 2 3\n4000000000 1 2\n";
  EXPECT_THAT(errorOf(ascii, kFile), HasSubstr("line 11: element \"face\" record 0 of 1: list "
                                               "\"vertex_indices\" has length 4000000000"));
  EXPECT_THAT(errorOf(ascii, kPipe), HasSubstr("line 12: the input ends inside element \"face\""));
  const std::string negative =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list char int vertex_indices\nend_header\n1 2 3\n-2 1 2\n";
  EXPECT_THAT(errorOf(negative), HasSubstr("line 11: element \"face\" record 0 of 1: list "
                                           "\"vertex_indices\" has a negative length -2"));
}

TEST(PlyErrors, NonNumericAndOutOfRangeAscii) {
  const std::string h = simpleHeader("ascii", 3);  // 7 header lines
  EXPECT_THAT(errorOf(h + "1 2 3\n4 abc 6\n7 8 9\n"),
              HasSubstr("test.ply: line 9: element \"vertex\" record 1 of 3, property \"y\": \"abc\" "
                        "is not a valid float"));
  EXPECT_THAT(errorOf(h + "1 2 3\n4 5 6\n7 8 1e39\n"),
              HasSubstr("line 10: element \"vertex\" record 2 of 3, property \"z\": \"1e39\" is out "
                        "of range for float"));
  const std::string colour =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nend_header\n1 2 3 256\n";
  EXPECT_THAT(errorOf(colour), HasSubstr("line 9: element \"vertex\" record 0 of 1, property \"red\": "
                                         "\"256\" is out of range for uchar"));
  const std::string fraction =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
      "property int id\nend_header\n1 2 3 4.5\n";
  EXPECT_THAT(errorOf(fraction), HasSubstr("line 9: element \"vertex\" record 0 of 1, property \"id\": "
                                           "\"4.5\" is not a valid int"));
}

TEST(PlyErrors, NanAndInfiniteCoordinates) {
  const std::string h = simpleHeader("binary_little_endian", 3);
  const std::string nan = h + floats({1, 2, 3, 4, 5, 6, std::numeric_limits<float>::quiet_NaN(), 8, 9});
  EXPECT_THAT(errorOf(nan), HasSubstr("byte offset " + std::to_string(h.size() + 24) +
                                      ": element \"vertex\" record 2 of 3: x is nan"));
  const std::string inf = h + floats({1, 2, 3, 4, 5, -std::numeric_limits<float>::infinity(), 7, 8, 9});
  EXPECT_THAT(errorOf(inf, kPipe), HasSubstr("byte offset " + std::to_string(h.size() + 12) +
                                             ": element \"vertex\" record 1 of 3: z is -inf"));
  EXPECT_THAT(errorOf(simpleHeader("ascii", 2) + "1 2 3\n4 inf 6\n"),
              HasSubstr("line 9: element \"vertex\" record 1 of 2: y is \"inf\": coordinates must be finite"));
  EXPECT_THAT(errorOf(simpleHeader("ascii", 1) + "nan 2 3\n"), HasSubstr("line 8: element \"vertex\" record 0 of 1: x is \"nan\""));
}

TEST(PlyErrors, BadHeaders) {
  vkrot::io::MemorySource empty(std::string_view{});
  EXPECT_THAT([&] { vkrot::io::PlyReader r(empty); }, ::testing::ThrowsMessage<Error>(HasSubstr("line 1: empty input")));
  EXPECT_THAT(errorOf(""), HasSubstr("empty input"));
  const std::string noEnd = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n";
  EXPECT_THAT(errorOf(noEnd), HasSubstr("line 5: the input ends inside the header: no end_header"));
  auto header = [](const std::string& middle) {
    return "ply\nformat binary_little_endian 1.0\n" + middle + "end_header\n";
  };
  const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
  EXPECT_THAT(errorOf(header("element vertex 0\nproperty float x\nproperty float z\n")),
              HasSubstr("line 3: element \"vertex\" has no property \"y\""));
  EXPECT_THAT(errorOf(header("element vertex 0\nproperty float128 x\n")),
              HasSubstr("line 4: unknown property type \"float128\""));
  EXPECT_THAT(errorOf("ply\nformat binary_middle_endian 1.0\nend_header\n"),
              HasSubstr("line 2: unknown format \"binary_middle_endian\""));
  EXPECT_THAT(errorOf(header("element face 0\nproperty list uchar int vertex_indices\n")),
              HasSubstr("no \"vertex\" element"));
  EXPECT_THAT(errorOf(header("element vertex -1\n" + xyz)),
              HasSubstr("line 3: element \"vertex\" has count \"-1\", expected a non-negative integer"));
  EXPECT_THAT(errorOf(header("property float x\n")), HasSubstr("line 3: a property line before any element"));
  EXPECT_THAT(errorOf(header("element vertex 0\n" + xyz + "property list float int bad\n")),
              HasSubstr("line 7: list count type \"float\" is not an integer type"));
  EXPECT_THAT(errorOf(header("element vertex 0\n" + xyz + "property float x\n")),
              HasSubstr("line 7: element \"vertex\" has a second property named \"x\""));
  EXPECT_THAT(errorOf(header("element vertex 0\n" + xyz + "frobnicate 3\n")),
              HasSubstr("line 7: unknown header keyword \"frobnicate\""));
  EXPECT_THAT(errorOf("ply\nelement vertex 0\n" + xyz + "end_header\n"), HasSubstr("no format line"));
  vkrot::io::MemorySource notPly("plywood\n");
  EXPECT_THAT([&] { vkrot::io::PlyReader r(notPly); },
              ::testing::ThrowsMessage<Error>(HasSubstr("line 1: not a PLY file")));
}

// --- Writer misuse.

TEST(PlyWriter, RejectsMisuse) {
  const std::string text = vkrot::test::plyText(meshFile("binary_little_endian", false));
  auto run = [&](const std::function<void(Chunk&, int)>& spoil) {
    vkrot::io::MemorySource source(text);
    vkrot::io::PlyReader reader(source);
    vkrot::io::StringSink sink;
    vkrot::io::PlyWriter writer(sink, reader.header());
    Chunk chunk;
    int k = 0;
    while (reader.read(chunk, 2)) {
      spoil(chunk, k++);
      writer.write(chunk);
    }
    writer.finish();
  };
  auto invalid =
      ::testing::Throws<Error>(::testing::Property(&Error::kind, Error::Kind::InvalidArgument));
  EXPECT_THAT([&] { run([](Chunk& c, int) { if (c.hasPositions()) c.positions.pop_back(); }); }, invalid);
  EXPECT_THAT([&] { run([](Chunk& c, int) { if (c.hasPositions()) c.normals.clear(); }); }, invalid);
  // Skipping a chunk: the next one is out of order.
  vkrot::io::MemorySource source(text);
  vkrot::io::PlyReader reader(source);
  vkrot::io::StringSink sink;
  vkrot::io::PlyWriter writer(sink, reader.header());
  Chunk chunk;
  ASSERT_TRUE(reader.read(chunk, 100));
  ASSERT_TRUE(reader.read(chunk, 100));
  EXPECT_THAT([&] { writer.write(chunk); },
              ::testing::ThrowsMessage<Error>(HasSubstr("out of order: expected element 0 (\"material\")")));
  EXPECT_THAT([&] { writer.finish(); },
              ::testing::ThrowsMessage<Error>(HasSubstr("element \"material\" has 0 of its 2 records written")));
}

TEST(PlyWriter, IntegerPositionsRoundAndMustFit) {
  const std::string text =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty short x\nproperty short y\nproperty short z\n"
      "end_header\n1 2 3\n";
  auto scale = [](double s) {
    return [s](Chunk& c) { for (auto& p : c.positions) p *= s; };
  };
  EXPECT_THAT(convert(text, {.plyFormat = PlyFormat::BinaryBigEndian}, 10, scale(2.6)),
              ::testing::EndsWith(std::string("\x00\x03\x00\x05\x00\x08", 6)));
  EXPECT_THAT([&] { convert(text, {}, 10, scale(20000)); },
              ::testing::ThrowsMessage<Error>(HasSubstr("vertex 0: y = 40000.000000 does not fit its type short")));
}

TEST(PlyFile, ReadsAndWritesRealFiles) {
  const std::string text = vkrot::test::plyText(meshFile("binary_little_endian", false));
  const std::string dir = ::testing::TempDir();
  const std::string in = dir + "/vkrot_io_in.ply", out = dir + "/vkrot_io_out.ply";
  {
    vkrot::io::FileSink sink(in);
    sink.write(reinterpret_cast<const std::byte*>(text.data()), text.size());
  }
  {
    vkrot::io::FileSource source(in);
    EXPECT_EQ(source.size(), text.size());
    auto reader = vkrot::io::openReader(source);
    vkrot::io::FileSink sink(out);
    auto writer = vkrot::io::openWriter(sink, *reader);
    Chunk chunk;
    while (reader->read(chunk, 3)) writer->write(chunk);
    writer->finish();
  }
  vkrot::io::FileSource check(out);
  std::string back(text.size() + 1, '\0');
  EXPECT_EQ(check.read(reinterpret_cast<std::byte*>(back.data()), back.size()), text.size());
  back.resize(text.size());
  EXPECT_EQ(back, text);
  EXPECT_THAT([&] { vkrot::io::FileSource missing(dir + "/does-not-exist.ply"); },
              ::testing::Throws<Error>(::testing::Property(&Error::kind, Error::Kind::Io)));
  ::unlink(in.c_str());
  ::unlink(out.c_str());
}

}  // namespace
