// vkrot._core.read_points / _write_points: a whole PLY or XYZ file to numpy arrays and back, with
// the io layer's readers and writers (src/io), for files that fit in memory. The GIL is released
// while files are read or written. Output is all-or-nothing (io::OutputFile).
#include "points_file_bindings.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "io/byte_stream.hpp"
#include "io/number_text.hpp"
#include "io/output_file.hpp"
#include "io/ply.hpp"
#include "io/point_stream.hpp"
#include "io/scalar_type.hpp"
#include "vkrot/error.hpp"

namespace py = pybind11;

namespace vkrot::python {
namespace {

using io::ScalarType;

static_assert(std::endian::native == std::endian::little,
              "write_points packs binary_little_endian records in host byte order");

const char* dtypeName(ScalarType t) {
  switch (t) {
    case ScalarType::Int8: return "int8";
    case ScalarType::UInt8: return "uint8";
    case ScalarType::Int16: return "int16";
    case ScalarType::UInt16: return "uint16";
    case ScalarType::Int32: return "int32";
    case ScalarType::UInt32: return "uint32";
    case ScalarType::Float32: return "float32";
    case ScalarType::Float64: return "float64";
  }
  return "float64";
}

std::optional<ScalarType> scalarTypeOf(const py::dtype& d) {
  const char kind = d.kind();
  const auto size = d.itemsize();
  if (kind == 'f' && size == 4) return ScalarType::Float32;
  if (kind == 'f' && size == 8) return ScalarType::Float64;
  if (kind == 'i' && size == 1) return ScalarType::Int8;
  if (kind == 'u' && size == 1) return ScalarType::UInt8;
  if (kind == 'i' && size == 2) return ScalarType::Int16;
  if (kind == 'u' && size == 2) return ScalarType::UInt16;
  if (kind == 'i' && size == 4) return ScalarType::Int32;
  if (kind == 'u' && size == 4) return ScalarType::UInt32;
  return std::nullopt;
}

py::array asDtype(std::vector<double>& values, std::vector<py::ssize_t> shape, ScalarType type) {
  py::array_t<double> a(shape);
  if (!values.empty()) std::memcpy(a.mutable_data(), values.data(), values.size() * sizeof(double));
  std::vector<double>().swap(values);
  if (type == ScalarType::Float64) return a;
  return a.attr("astype")(dtypeName(type));
}

py::tuple readPoints(const std::string& path) {
  struct Column {
    std::string name;
    ScalarType type = ScalarType::Float64;
    std::vector<double> values;
  };
  std::vector<double> xyz;
  std::vector<Column> columns;
  ScalarType positionType = ScalarType::Float64;
  {
    py::gil_scoped_release release;
    io::FileSource source{std::filesystem::path(path)};
    auto reader = io::openReader(source);
    const io::PointLayout& layout = reader->points();
    const auto& pt = layout.positionTypes;
    if (pt[0] == ScalarType::Float32 && pt[1] == ScalarType::Float32 &&
        pt[2] == ScalarType::Float32) {
      positionType = ScalarType::Float32;
    }
    const io::PlyElement* vertex = nullptr;
    if (const auto* ply = dynamic_cast<const io::PlyReader*>(reader.get())) {
      vertex = &ply->header().elements.at(*ply->header().vertexIndex());
    }
    for (const std::string& name : layout.scalarNames) {
      Column c;
      c.name = name;
      if (vertex) {
        if (const io::PlyProperty* p = vertex->find(name)) c.type = p->type;
      }
      columns.push_back(std::move(c));
    }
    if (layout.count) {  // checked against the file's size by the reader
      xyz.reserve(3 * *layout.count);
      for (Column& c : columns) c.values.reserve(*layout.count);
    }
    io::Chunk chunk;
    std::vector<double> values;
    while (reader->read(chunk, std::size_t{1} << 16)) {
      if (!chunk.hasPositions()) continue;
      for (const glm::dvec3& p : chunk.positions) {
        xyz.push_back(p.x);
        xyz.push_back(p.y);
        xyz.push_back(p.z);
      }
      for (Column& c : columns) {
        chunk.scalar(c.name, values);
        c.values.insert(c.values.end(), values.begin(), values.end());
      }
    }
  }
  const auto n = static_cast<py::ssize_t>(xyz.size() / 3);
  py::array points = asDtype(xyz, {n, 3}, positionType);
  py::dict properties;
  for (Column& c : columns) properties[py::str(c.name)] = asDtype(c.values, {n}, c.type);
  return py::make_tuple(points, properties);
}

// One array to write: its bytes (C-contiguous, kept alive by the caller) and its type.
struct ColumnData {
  std::string name;
  ScalarType type = ScalarType::Float64;
  const std::byte* data = nullptr;
};

// Packs records [begin, end) as binary_little_endian into `out`.
void packRecords(const std::vector<ColumnData>& cols, std::size_t begin, std::size_t end,
                 std::string& out) {
  for (std::size_t i = begin; i < end; ++i) {
    for (std::size_t c = 0; c < cols.size(); ++c) {
      const std::size_t size = io::sizeOf(cols[c].type);
      // x, y, z are one (N, 3) array: column c < 3 is at offset c of record i.
      const std::byte* src = c < 3 ? cols[c].data + (3 * i + c) * size : cols[c].data + i * size;
      out.append(reinterpret_cast<const char*>(src), size);
    }
  }
}

io::PlyHeader headerFor(const std::vector<ColumnData>& cols, std::size_t n,
                        io::PlyFormat format) {
  io::PlyHeader header;
  header.format = format;
  header.comments.push_back({"comment written by vkrot", 0});
  io::PlyElement vertex{"vertex", n, {}};
  for (const ColumnData& c : cols) {
    vertex.properties.push_back({c.name, c.type, std::nullopt, {}, {}});
  }
  header.elements.push_back(std::move(vertex));
  return header;
}

void writeFile(const std::string& path, const std::vector<ColumnData>& cols, std::size_t n,
               const std::string& format) {
  constexpr std::size_t kBlockRecords = 1 << 14;
  io::OutputFile out(path);
  auto put = [&](const std::string& bytes) {
    out.write(reinterpret_cast<const std::byte*>(bytes.data()), bytes.size());
  };
  if (format == "binary" || format == "binary_little_endian") {
    put(io::formatPlyHeader(headerFor(cols, n, io::PlyFormat::BinaryLittleEndian)));
    std::string block;
    for (std::size_t i = 0; i < n; i += kBlockRecords) {
      block.clear();
      packRecords(cols, i, std::min(n, i + kBlockRecords), block);
      put(block);
    }
  } else if (format == "ascii" || format == "binary_big_endian") {
    // The binary file in memory, re-encoded by the io layer's PLY writer (shortest text that
    // reads back to each value; big-endian byte swaps).
    std::string binary =
        io::formatPlyHeader(headerFor(cols, n, io::PlyFormat::BinaryLittleEndian));
    packRecords(cols, 0, n, binary);
    io::MemorySource source(std::string_view(binary), true, 0, path);
    io::PlyReader reader(source);
    io::PlyHeader header = reader.header();
    header.format =
        format == "ascii" ? io::PlyFormat::Ascii : io::PlyFormat::BinaryBigEndian;
    io::PlyWriter writer(out, std::move(header));
    io::Chunk chunk;
    while (reader.read(chunk, kBlockRecords)) writer.write(chunk);
    writer.finish();
  } else if (format == "xyz") {
    // "x y z" lines; a header line naming the columns when there are properties (the XYZ reader
    // then gives them back by name).
    std::string text;
    if (cols.size() > 3) {
      for (std::size_t c = 0; c < cols.size(); ++c) text += (c ? " " : "") + cols[c].name;
      text += '\n';
    }
    char number[io::detail::kMaxNumberText];
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t c = 0; c < cols.size(); ++c) {
        const std::size_t size = io::sizeOf(cols[c].type);
        const std::byte* src = c < 3 ? cols[c].data + (3 * i + c) * size : cols[c].data + i * size;
        if (c) text += ' ';
        text.append(number, io::detail::formatScalar(src, cols[c].type, number));
      }
      text += '\n';
      if (text.size() >= (std::size_t{1} << 20)) {
        put(text);
        text.clear();
      }
    }
    put(text);
  } else {
    badArgument("format '" + format + "' is not one of: binary (= binary_little_endian), "
                "binary_big_endian, ascii, xyz");
  }
  out.commit();
}

