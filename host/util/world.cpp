#include "host/util/world.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#ifdef MLTEDIT_WITH_MPI
#include <mpi.h>
#endif

namespace mltedit::world {
namespace {
int g_rank = 0, g_size = 1;
uint64_t g_reduced = 0;
bool g_mpi = false;

bool launched_by_mpi() {
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
        if (std::getenv(v)) return true;
    return false;
}

#ifdef MLTEDIT_WITH_MPI
void check(int err, const char* what) {
    if (err != MPI_SUCCESS) {
        char text[MPI_MAX_ERROR_STRING];
        int len = 0;
        MPI_Error_string(err, text, &len);
        abort_job(std::string(what) + ": " + std::string(text, len));
    }
}
#endif
} // namespace

bool mpi_built() {
#ifdef MLTEDIT_WITH_MPI
    return true;
#else
    return false;
#endif
}

void init(int* argc, char*** argv) {
#ifdef MLTEDIT_WITH_MPI
    if (!launched_by_mpi()) return;
    MPI_Init(argc, argv);
    g_mpi = true;
    // Errors return codes (checked, and turned into abort_job) rather than killing silently.
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
    MPI_Comm_size(MPI_COMM_WORLD, &g_size);
#else
    (void)argc;
    (void)argv;
    if (launched_by_mpi() && std::getenv("OMPI_COMM_WORLD_SIZE") &&
        std::strcmp(std::getenv("OMPI_COMM_WORLD_SIZE"), "1") != 0) {
        std::fprintf(stderr, "mltedit: started by mpirun with %s ranks, but this build has no "
                             "MPI (install libopenmpi-dev and rebuild)\n",
                     std::getenv("OMPI_COMM_WORLD_SIZE"));
        std::exit(1);
    }
#endif
}

void finalize() {
#ifdef MLTEDIT_WITH_MPI
    if (g_mpi) MPI_Finalize();
    g_mpi = false;
#endif
}

void fault_point() {
    const char* v = std::getenv("MLTEDIT_FAULT_RANK");
    if (v && std::atoi(v) == g_rank && g_size > 1)
        throw std::runtime_error("fault injected on this rank (MLTEDIT_FAULT_RANK)");
}

void refuse_clocks(double time_budget, double progressive) {
    if (g_size > 1 && (time_budget > 0 || progressive > 0))
        throw std::runtime_error(
            "--time and --progressive run in one process: under mpirun every rank must stop at "
            "the same sample, which a clock cannot promise");
}

int rank() { return g_rank; }
int size() { return g_size; }

std::pair<size_t, size_t> share_of(size_t n, int r) {
    return {n * (size_t)r / (size_t)g_size, n * (size_t)(r + 1) / (size_t)g_size};
}

std::pair<size_t, size_t> share(size_t n) { return share_of(n, g_rank); }

uint64_t reduced_bytes() { return g_reduced; }

void sum(std::vector<int64_t>& v) {
    if (g_size > 1) g_reduced += v.size() * sizeof(int64_t);
#ifdef MLTEDIT_WITH_MPI
    if (g_size > 1 && !v.empty())
        check(MPI_Allreduce(MPI_IN_PLACE, v.data(), (int)v.size(), MPI_INT64_T, MPI_SUM,
                            MPI_COMM_WORLD),
              "summing a film over the ranks");
#else
    (void)v;
#endif
}

void sum(std::vector<uint32_t>& v) {
    if (g_size > 1) g_reduced += v.size() * sizeof(uint32_t);
#ifdef MLTEDIT_WITH_MPI
    if (g_size > 1 && !v.empty())
        check(MPI_Allreduce(MPI_IN_PLACE, v.data(), (int)v.size(), MPI_UINT32_T, MPI_SUM,
                            MPI_COMM_WORLD),
              "summing counters over the ranks");
#else
    (void)v;
#endif
}

void gather_shares(void* v, size_t n, size_t item_bytes) {
    if (g_size > 1) g_reduced += n * item_bytes;
#ifdef MLTEDIT_WITH_MPI
    if (g_size <= 1) return;
    std::vector<int> counts(g_size), displs(g_size);
    for (int r = 0; r < g_size; ++r) {
        auto [b, e] = share_of(n, r);
        if ((e - b) * item_bytes > (size_t)0x7fffffff || b * item_bytes > (size_t)0x7fffffff)
            abort_job("a gathered range exceeds 2 GiB");
        counts[r] = (int)((e - b) * item_bytes);
        displs[r] = (int)(b * item_bytes);
    }
    check(MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, v, counts.data(), displs.data(),
                         MPI_BYTE, MPI_COMM_WORLD),
          "gathering the ranks' results");
#else
    (void)v;
    (void)n;
    (void)item_bytes;
#endif
}

void abort_job(const std::string& message) {
    const std::string prefix = "mltedit: ";
    const std::string text =
        message.rfind(prefix, 0) == 0 ? message.substr(prefix.size()) : message;
    std::fprintf(stderr, "mltedit: rank %d of %d: %s\n", g_rank, g_size, text.c_str());
    std::fflush(stderr);
#ifdef MLTEDIT_WITH_MPI
    if (g_mpi) MPI_Abort(MPI_COMM_WORLD, 1);
#endif
    std::exit(1);
}

} // namespace mltedit::world
