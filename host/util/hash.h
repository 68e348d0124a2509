// hash.h: FNV-1a 64-bit, a stable hash for cache keys (program binaries, source images). Stable
// across runs and platforms, unlike std::hash.
#pragma once

#include <cstdint>
#include <string>

namespace mltedit {

class Fnv1a64 {
  public:
    Fnv1a64& add(const void* data, size_t size) {
        const unsigned char* p = static_cast<const unsigned char*>(data);
        for (size_t i = 0; i < size; ++i)
            h_ = (h_ ^ p[i]) * 0x100000001b3ull;
        return *this;
    }
    // Strings are length-prefixed so that ("ab", "c") and ("a", "bc") differ.
    Fnv1a64& add(const std::string& s) {
        uint64_t n = s.size();
        add(&n, sizeof n);
        return add(s.data(), s.size());
    }
    uint64_t value() const { return h_; }

  private:
    uint64_t h_ = 0xcbf29ce484222325ull;
};

} // namespace mltedit
