// The glm and Eigen peer loops built for the machine that builds them: -O3 -march=native
// (bench/CMakeLists.txt), in a shared library whose symbols are hidden but for these loops, so
// that the inline glm and Eigen functions it instantiates are its own and not the portable
// build's (or the reverse, which one static link would allow).
#include "peers.hpp"

#define VKROT_PEERS_NAMESPACE peers_native
#include "peer_loops.inl"
