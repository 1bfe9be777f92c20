// vkrot's scalar reference for the reductions (mean rotation, alignment): the block sums the
// kernels reduce_mean.comp / reduce_pairs.comp compute (float terms, Kahan), the same sums in
// double (the host's tail; the CPU fast path forms these very terms and adds them four at a time
// pairwise in float, then in double), and the host solves in double.
#pragma once

#include <array>
#include <cstddef>

#include "vkrot/alignment.hpp"
#include "vkrot/export.hpp"

VKROT_API_BEGIN
namespace vkrot::ref {

// Partial record sizes (interface.h kReduceMeanPartialFloats / kReducePairsPartialFloats).
inline constexpr std::size_t kMeanSums = 12;
inline constexpr std::size_t kPairSums = 20;

// Sums of one block of n quaternions q (xyzw floats) with weights w (nullptr: all 1) as
// reduce_mean.comp forms them: out = the kernel's partial record. Float terms, Kahan.
void meanBlockKahan(const float* q, const float* w, std::size_t n, float* out);
// The same sums with float terms added in double (no compensation needed): out += them.
void meanSumsDouble(const float* q, const float* w, std::size_t n, double* out);

// Sums of one block of n point pairs (stride 3 or 4 floats) with weights w (nullptr: all 1) and
// offsets, as reduce_pairs.comp forms them: out = the kernel's partial record.
void pairsBlockKahan(const float* a, const float* b, unsigned stride, const float* w, std::size_t n,
                     const float* offsetA, const float* offsetB, float* out);
// The same in double: out += them.
void pairsSumsDouble(const float* a, const float* b, unsigned stride, const float* w, std::size_t n,
                     const float* offsetA, const float* offsetB, double* out);

// The mean from the summed record (kMeanSums doubles): the dominant eigenvector of M.
MeanRotation meanFromSums(const std::array<double, kMeanSums>& sums);

// align_vectors from the summed record (kPairSums doubles, offsets 0), n pairs.
VectorAlignment kabschFromSums(const std::array<double, kPairSums>& sums, std::size_t n);

// Umeyama from the summed record with a = dst, b = src shifted by offsetA / offsetB.
RigidAlignment umeyamaFromSums(const std::array<double, kPairSums>& sums, const double* offsetA,
                               const double* offsetB, bool withScaling);

}  // namespace vkrot::ref

VKROT_API_END
