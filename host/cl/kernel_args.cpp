#include "host/cl/kernel_args.h"

#include <fmt/format.h>

namespace mltedit {

KernelArgs::KernelArgs(cl::Kernel& kernel) : kernel_(kernel) {
    name_ = kernel.getInfo<CL_KERNEL_FUNCTION_NAME>();
    count_ = kernel.getInfo<CL_KERNEL_NUM_ARGS>();
    // Type names need -cl-kernel-arg-info (build_kernel_program passes it); a device or a
    // cached binary without them answers CL_KERNEL_ARG_INFO_NOT_AVAILABLE, and then only the
    // count is checked.
    try {
        for (cl_uint i = 0; i < count_; ++i) {
            types_.push_back(kernel.getArgInfo<CL_KERNEL_ARG_TYPE_NAME>(i));
            names_.push_back(kernel.getArgInfo<CL_KERNEL_ARG_NAME>(i));
        }
    } catch (const cl::Error&) {
        types_.clear();
        names_.clear();
    }
    // Some implementations report the name with a trailing NUL or spaces.
    for (std::string& t : types_) {
        while (!t.empty() && (t.back() == '\0' || t.back() == ' '))
            t.pop_back();
    }
}

void KernelArgs::check(size_t index, const std::string& host_type) const {
    if (index >= count_)
        fail(index, fmt::format("the kernel has only {} parameters, the host passes more", count_));
    if (!types_.empty() && types_[index] != host_type)
        fail(index, fmt::format("declared {}, but the host passes {}", types_[index], host_type));
}

void KernelArgs::done() const {
    if (next_ == count_) return;
    std::string missing = next_ < names_.size() ? fmt::format(" (from {} on)", names_[next_]) : "";
    throw OpenClError(fmt::format("kernel {}: the host sets {} arguments, the kernel declares {}{}",
                                  name_, next_, count_, missing));
}

void KernelArgs::fail(size_t index, const std::string& what) const {
    std::string param = index < names_.size() ? fmt::format(" ({})", names_[index]) : "";
    throw OpenClError(fmt::format("kernel {}: argument {}{}: {}", name_, index, param, what));
}

} // namespace mltedit
