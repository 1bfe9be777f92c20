// vkrot_bench --convert (convert_rows.hpp).
#include "convert_rows.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <random>
#include <thread>

#include <Eigen/Geometry>
#include <glm/gtc/quaternion.hpp>

#include "best_of.hpp"
#include "peers.hpp"
#include "vkrot/engine.hpp"

namespace bench {
namespace {

struct Case {
  const char* name;
  vkrot::RotationLayout from, to;
};

}  // namespace

int runConvertRows(const std::vector<std::string>& args) {
  const bool quick = std::find(args.begin(), args.end(), "--quick") != args.end();
  std::size_t n = quick ? std::size_t(1) << 16 : std::size_t(32) << 20;
  for (std::size_t i = 0; i + 1 < args.size(); ++i) {
    if (args[i] == "--sizes") {
      const std::string& s = args[i + 1];
      const char unit = s.empty() ? ' ' : s.back();
      n = std::stoull(s) * (unit == 'M' ? std::size_t(1) << 20 : unit == 'K' ? std::size_t(1) << 10 : 1);
    }
  }
  const int reps = quick ? 1 : 3;
  const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  vkrot::ref::EulerSequence zyx;  // intrinsic zyx (yaw, pitch, roll)
  const Case cases[] = {
      {"quat->matrix", {vkrot::RotationFormat::QuatXyzw}, {vkrot::RotationFormat::Matrix}},
      {"matrix->quat", {vkrot::RotationFormat::Matrix}, {vkrot::RotationFormat::QuatXyzw}},
      {"quat->euler-zyx", {vkrot::RotationFormat::QuatXyzw}, {vkrot::RotationFormat::Euler, zyx, false}},
      {"euler-zyx->quat", {vkrot::RotationFormat::Euler, zyx, false}, {vkrot::RotationFormat::QuatXyzw}},
  };

  std::vector<std::pair<std::string, std::unique_ptr<vkrot::Engine>>> engines;
  {
    vkrot::EngineOptions o;
    o.backend = vkrot::Backend::CpuFast;
    engines.emplace_back("vkrot cpu-fast", std::make_unique<vkrot::Engine>(o));
  }
  try {
    vkrot::EngineOptions o;
    o.backend = vkrot::Backend::Vulkan;
    auto e = std::make_unique<vkrot::Engine>(o);
    engines.emplace_back("vkrot vulkan (" + e->describe() + ")", std::move(e));
  } catch (const std::exception& e) {
    std::printf("no Vulkan engine: %s\n", e.what());
  }

  std::mt19937 rng(1);
  std::normal_distribution<float> g;
  std::uniform_real_distribution<float> ang(-3.0f, 3.0f);
  std::printf("conversions, N = %zu, best of %d, stream limit on %u threads measured per row\n", n, reps, threads);
  std::printf("%-16s %-60s %9s %8s %8s %7s\n", "op", "path", "ms", "Mrot/s", "GB/s", "%strm");
  for (const Case& c : cases) {
    const std::size_t fi = vkrot::floatsPerRotation(c.from.format), fo = vkrot::floatsPerRotation(c.to.format);
    std::vector<float> in(fi * n), out(fo * n, 0.0f);
    // inputs: random unit quaternions in the input format
    {
      std::vector<float> q(4 * n);
      for (std::size_t i = 0; i < n; ++i) {
        glm::vec4 v(g(rng), g(rng), g(rng), g(rng));
        v = glm::normalize(v);
        q[4 * i] = v.x, q[4 * i + 1] = v.y, q[4 * i + 2] = v.z, q[4 * i + 3] = v.w;
      }
      engines.front().second->convert({vkrot::RotationFormat::QuatXyzw}, q, c.from, in);
    }
    const double bytes = double(n) * double(fi + fo) * 4.0;
    // the stream limit over the same bytes: an in-place r+w pass over half of them
    std::vector<float> stream((fi + fo) * n / 2, 1.0f);
    const double ts = best(reps, [&] { peers::streamScaleThreads(stream.data(), stream.size(), 1.0f, threads, 1); });
    const double streamGBs = double(stream.size()) * 8.0 / ts / 1e9;
    const auto print = [&](const std::string& path, double t) {
      std::printf("%-16s %-60.60s %9.2f %8.1f %8.2f %6.0f%%\n", c.name, path.c_str(), t * 1e3, double(n) / t / 1e6,
                  bytes / t / 1e9, 100.0 * bytes / t / 1e9 / streamGBs);
      std::fflush(stdout);  // each row as it is measured
    };
    print("limit: in-place stream r+w (" + std::to_string(threads) + " threads)", ts);
    for (auto& [name, engine] : engines) {
      engine->convert(c.from, in, c.to, out);  // warm
      print(name, best(reps, [&] { engine->convert(c.from, in, c.to, out); }));
    }
    // scalar peers, one thread
    const auto* qs = reinterpret_cast<const glm::quat*>(in.data());
    const auto* ms = in.data();
    std::function<void()> glmLoop, eigenLoop;
    if (c.from.format == vkrot::RotationFormat::QuatXyzw && c.to.format == vkrot::RotationFormat::Matrix) {
      glmLoop = [&] {
        for (std::size_t i = 0; i < n; ++i) {
          const glm::mat3 m = glm::transpose(glm::mat3_cast(qs[i]));  // row-major out
          std::copy(&m[0][0], &m[0][0] + 9, &out[9 * i]);
        }
      };
      eigenLoop = [&] {
        for (std::size_t i = 0; i < n; ++i) {
          const Eigen::Map<const Eigen::Quaternionf> q(&in[4 * i]);
          Eigen::Map<Eigen::Matrix<float, 3, 3, Eigen::RowMajor>> dst(&out[9 * i]);
          dst = q.normalized().toRotationMatrix();
        }
      };
    } else if (c.from.format == vkrot::RotationFormat::Matrix) {
      glmLoop = [&] {
        for (std::size_t i = 0; i < n; ++i) {
          glm::mat3 m;
          for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 3; ++k) m[k][r] = ms[9 * i + 3 * r + k];
          const glm::quat q = glm::quat_cast(m);
          out[4 * i] = q.x, out[4 * i + 1] = q.y, out[4 * i + 2] = q.z, out[4 * i + 3] = q.w;
        }
      };
      eigenLoop = [&] {
        for (std::size_t i = 0; i < n; ++i) {
          const Eigen::Map<const Eigen::Matrix<float, 3, 3, Eigen::RowMajor>> m(&ms[9 * i]);
          Eigen::Map<Eigen::Quaternionf> dst(&out[4 * i]);
          dst = Eigen::Quaternionf(Eigen::Matrix3f(m));
        }
      };
    } else if (c.to.format == vkrot::RotationFormat::Euler) {
      glmLoop = [&] {  // glm::eulerAngles: extrinsic xyz (pitch, yaw, roll), the same work
        for (std::size_t i = 0; i < n; ++i) {
          const glm::vec3 e = glm::eulerAngles(qs[i]);
          out[3 * i] = e.z, out[3 * i + 1] = e.y, out[3 * i + 2] = e.x;
        }
      };
      eigenLoop = [&] {
        for (std::size_t i = 0; i < n; ++i) {
          const Eigen::Map<const Eigen::Quaternionf> q(&in[4 * i]);
          Eigen::Map<Eigen::Vector3f> dst(&out[3 * i]);
          dst = q.toRotationMatrix().eulerAngles(2, 1, 0);
        }
      };
    } else {
      glmLoop = [&] {  // glm::quat(vec3): extrinsic xyz angles, the same work
        for (std::size_t i = 0; i < n; ++i) {
          const glm::quat q(glm::vec3(in[3 * i + 2], in[3 * i + 1], in[3 * i]));
          out[4 * i] = q.x, out[4 * i + 1] = q.y, out[4 * i + 2] = q.z, out[4 * i + 3] = q.w;
        }
      };
      eigenLoop = [&] {
        for (std::size_t i = 0; i < n; ++i) {
          const Eigen::Quaternionf q = Eigen::AngleAxisf(in[3 * i], Eigen::Vector3f::UnitZ()) *
                                       Eigen::AngleAxisf(in[3 * i + 1], Eigen::Vector3f::UnitY()) *
                                       Eigen::AngleAxisf(in[3 * i + 2], Eigen::Vector3f::UnitX());
          Eigen::Map<Eigen::Quaternionf> dst(&out[4 * i]);
          dst = q;
        }
      };
    }
    print("glm scalar loop (1 thread)", best(reps, glmLoop));
    print("Eigen scalar loop (1 thread)", best(reps, eigenLoop));
  }
  return 0;
}

}  // namespace bench
