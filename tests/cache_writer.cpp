// A process that writes vkrot's pipeline cache in directory argv[1]: one Engine on its own
// device, every kernel used once (each new pipeline saves the cache). concurrency_test runs
// eight at once.
#include <cstdio>
#include <vector>

#include "vkrot/engine.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: cache_writer <directory>\n");
    return 2;
  }
  try {
    vkrot::EngineOptions options;
    options.backend = vkrot::Backend::Vulkan;
    options.pipelineCacheDir = argv[1];
    vkrot::Engine e(options);
    const auto q = vkrot::ref::quatFromWxyz(0.0f, 0.0f, 0.0f, 1.0f);
    std::vector<glm::vec3> p3(100, glm::vec3(1, 0, 0));
    std::vector<glm::vec4> p4(100, glm::vec4(1, 0, 0, 1));
    std::vector<glm::quat> qs(100, q), out(100);
    std::vector<glm::vec4> aa(100, glm::vec4(0, 0, 1, 1));
    std::vector<float> t(100, 0.5f);
    e.rotate(q, p3);
    e.rotate(q, p4);
    e.rotate(qs, p3);
    e.rotateAxisAngle(glm::dvec3(0, 0, 1), 1.0, p4);
    e.rotateAxisAngle(aa, p3);
    e.slerp(qs, qs, t, out);
    e.slerp(q, q, t, out);
    e.compose(qs, qs, out);
    e.compose(qs, q, out);
    vkrot::Pose pose;
    pose.translation = glm::dvec3(1, 2, 3);
    e.transform(pose, p3);
    e.transformInterpolated(pose, pose, t, p4);
    return p3[0].x == p3[0].x ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cache_writer: %s\n", e.what());
    return 1;
  }
}
