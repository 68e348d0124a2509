// kernel_args.h: sets a kernel's arguments in declaration order, checked against the kernel.
//
//   KernelArgs args(kernel);
//   args.scene(device_scene).value(params).buffer<float>(importance).buffer<cl_long>(film);
//   const size_t pass_arg = args.index_of_next();   // an argument re-set per launch
//   args.value(PtPass{});
//   args.done();                                    // every parameter set?
//   ...  args.reset(pass_arg, pass);                // per launch, type-checked again
//
// Each call sets the next parameter. Its type is compared with the kernel's declared type name
// (CL_KERNEL_ARG_TYPE_NAME; programs are built with -cl-kernel-arg-info), so an argument out of
// order fails at once with the kernel's and the parameter's names; done() checks the count
// against CL_KERNEL_NUM_ARGS. Where a device does not report type names the count is still
// checked. Buffers name their element type (buffer<float>), which is what the check compares.
#pragma once

#include "host/cl/device.h"
#include "kernels/shared/core/types.h"

#include <CL/opencl.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace mltedit {

// The OpenCL C spelling of a host type that crosses to a kernel: scalars and the shared structs.
template <class T> struct ClTypeName;
#define MLT_CL_TYPE_NAME(host_type, cl_name)                                                       \
    template <> struct ClTypeName<host_type> { static constexpr const char* value = cl_name; };
MLT_CL_TYPE_NAME(float, "float")
MLT_CL_TYPE_NAME(int32_t, "int")
MLT_CL_TYPE_NAME(uint32_t, "uint")
MLT_CL_TYPE_NAME(int64_t, "long")
MLT_CL_TYPE_NAME(uint64_t, "ulong")
MLT_CL_TYPE_NAME(cl_float4, "float4")
// Every shared struct under its own name (MLT_SHARED_STRUCTS, kernels/shared/core/types.h).
#define MLT_CL_STRUCT_NAME_(name, size) MLT_CL_TYPE_NAME(name, #name)
MLT_SHARED_STRUCTS(MLT_CL_STRUCT_NAME_)
#undef MLT_CL_STRUCT_NAME_

class KernelArgs {
  public:
    explicit KernelArgs(cl::Kernel& kernel);

    // The MLT_SCENE_KERNEL_ARGS block (kernels/shared/geometry/scene_view.h), in its order. A
    // template, found by argument-dependent lookup, so that this OpenCL layer does not depend on
    // the upload layer that defines DeviceScene and set_scene_args.
    template <class Scene> KernelArgs& scene(const Scene& s) {
        set_scene_args(*this, s);
        return *this;
    }

    template <class T> KernelArgs& value(const T& v) {
        check(next_, ClTypeName<T>::value);
        kernel_.setArg((cl_uint)next_++, v);
        return *this;
    }
    template <class T> KernelArgs& buffer(const cl::Buffer& b) {
        check(next_, std::string(ClTypeName<T>::value) + "*");
        kernel_.setArg((cl_uint)next_++, b);
        return *this;
    }

    size_t index_of_next() const { return next_; }

    // Re-sets an argument already set through value().
    template <class T> void reset(size_t index, const T& v) {
        if (index >= next_) fail(index, "reset before it was set");
        check(index, ClTypeName<T>::value);
        kernel_.setArg((cl_uint)index, v);
    }

    // Throws unless every parameter of the kernel has been set.
    void done() const;

  private:
    void check(size_t index, const std::string& host_type) const;
    [[noreturn]] void fail(size_t index, const std::string& what) const;

    cl::Kernel& kernel_;
    std::string name_;
    size_t count_ = 0, next_ = 0;
    std::vector<std::string> types_, names_; // empty where the device reports no arg info
};

} // namespace mltedit
