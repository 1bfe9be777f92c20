# vkrot's CI on Debian 12 with no GPU (lavapipe): the project's own scripts, nothing else
# (docs/headless-ci.md).
#   docker build -t vkrot-ci .
#   docker run --rm vkrot-ci                          # all of .ci/run
#   docker run --rm vkrot-ci scripts/test.sh --suite  # the suite alone
FROM debian:12
WORKDIR /src
# The packages first, in a layer of their own: it is rebuilt only when the list changes.
COPY scripts/install-deps.sh scripts/
RUN scripts/install-deps.sh
COPY . .
ENV VKROT_LAVAPIPE=1
CMD ["scripts/test.sh"]
