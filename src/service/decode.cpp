#include "decode.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include "vkrot/error.hpp"
#include "vkrot/reference.hpp"

namespace vkrot::service {
namespace {

static_assert(std::endian::native == std::endian::little, "the wire format is little-endian");

[[noreturn]] void invalid(std::string_view field, const std::string& why) {
  throw Error(Error::Kind::InvalidArgument, std::string(field) + ": " + why);
}

std::string sizeText(std::size_t n) { return std::to_string(n); }

bool allFinite(const google::protobuf::RepeatedField<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

glm::dvec3 chooseOffset(const double* p, std::size_t n) {
  glm::dvec3 lo(INFINITY), hi(-INFINITY);
  bool any = false;
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec3 v(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) continue;
    lo = glm::min(lo, v);
    hi = glm::max(hi, v);
    any = true;
  }
  if (!any) return glm::dvec3(0.0);
  const glm::dvec3 centre = 0.5 * (lo + hi);
  const glm::dvec3 half = 0.5 * (hi - lo);
  const double halfDiagonal = std::sqrt(glm::dot(half, half));
  return std::sqrt(glm::dot(centre, centre)) > 2 * halfDiagonal ? centre : glm::dvec3(0.0);
}

}  // namespace

std::size_t elementCount(std::size_t bytes, std::size_t elementBytes, std::string_view field,
                         std::string_view what) {
  if (bytes % elementBytes != 0) {
    invalid(field, "byte length " + sizeText(bytes) + " is not a multiple of " +
                       sizeText(elementBytes) + " (" + std::string(what) + ")");
  }
  return bytes / elementBytes;
}


std::size_t layoutBytes(v1::PointLayout layout) {
  switch (layout) {
    case v1::POINT_LAYOUT_XYZ_F32: return 12;
    case v1::POINT_LAYOUT_XYZW_F32: return 16;
    case v1::POINT_LAYOUT_XYZ_F64: return 24;
    default: return 0;
  }
}

ConstPointSpan PointBuffer::span() const {
  if (stride == 4) {
    return ConstPointSpan(std::span<const glm::vec4>(reinterpret_cast<const glm::vec4*>(input), count));
  }
  return ConstPointSpan(std::span<const glm::vec3>(reinterpret_cast<const glm::vec3*>(input), count));
}

void checkLayout(v1::PointLayout layout, const std::string& field) {
  if (layoutBytes(layout) != 0) return;
  invalid(field, layout == v1::POINT_LAYOUT_UNSPECIFIED
                     ? "unset (POINT_LAYOUT_UNSPECIFIED): name XYZ_F32, XYZW_F32 or XYZ_F64"
                     : "unknown value " + std::to_string(static_cast<int>(layout)));
}

void fillPoints(PointBuffer& out, std::string_view bytes);

PointBuffer decodeSharedPoints(std::byte* data, std::uint64_t count, v1::PointLayout layout,
                               std::shared_ptr<void> keepAlive) {
  PointBuffer out;
  out.layout = layout;
  out.count = count;
  out.shared = data;
  out.keepAlive = std::move(keepAlive);
  fillPoints(out, std::string_view(reinterpret_cast<const char*>(data), count * layoutBytes(layout)));
  return out;
}

PointBuffer decodePoints(v1::Points* points, std::string_view field) {
  PointBuffer out = decodePoints(*points, field);
  if (!out.isDouble() && out.owned.empty()) out.reusable = points->mutable_data();
  return out;
}

PointBuffer decodePoints(const v1::Points& points, std::string_view field) {
  PointBuffer out;
  out.layout = points.layout();
  checkLayout(out.layout, std::string(field) + ".layout");
  const std::string& bytes = points.data();
  out.count = elementCount(bytes.size(), layoutBytes(out.layout), std::string(field) + ".data",
                           v1::PointLayout_Name(out.layout));
  fillPoints(out, bytes);
  return out;
}

void fillPoints(PointBuffer& out, std::string_view bytes) {
  out.stride = out.layout == v1::POINT_LAYOUT_XYZW_F32 ? 4 : 3;
  if (out.isDouble()) {
    std::vector<double> p(out.count * 3);
    if (!bytes.empty()) std::memcpy(p.data(), bytes.data(), bytes.size());
    out.owned.resize(out.count * 3);
    for (std::size_t run = 0; run < out.count; run += kOffsetRun) {
      const std::size_t n = std::min(kOffsetRun, out.count - run);
      const glm::dvec3 o = chooseOffset(p.data() + 3 * run, n);
      out.offsets.push_back(o);
      for (std::size_t i = run; i < run + n; ++i) {
        for (int c = 0; c < 3; ++c) out.owned[3 * i + c] = static_cast<float>(p[3 * i + c] - o[c]);
      }
    }
    out.input = out.owned.data();
  } else if (reinterpret_cast<std::uintptr_t>(bytes.data()) % alignof(float) != 0) {
    out.owned.resize(bytes.size() / sizeof(float));
    std::memcpy(out.owned.data(), bytes.data(), bytes.size());
    out.input = out.owned.data();
  } else {
    out.input = reinterpret_cast<const float*>(bytes.data());
  }
}

PointOutput::PointOutput(const PointBuffer& in, v1::PointsResponse* response)
    : in_(in), response_(response) {
  v1::Points* points = response->mutable_points();
  points->set_layout(in.layout);
  response->set_count(in.count);
  if (in.shared && !in.isDouble() && in.owned.empty()) {
    target_ = reinterpret_cast<float*>(in.shared);  // in place
  } else if (in.reusable) {
    target_ = const_cast<float*>(in.input);  // over the request's bytes (they are *in.reusable)
  } else if (in.isDouble() || in.shared) {
    scratch_.resize(in.count * in.stride);
    target_ = scratch_.data();
  } else {
    std::string* data = points->mutable_data();
    data->resize(in.count * in.stride * sizeof(float));
    if (reinterpret_cast<std::uintptr_t>(data->data()) % alignof(float) != 0) {
      scratch_.resize(in.count * in.stride);
      target_ = scratch_.data();
    } else {
      target_ = reinterpret_cast<float*>(data->data());
    }
  }
}

PointSpan PointOutput::span() {
  if (in_.stride == 4) return PointSpan(std::span<glm::vec4>(reinterpret_cast<glm::vec4*>(target_), in_.count));
  return PointSpan(std::span<glm::vec3>(reinterpret_cast<glm::vec3*>(target_), in_.count));
}

void PointOutput::finish(
    const std::function<glm::dvec3(std::size_t, const glm::dvec3&)>& correction) {
  std::string* data = response_->mutable_points()->mutable_data();
  char* target = data->data();
  if (in_.shared) target = reinterpret_cast<char*>(in_.shared);
  if (in_.reusable) {
    data->swap(*in_.reusable);
    return;
  }
  if (!in_.isDouble()) {
    if (!scratch_.empty()) std::memcpy(target, scratch_.data(), scratch_.size() * sizeof(float));
    return;
  }
  if (!in_.shared) {
    data->resize(in_.count * 24);
    target = data->data();
  }
  std::vector<double> out(in_.count * 3);
  for (std::size_t i = 0; i < in_.count; ++i) {
    const glm::dvec3 c = correction(i, in_.offsetOf(i));
    for (int k = 0; k < 3; ++k) out[3 * i + k] = double(scratch_[3 * i + k]) + c[k];
  }
  if (!out.empty()) std::memcpy(target, out.data(), out.size() * sizeof(double));
}

void checkOrder(v1::QuatOrder order, std::string_view field) {
  if (order == v1::QUAT_ORDER_XYZW || order == v1::QUAT_ORDER_WXYZ) return;
  invalid(field, order == v1::QUAT_ORDER_UNSPECIFIED
                     ? "unset (QUAT_ORDER_UNSPECIFIED): name XYZW or WXYZ"
                     : "unknown value " + std::to_string(static_cast<int>(order)));
}

glm::dquat decodeQuaternion(const v1::Quaternion& q, std::string_view field) {
  checkOrder(q.order(), std::string(field) + ".order");
  const auto& c = q.components();
  if (c.size() != 4) invalid(std::string(field) + ".components", "needs 4 values, got " + std::to_string(c.size()));
  if (!allFinite(c)) invalid(std::string(field) + ".components", "not finite (NaN or Inf)");
  const glm::dquat raw = q.order() == v1::QUAT_ORDER_XYZW ? ref::quatFromXyzw(c[0], c[1], c[2], c[3])
                                                          : ref::quatFromWxyz(c[0], c[1], c[2], c[3]);
  if (raw.x == 0 && raw.y == 0 && raw.z == 0 && raw.w == 0) {
    invalid(std::string(field) + ".components", "zero quaternion is not a rotation");
  }
  return ref::normalize(raw);
}

AxisAngleValue decodeAxisAngle(const v1::AxisAngle& a, std::string_view field) {
  if (a.axis_size() != 3) invalid(std::string(field) + ".axis", "needs 3 values, got " + std::to_string(a.axis_size()));
  if (!allFinite(a.axis())) invalid(std::string(field) + ".axis", "not finite (NaN or Inf)");
  if (!std::isfinite(a.angle())) invalid(std::string(field) + ".angle", "not finite (NaN or Inf)");
  AxisAngleValue v{glm::dvec3(a.axis(0), a.axis(1), a.axis(2)), a.angle()};
  if (v.axis == glm::dvec3(0.0) && v.angle != 0) {
    invalid(std::string(field) + ".axis", "zero axis with a non-zero angle");
  }
  if (v.axis == glm::dvec3(0.0)) v.axis = glm::dvec3(0.0, 0.0, 1.0);
  return v;
}

Pose decodeMatrix(const v1::Matrix& m, std::string_view field, bool allowTranslation) {
  const std::string name = std::string(field) + ".row_major";
  const int n = m.row_major_size();
  if (n != 9 && n != 16) invalid(name, "needs 9 (3x3) or 16 (4x4) values, got " + std::to_string(n));
  Pose pose;
  try {
    pose = Pose::fromMatrix(std::span<const double>(m.row_major().data(), std::size_t(n)));
  } catch (const Error& e) {
    invalid(name, e.what());
  }
  if (!allowTranslation && pose.translation != glm::dvec3(0.0)) {
    invalid(name, "a 4x4 matrix here must have a zero translation (use Transform)");
  }
  return pose;
}

Pose decodeEuler(const v1::Euler& e, std::string_view field) {
  ref::EulerSequence seq;
  if (!ref::parseEulerSequence(e.sequence(), e.intrinsic(), seq)) {
    invalid(std::string(field) + ".sequence",
            "unknown Euler sequence \"" + e.sequence() + "\" (one of xyz, xzy, yxz, yzx, zxy, zyx, "
            "xyx, xzx, yxy, yzy, zxz, zyz)");
  }
  if (e.angles_size() != 3) invalid(std::string(field) + ".angles", "needs 3 values, got " + std::to_string(e.angles_size()));
  if (!allFinite(e.angles())) invalid(std::string(field) + ".angles", "not finite (NaN or Inf)");
  return Pose::fromEuler(seq, glm::dvec3(e.angles(0), e.angles(1), e.angles(2)));
}

glm::dvec3 decodeVector3(const google::protobuf::RepeatedField<double>& v, std::string_view field) {
  if (v.empty()) return glm::dvec3(0.0);
  if (v.size() != 3) invalid(field, "needs 0 or 3 values, got " + std::to_string(v.size()));
  if (!allFinite(v)) invalid(field, "not finite (NaN or Inf)");
  return glm::dvec3(v[0], v[1], v[2]);
}

Pose decodePose(const v1::Pose& pose, std::string_view field) {
  const std::string f(field);
  const glm::dvec3 t = decodeVector3(pose.translation(), f + ".translation");
  switch (pose.rotation_case()) {
    case v1::Pose::kQuaternion: return Pose::fromRotation(decodeQuaternion(pose.quaternion(), f + ".quaternion"), t);
    case v1::Pose::kAxisAngle: {
      const AxisAngleValue a = decodeAxisAngle(pose.axis_angle(), f + ".axis_angle");
      return Pose::fromRotation(ref::fromAxisAngle(a.axis, a.angle), t);
    }
    case v1::Pose::kMatrix: {
      Pose p = decodeMatrix(pose.matrix(), f + ".matrix", true);
      if (pose.matrix().row_major_size() == 16 && pose.translation_size() != 0) {
        invalid(f + ".translation", "must be empty with a 4x4 matrix (its last column is the translation)");
      }
      if (pose.matrix().row_major_size() == 9) p.translation = t;
      return p;
    }
    case v1::Pose::kEuler: {
      Pose p = decodeEuler(pose.euler(), f + ".euler");
      p.translation = t;
      return p;
    }
    default: invalid(f, "no rotation set (quaternion, axis_angle, matrix or euler)");
  }
}

std::vector<glm::quat> decodeQuaternionArray(std::string_view bytes, v1::QuatOrder order,
                                             std::string_view field) {
  const std::size_t n = elementCount(bytes.size(), 16, field, "float32 x 4 per quaternion");
  std::vector<float> f(n * 4);
  if (n) std::memcpy(f.data(), bytes.data(), bytes.size());
  std::vector<glm::quat> q(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float* c = &f[4 * i];
    q[i] = order == v1::QUAT_ORDER_WXYZ ? ref::quatFromWxyz(c[0], c[1], c[2], c[3])
                                        : ref::quatFromXyzw(c[0], c[1], c[2], c[3]);
  }
  return q;
}

std::string encodeQuaternionArray(std::span<const glm::quat> q, v1::QuatOrder order) {
  std::vector<float> f(q.size() * 4);
  for (std::size_t i = 0; i < q.size(); ++i) {
    const glm::quat& v = q[i];
    if (order == v1::QUAT_ORDER_WXYZ) {
      f[4 * i] = v.w, f[4 * i + 1] = v.x, f[4 * i + 2] = v.y, f[4 * i + 3] = v.z;
    } else {
      f[4 * i] = v.x, f[4 * i + 1] = v.y, f[4 * i + 2] = v.z, f[4 * i + 3] = v.w;
    }
  }
  return std::string(reinterpret_cast<const char*>(f.data()), f.size() * sizeof(float));
}

std::vector<float> decodeFloatArray(std::string_view bytes, std::string_view field) {
  const std::size_t n = elementCount(bytes.size(), 4, field, "float32 per element");
  std::vector<float> f(n);
  if (n) std::memcpy(f.data(), bytes.data(), bytes.size());
  return f;
}

RotateSpec decodeRotation(const v1::RotateRequest& request, std::size_t count) {
  switch (request.rotation_case()) {
    case v1::RotateRequest::kQuaternion: return UniformQuat{decodeQuaternion(request.quaternion(), "quaternion")};
    case v1::RotateRequest::kAxisAngle: return decodeAxisAngle(request.axis_angle(), "axis_angle");
    case v1::RotateRequest::kMatrix: return UniformQuat{decodeMatrix(request.matrix(), "matrix", false).rotation};
    case v1::RotateRequest::kEuler: return UniformQuat{decodeEuler(request.euler(), "euler").rotation};
    case v1::RotateRequest::kPerPointQuaternions: {
      const auto& p = request.per_point_quaternions();
      checkOrder(p.order(), "per_point_quaternions.order");
      PerPointQuats out{decodeQuaternionArray(p.data(), p.order(), "per_point_quaternions.data")};
      if (out.q.size() != count) {
        invalid("per_point_quaternions.data", std::to_string(out.q.size()) + " quaternions for " +
                                                  std::to_string(count) + " points");
      }
      return out;
    }
    case v1::RotateRequest::kPerPointAxisAngles: {
      const std::string& bytes = request.per_point_axis_angles().data();
      const std::size_t n = elementCount(bytes.size(), 16, "per_point_axis_angles.data",
                                         "float32 axis x, y, z, angle per point");
      if (n != count) {
        invalid("per_point_axis_angles.data", std::to_string(n) + " axis-angles for " +
                                                  std::to_string(count) + " points");
      }
      PerPointAxisAngles out{std::vector<glm::vec4>(n)};
      if (n) std::memcpy(out.a.data(), bytes.data(), bytes.size());
      return out;
    }
    default:
      invalid("rotation", "none set (quaternion, axis_angle, matrix, euler, per_point_quaternions "
                          "or per_point_axis_angles)");
  }
}

}  // namespace vkrot::service
