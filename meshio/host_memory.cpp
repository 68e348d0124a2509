#include "meshio/host_memory.h"

#include <fmt/format.h>

#include <unistd.h>

namespace mltedit {

unsigned long long physical_memory_bytes() {
    const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
    return pages > 0 && page > 0 ? (unsigned long long)pages * (unsigned long long)page : 0;
}

std::string format_gib(unsigned long long bytes) {
    return fmt::format("{:.1f} GiB", (double)bytes / (1024.0 * 1024.0 * 1024.0));
}

} // namespace mltedit
