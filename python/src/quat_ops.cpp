// vkrot.Engine's operations on quaternions: slerp and compose. Results are float32 (N, 4) in the
// caller's order; "xyzw" (vkrot's storage) is written straight into the output array, "wxyz" is
// reordered after the engine call.
#include <cstring>
#include <memory>
#include <span>
#include <vector>

#include "arrays.hpp"
#include "ops.hpp"
#include "vkrot/reference.hpp"

namespace vkrot::python {
namespace {

// Quaternions for a call over n elements: q.many, or q.one repeated n times.
std::span<const glm::quat> spread(QuatArg& q, std::size_t n) {
  if (!q.uniform) return {q.many, q.count};
  q.owned = std::make_shared<std::vector<glm::quat>>(n, glm::quat(ref::normalize(q.one)));
  return {q.owned->data(), n};
}

// The call's output: the out array itself (xyzw), or a scratch buffer reordered into it
// afterwards (wxyz).
struct QuatTarget {
  glm::quat* data = nullptr;
  std::shared_ptr<std::vector<glm::quat>> scratch;
  float* out = nullptr;
  std::size_t n = 0;
  void finish() const {
    if (!scratch) return;
    for (std::size_t i = 0; i < n; ++i) {
      const glm::quat& q = (*scratch)[i];
      float* o = out + 4 * i;
      o[0] = q.w;
      o[1] = q.x;
      o[2] = q.y;
      o[3] = q.z;
    }
  }
};

QuatTarget target(py::array& out, std::size_t n, Order order) {
  QuatTarget t;
  t.out = static_cast<float*>(out.mutable_data());
  t.n = n;
  if (order == Order::Xyzw) {
    t.data = reinterpret_cast<glm::quat*>(t.out);
  } else {
    t.scratch = std::make_shared<std::vector<glm::quat>>(n);
    t.data = t.scratch->data();
  }
  return t;
}

void keepInputs(Call& c, const QuatArg& a, const QuatArg& b) {
  if (a.keep) c.keep.push_back(a.keep);
  if (b.keep) c.keep.push_back(b.keep);
}

}  // namespace

Call prepareSlerp(Engine& e, py::handle q0, py::handle q1, py::handle t, const std::string& order,
                  py::handle out, const std::string& path) {
  const Order ord = parseOrder(order);
  SlerpPath p = SlerpPath::Shortest;
  if (path == "direct") {
    p = SlerpPath::Direct;
  } else if (path != "shortest") {
    invalidArgument("path", "'" + path + "' is not one of: \"shortest\" (q1 negated when "
                            "dot(q0, q1) < 0), \"direct\"");
  }
  QuatArg a = quatArg(q0, "q0", ord, std::nullopt);
  QuatArg b = quatArg(q1, "q1", ord, std::nullopt);
  Call c;
  if (a.uniform && b.uniform) {
    // One pair at many t: the arc is set up once, in double, by the engine.
    auto ts = floatValues(t, "t", std::nullopt, false);
    const std::size_t n = ts->size();
    py::array o = quatOut(out, n);
    const QuatTarget tg = target(o, n, ord);
    const glm::quat qa(ref::normalize(a.one)), qb(ref::normalize(b.one));
    c.run = [&e, qa, qb, ts, tg, p] {
      e.slerp(qa, qb, *ts, std::span<glm::quat>(tg.data, tg.n), p);
      tg.finish();
    };
    if (ord == Order::Xyzw) {
      c.launch = [&e, qa, qb, ts, tg, p] {
        return e.slerpAsync(qa, qb, *ts, std::span<glm::quat>(tg.data, tg.n), p);
      };
    }
    c.result = o;
    c.keep.push_back(o);
    return c;
  }
  const std::size_t n = a.uniform ? b.count : a.count;
  if (!a.uniform && !b.uniform && a.count != b.count) {
    invalidArgument("q1", "has " + std::to_string(b.count) + " quaternions, q0 " +
                              std::to_string(a.count));
  }
  const std::span<const glm::quat> sa = spread(a, n), sb = spread(b, n);
  auto ts = floatValues(t, "t", n, /*broadcast=*/true);
  py::array o = quatOut(out, n);
  const QuatTarget tg = target(o, n, ord);
  auto ownA = a.owned, ownB = b.owned;
  c.run = [&e, sa, sb, ts, tg, p, ownA, ownB] {
    e.slerp(sa, sb, *ts, std::span<glm::quat>(tg.data, tg.n), p);
    tg.finish();
  };
  if (ord == Order::Xyzw) {
    c.launch = [&e, sa, sb, ts, tg, p, ownA, ownB] {
      return e.slerpAsync(sa, sb, *ts, std::span<glm::quat>(tg.data, tg.n), p);
    };
  }
  c.result = o;
  c.keep.push_back(o);
  keepInputs(c, a, b);
  return c;
}

Call prepareCompose(Engine& e, py::handle a, py::handle b, const std::string& order,
                    py::handle out) {
  const Order ord = parseOrder(order);
  QuatArg qa = quatArg(a, "a", ord, std::nullopt);
  QuatArg qb = quatArg(b, "b", ord, qa.uniform ? std::nullopt : std::optional(qa.count));
  const std::size_t n = qa.uniform ? (qb.uniform ? 1 : qb.count) : qa.count;
  Call c;
  py::array o = quatOut(out, n);
  const QuatTarget tg = target(o, n, ord);
  std::span<const glm::quat> sa;
  if (qa.uniform) {
    qa.owned = std::make_shared<std::vector<glm::quat>>(n, glm::quat(qa.one));
    sa = {qa.owned->data(), n};
  } else {
    sa = {qa.many, qa.count};
  }
  auto ownA = qa.owned, ownB = qb.owned;
  if (qb.uniform) {
    const glm::quat one(qb.one);
    c.run = [&e, sa, one, tg, ownA] {
      e.compose(sa, one, std::span<glm::quat>(tg.data, tg.n));
      tg.finish();
    };
    if (ord == Order::Xyzw) {
      c.launch = [&e, sa, one, tg, ownA] {
        return e.composeAsync(sa, one, std::span<glm::quat>(tg.data, tg.n));
      };
    }
  } else {
    const std::span<const glm::quat> sb(qb.many, qb.count);
    c.run = [&e, sa, sb, tg, ownA, ownB] {
      e.compose(sa, sb, std::span<glm::quat>(tg.data, tg.n));
      tg.finish();
    };
    if (ord == Order::Xyzw) {
      c.launch = [&e, sa, sb, tg, ownA, ownB] {
        return e.composeAsync(sa, sb, std::span<glm::quat>(tg.data, tg.n));
      };
    }
  }
  c.result = o;
  c.keep.push_back(o);
  keepInputs(c, qa, qb);
  return c;
}

}  // namespace vkrot::python
