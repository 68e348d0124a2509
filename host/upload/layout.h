// layout.h: the host's sizes of the structs shared with the kernels, in the order
// kernels/introspect.cl reports them (MLT_SHARED_STRUCTS in kernels/shared/core/types.h), and
// compile-time checks of those sizes (STYLE.md §1).
#pragma once

#include "kernels/shared/core/types.h"

#include <cstdint>
#include <string>
#include <vector>

#define MLT_LAYOUT_ASSERT_(name, size) static_assert(sizeof(name) == size, #name " layout");
MLT_SHARED_STRUCTS(MLT_LAYOUT_ASSERT_)
#undef MLT_LAYOUT_ASSERT_

namespace mltedit {

struct StructSize {
    std::string name;
    uint32_t size;
};

inline std::vector<StructSize> host_struct_sizes() {
#define MLT_STRUCT_SIZE_(name, size) {#name, sizeof(name)},
    return {MLT_SHARED_STRUCTS(MLT_STRUCT_SIZE_)};
#undef MLT_STRUCT_SIZE_
}

} // namespace mltedit
