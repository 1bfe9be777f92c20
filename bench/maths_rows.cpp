// vkrot_bench --maths (maths_rows.hpp).
#include "maths_rows.hpp"

#include <algorithm>
#include <cmath>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <thread>

#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // Eigen's fixed-size SVD (GCC 12)
#include <Eigen/Dense>
#include <glm/gtc/quaternion.hpp>

#include "best_of.hpp"
#include "harness.hpp"
#include "vkrot/alignment.hpp"
#include "vkrot/engine.hpp"

namespace bench {
namespace {

// The read limit: every thread sums its own contiguous slice of p (4 independent float sums,
// so the adds are not the bound).
double readStream(const float* p, std::size_t n, unsigned threads) {
  std::atomic<float> sink{0.0f};
  std::vector<std::thread> pool;
  for (unsigned k = 0; k < threads; ++k) {
    pool.emplace_back([&, k] {
      const std::size_t b = n * k / threads, e = n * (k + 1) / threads;
      float s0 = 0, s1 = 0, s2 = 0, s3 = 0;
      std::size_t i = b;
      for (; i + 4 <= e; i += 4) s0 += p[i], s1 += p[i + 1], s2 += p[i + 2], s3 += p[i + 3];
      for (; i < e; ++i) s0 += p[i];
      sink = sink + s0 + s1 + s2 + s3;
    });
  }
  for (auto& t : pool) t.join();
  return sink;
}

}  // namespace

int runMathsRows(const std::vector<std::string>& args) {
  const bool quick = std::find(args.begin(), args.end(), "--quick") != args.end();
  const std::size_t n = sizeArgument(args, quick ? std::size_t(1) << 16 : std::size_t(32) << 20);
  const int reps = quick ? 1 : 3;
  const unsigned threads = std::max(1u, std::thread::hardware_concurrency());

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

  std::vector<std::string> failures;  // results checked against the peers (the smoke test's point)
  std::mt19937 rng(3);
  std::normal_distribution<float> g;
  std::vector<glm::quat> q(n);
  for (auto& v : q) v = glm::quat(g(rng), g(rng), g(rng), g(rng));
  std::vector<glm::vec3> a(n), b(n);
  const glm::quat r = glm::normalize(glm::quat(0.9f, 0.1f, -0.3f, 0.2f));
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = glm::vec3(g(rng), g(rng), g(rng));
    b[i] = r * a[i] + 0.01f * glm::vec3(g(rng), g(rng), g(rng));
  }

  std::printf("rotation maths, N = %zu, best of %d; %%read = %% of a %u-thread read stream over the same bytes\n", n,
              reps, threads);
  std::printf("%-18s %-60s %9s %8s %8s %7s\n", "op", "path", "ms", "Melem/s", "GB/s", "%read");
  const auto section = [&](const char* op, double bytes, const float* data, std::size_t floats) {
    const double tr = best(reps, [&] { (void)readStream(data, floats, threads); });
    const double limit = double(floats) * 4.0 / tr / 1e9;
    return [=](const std::string& path, double t) {
      std::printf("%-18s %-60.60s %9.2f %8.1f %8.2f %6.0f%%\n", op, path.c_str(), t * 1e3, double(n) / t / 1e6,
                  bytes / t / 1e9, 100.0 * bytes / t / 1e9 / limit);
      std::fflush(stdout);
    };
  };

