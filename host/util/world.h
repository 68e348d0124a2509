// world.h: the processes of one job (issue 16). Under `mpirun -np N`, N ranks share one image:
// each renders its share of pixels or chains, and their results are combined exactly (integer
// sums of the fixed-point films, gathers of float ranges in rank order), so 1, 2 or 3 ranks give
// the same bits as one process. Without mpirun (or in a build without MPI) the world is one rank
// and every call below is the identity.
//
// MPI is initialised only when the process was started by an MPI launcher (Open MPI's
// OMPI_COMM_WORLD_SIZE, or PMI_SIZE / PMIX_RANK), so a plain run never pays for it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace mltedit::world {

void init(int* argc, char*** argv);
void finalize();
int rank();
int size();
inline bool distributed() { return size() > 1; }
bool mpi_built(); // this binary was built with MPI

// This rank's part [begin, end) of n items cut into size() contiguous parts in rank order.
std::pair<size_t, size_t> share(size_t n);
std::pair<size_t, size_t> share_of(size_t n, int rank);

// Exact element-wise sums over the ranks, in place, on every rank.
void sum(std::vector<int64_t>& v);
void sum(std::vector<uint32_t>& v);

// `v` holds n items of `item_bytes` each; this rank's share(n) is filled. Afterwards every rank
// holds every rank's part, byte for byte.
void gather_shares(void* v, size_t n, size_t item_bytes);

// MLTEDIT_FAULT_RANK=R (for tests): rank R of a distributed job throws here, at the start of
// sampling, to check that a failing rank ends the job with its message and no output.
void fault_point();

// Under mpirun, --time and --progressive are refused (a clock would stop ranks at different
// samples).
void refuse_clocks(double time_budget, double progressive);

// Bytes this rank has passed through sum() and gather_shares() so far (their buffers' sizes):
// what a distributed run reduces per image, as recorded in mltedit:reduced_bytes.
uint64_t reduced_bytes();

// Ends the job from any rank: prints "mltedit: rank R of N: MESSAGE" on stderr and aborts every
// rank (MPI_Abort; mpirun forwards the message to its own stderr, and the other ranks' outputs
// are never committed: only rank 0 writes, after every collective call).
[[noreturn]] void abort_job(const std::string& message);

} // namespace mltedit::world