void writePoints(const std::string& path, const py::array& points, const py::list& properties,
                 const std::string& format) {
  if (format != "binary" && format != "binary_little_endian" && format != "binary_big_endian" &&
      format != "ascii" && format != "xyz") {
    badArgument("format '" + format + "' is not one of: binary (= binary_little_endian), "
                "binary_big_endian, ascii, xyz");
  }
  if (points.ndim() != 2 || points.shape(1) != 3) {
    badArgument("points must be an (N, 3) array");
  }
  if (!(points.flags() & py::array::c_style)) badArgument("points must be C-contiguous");
  const auto type = scalarTypeOf(points.dtype());
  if (type != ScalarType::Float32 && type != ScalarType::Float64) {
    badArgument("points must be float32 or float64");
  }
  const auto n = static_cast<std::size_t>(points.shape(0));
  std::vector<ColumnData> cols;
  const auto* base = static_cast<const std::byte*>(points.data());
  for (const char* name : {"x", "y", "z"}) cols.push_back({name, *type, base});
  std::vector<py::array> keep;
  for (const py::handle item : properties) {
    const auto pair = item.cast<py::tuple>();
    const auto name = pair[0].cast<std::string>();
    const auto array = pair[1].cast<py::array>();
    const std::string what = "property '" + name + "'";
    if (name.empty() ||
        std::any_of(name.begin(), name.end(),
                    [](unsigned char ch) { return ch <= ' ' || ch >= 0x7f; })) {
      badArgument(what + ": a name is printable ASCII without spaces");
    }
    for (const ColumnData& c : cols) {
      if (c.name == name) badArgument(what + ": given twice (or x, y, z, which are the points)");
    }
    if (array.ndim() != 1 || static_cast<std::size_t>(array.shape(0)) != n) {
      badArgument(what + ": must be a 1-D array of " + std::to_string(n) + " values (one per point)");
    }
    if (!(array.flags() & py::array::c_style)) badArgument(what + ": must be C-contiguous");
    const auto t = scalarTypeOf(array.dtype());
    if (!t) {
      badArgument(what + ": dtype " + py::str(array.dtype()).cast<std::string>() +
                  " has no PLY type (int8/16/32, uint8/16/32, float32, float64)");
    }
    cols.push_back({name, *t, static_cast<const std::byte*>(array.data())});
    keep.push_back(array);
  }
  py::gil_scoped_release release;
  for (std::size_t i = 0; i < 3 * n; ++i) {
    const double v = *type == ScalarType::Float32 ? static_cast<const float*>(points.data())[i]
                                                  : static_cast<const double*>(points.data())[i];
    if (!std::isfinite(v)) {
      badArgument("points[" + std::to_string(i / 3) + "] is not finite (NaN or infinity)");
    }
  }
  writeFile(path, cols, n, format);
}

}  // namespace

void bindPointFiles(py::module_& m) {
  m.def("read_points", &readPoints, py::arg("path"),
        R"(Reads a whole PLY (ascii or binary) or XYZ / CSV text file into memory.

Returns (points, properties): points an (N, 3) array, float32 when the file stores x, y, z as
float32, else float64 (XYZ text, double or integer PLY positions); properties a dict of the
other scalar vertex properties (PLY: in their stored dtype, normals nx, ny, nz included; XYZ:
the columns a header line names, from the fourth on, as float64). Faces and other elements are
not returned. Malformed data raise vkrot.InputError naming the file and the line (text) or byte
offset (binary); a missing file vkrot.IoError. Releases the GIL while reading.)");
  m.def("_write_points", &writePoints, py::arg("path"), py::arg("points"),
        py::arg("properties"), py::arg("format"),
        "Internal: vkrot.write_points (python/vkrot/files.py) after its argument conversion.");
}

}  // namespace vkrot::python
