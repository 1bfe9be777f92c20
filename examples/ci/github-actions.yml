# A CI workflow that runs vkrot's tests on lavapipe (no GPU) in a Debian 12 container: the same
# two scripts as the Dockerfile and .ci/run (docs/headless-ci.md). Copy it to
# .github/workflows/ in a repository that holds vkrot.
name: vulkan-tests
on: [push, pull_request]
jobs:
  suite:
    runs-on: ubuntu-latest
    container: debian:12
    timeout-minutes: 90
    env:
      VKROT_LAVAPIPE: "1"                    # every Vulkan test on lavapipe
      MESA_SHADER_CACHE_DIR: /tmp/mesa-cache  # kept between runs by the cache step
    steps:
      - uses: actions/checkout@v4
      - uses: actions/cache@v4
        with:
          path: /tmp/mesa-cache
          key: mesa-shader-cache-${{ github.sha }}
          restore-keys: mesa-shader-cache-
      - run: scripts/install-deps.sh
      - run: scripts/test.sh