  // Mean rotation: reads 16 B per quaternion.
  {
    const auto print = section("mean", 16.0 * double(n), &q[0].x, 4 * n);
    print("limit: read stream", best(reps, [&] { (void)readStream(&q[0].x, 4 * n, threads); }));
    Eigen::Vector4d peer;
    print("Eigen scalar loop (1 thread)", best(reps, [&] {
            Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
            for (const glm::quat& v : q) {
              const Eigen::Vector4d x(v.x, v.y, v.z, v.w);
              m.noalias() += x * x.transpose() / x.squaredNorm();
            }
            const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(m);
            peer = eig.eigenvectors().col(3);
          }));
    for (auto& [name, engine] : engines) {
      vkrot::MeanRotation m;
      print(name, best(reps, [&] { m = engine->meanRotation(q); }));
      const glm::dquat& mr = m.rotation;
      const double dot = std::abs(mr.x * peer(0) + mr.y * peer(1) + mr.z * peer(2) + mr.w * peer(3));
      if (!(dot > 1.0 - 1e-9)) failures.push_back(name + " mean: |dot| with the Eigen mean " + std::to_string(dot));
    }
  }
  // Kabsch (alignVectors): reads 24 B per pair.
  {
    const auto print = section("align (Kabsch)", 24.0 * double(n), &a[0].x, 3 * n);
    print("limit: read stream", best(reps, [&] {
            (void)readStream(&a[0].x, 3 * n, threads);
            (void)readStream(&b[0].x, 3 * n, threads);
          }));
    for (auto& [name, engine] : engines) {
      vkrot::VectorAlignment v;
      print(name, best(reps, [&] { v = engine->alignVectors(a, b); }));
      // a ~ R b with b = r a (+ noise): R is r's inverse
      const glm::dquat rinv = glm::conjugate(glm::dquat(r));
      const double dot = std::abs(glm::dot(v.rotation, rinv));
      if (!(dot > 1.0 - 1e-6)) failures.push_back(name + " align: |dot| with the true rotation " + std::to_string(dot));
    }
    print("Eigen scalar loop (1 thread)", best(reps, [&] {
            Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
            for (std::size_t i = 0; i < n; ++i) {
              h.noalias() += Eigen::Vector3d(a[i].x, a[i].y, a[i].z) * Eigen::Vector3d(b[i].x, b[i].y, b[i].z).transpose();
            }
            const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
            if (svd.singularValues()(0) < 0.0) std::printf("?");
          }));
  }
  // Keyframe slerp: 32 keyframes, n query times (4 B in, 16 B out).
  {
    constexpr std::size_t kKeys = 32;
    std::vector<double> keyTimes(kKeys);
    std::vector<glm::dquat> keys(kKeys);
    for (std::size_t k = 0; k < kKeys; ++k) {
      keyTimes[k] = 0.1 * double(k);
      keys[k] = glm::normalize(glm::dquat(g(rng), g(rng), g(rng), g(rng)));
    }
    std::uniform_real_distribution<float> ut(0.0f, float(keyTimes.back()));
    std::vector<float> t(n);
    for (float& v : t) v = ut(rng);
    std::vector<glm::quat> out(n);
    const auto print = section("keyframe slerp", 20.0 * double(n), t.data(), n);
    print("limit: read stream", best(reps, [&] {
            (void)readStream(t.data(), n, threads);
            (void)readStream(&out[0].x, 4 * n, threads);
          }));
    std::vector<std::vector<glm::quat>> results;
    for (auto& [name, engine] : engines) {
      print(name, best(reps, [&] { engine->slerpKeyframes(keyTimes, keys, t, out); }));
      results.push_back(out);
    }
    std::vector<glm::quat> keysF(kKeys);
    for (std::size_t k = 0; k < kKeys; ++k) keysF[k] = glm::quat(keys[k]);
    std::vector<float> timesF(keyTimes.begin(), keyTimes.end());
    print("glm::slerp + std::upper_bound (1 thread)", best(reps, [&] {
            for (std::size_t i = 0; i < n; ++i) {
              const std::size_t k = std::min<std::size_t>(
                  std::max<std::ptrdiff_t>(std::upper_bound(timesF.begin(), timesF.end(), t[i]) - timesF.begin(), 1) - 1,
                  kKeys - 2);
              const float u = (t[i] - timesF[k]) / (timesF[k + 1] - timesF[k]);
              out[i] = glm::slerp(keysF[k], keysF[k + 1], u);
            }
          }));
    for (std::size_t e = 0; e < results.size(); ++e) {
      for (std::size_t i = 0; i < n; i += 997) {
        if (!(std::abs(glm::dot(results[e][i], out[i])) > 1.0f - 1e-5f)) {
          failures.push_back(engines[e].first + " keyframe slerp: query " + std::to_string(i) + " differs from glm");
          break;
        }
      }
    }
  }
  for (const std::string& f : failures) std::printf("MISMATCH: %s\n", f.c_str());
  return failures.empty() ? 0 : 1;
}

}  // namespace bench
