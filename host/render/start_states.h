// start_states.h: how the chains' start states are drawn from a batch's bootstrap pool.
//
// Every chain starts at a pool sample drawn in proportion to its target I (Veach's start-up bias
// removal by resampling; ALGORITHM.md §3). The draws are systematic along a Morton order of the
// pool's tiles rather than independent. Each sample's expected number of chains is the same,
// chains x I_i / sum I, and a chain's random stream does not depend on which sample it starts
// from, so by linearity the batch's estimate keeps its expectation; the batches keep their own
// pools and offsets, so they stay independent and the batch-means variance honest. What changes
// is the spread: the number of chains starting in any stretch of the order, and so in any
// Morton-aligned block of the image, is within one of its expected share. Independent draws leave
// that count a multinomial variable, whose spread the short chains carry into the image as
// low-frequency error (README "Chains").
#pragma once

#include <cstdint>
#include <vector>

namespace mltedit {

// The pool's sample indices 0 .. n-1 ordered by their tile's position along a Morton curve over a
// gw x gh grid, the copies of one tile together. Sample i lies in tile i mod (gw gh), raster
// order (mlt_stratified_raster), copy i / (gw gh).
std::vector<uint32_t> pool_tile_order(uint32_t n, uint32_t gw, uint32_t gh);

// Systematic resampling (Kitagawa 1996): `draws` indices into w, the j-th the sample whose
// interval of the cumulative weights, taken in `order`, holds (j + u) / draws of their total, u in
// [0, 1). Sample i is drawn floor or ceil of draws w_i / sum w times, and with u uniform its
// expected count is draws w_i / sum w (a single draw j is not distributed as w / sum w: it is
// confined to its own stretch of the order). An all-zero w gives draws spread evenly over `order`.
std::vector<uint32_t> systematic_resample(const float* w, const std::vector<uint32_t>& order,
                                          uint32_t draws, double u);

} // namespace mltedit
