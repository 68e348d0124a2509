cmake_minimum_required(VERSION 3.18)
project(mltedit VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
add_compile_options(-Wall -Wextra)

find_package(OpenCL REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(Catch2 REQUIRED)
find_package(Threads REQUIRED)
# Open MPI (issue 16) is optional: without it the binary is one process, and `mpirun` of it is
# refused with a message (host/util/world.h). -DMLTEDIT_MPI=OFF builds without it.
option(MLTEDIT_MPI "Build with MPI when it is found" ON)
if(MLTEDIT_MPI)
  find_package(MPI COMPONENTS CXX)
endif()
find_path(STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)
find_library(STB_LIBRARY stb REQUIRED) # Debian's libstb-dev ships the implementations

# ------------------------------------------------------------------------------------- layers
# The code is layered, and data flows one way (README, "Architecture"):
#   kernels  <  meshio  <  host/util, host/cl  <  host/upload  <  host/render  <  host/rerender
#   <  host/cli
# Every include is spelled from the repository root ("host/cl/device.h"). A layer compiles against
# a view of the tree (build/layers/<layer>/) that links in only itself and the layers below it,
# so including a higher layer's header fails to compile instead of quietly adding an arrow.
function(mltedit_layer_view view)
  set(dir ${CMAKE_BINARY_DIR}/layers/${view})
  foreach(folder ${ARGN})
    get_filename_component(parent ${dir}/${folder} DIRECTORY)
    file(MAKE_DIRECTORY ${parent})
    if(NOT EXISTS ${dir}/${folder})
      file(CREATE_LINK ${CMAKE_SOURCE_DIR}/${folder} ${dir}/${folder} SYMBOLIC)
    endif()
  endforeach()
endfunction()
set(LAYERS_KERNELS kernels)
set(LAYERS_MESHIO ${LAYERS_KERNELS} meshio)
set(LAYERS_CL ${LAYERS_KERNELS} host/util host/cl)
set(LAYERS_UPLOAD ${LAYERS_MESHIO} host/util host/cl host/upload)
set(LAYERS_RENDER ${LAYERS_UPLOAD} host/render)
set(LAYERS_RERENDER ${LAYERS_RENDER} host/rerender)
set(LAYERS_CLI ${LAYERS_RERENDER} host/cli)
foreach(view KERNELS MESHIO CL UPLOAD RENDER RERENDER CLI)
  string(TOLOWER ${view} name)
  mltedit_layer_view(${name} ${LAYERS_${view}})
endforeach()

# A static library of one layer: its sources, its view, and its allowed dependencies.
function(mltedit_layer target view)
  cmake_parse_arguments(L "" "" "SOURCES;DEPENDS" ${ARGN})
  add_library(${target} STATIC ${L_SOURCES})
  target_include_directories(${target} PUBLIC ${CMAKE_BINARY_DIR}/layers/${view})
  target_link_libraries(${target} PUBLIC ${L_DEPENDS})
endfunction()

# OpenCL C 1.2 headers shared with the host (STYLE.md §1-2): header-only, they include only
# kernels/.
add_library(mltedit_kernels INTERFACE)
target_include_directories(mltedit_kernels INTERFACE ${CMAKE_BINARY_DIR}/layers/kernels)

# ------------------------------------------------------------------ kernels embedded at build time
# Every kernels/*.cl and kernels/shared/**/*.h becomes a string in the binary (STYLE.md §3); the
# generated file lives in the build tree only. MLTEDIT_KERNEL_DIR overrides them at run time.
file(GLOB MLTEDIT_KERNEL_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/kernels/*.cl)
file(GLOB_RECURSE MLTEDIT_KERNEL_HEADERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/kernels/shared/*.h)
set(MLTEDIT_KERNEL_CPP ${CMAKE_BINARY_DIR}/generated/kernel_sources.cpp)
add_custom_command(
  OUTPUT ${MLTEDIT_KERNEL_CPP}
  COMMAND ${CMAKE_COMMAND} -DKERNEL_DIR=${CMAKE_SOURCE_DIR}/kernels -DOUTPUT=${MLTEDIT_KERNEL_CPP}
          -P ${CMAKE_SOURCE_DIR}/cmake/embed_kernels.cmake
  DEPENDS ${MLTEDIT_KERNEL_FILES} ${MLTEDIT_KERNEL_HEADERS}
          ${CMAKE_SOURCE_DIR}/cmake/embed_kernels.cmake
  COMMENT "Embedding OpenCL kernels")

# ------------------------------------------------------------------------------------- meshio
# pbrt scenes, meshes (OpenMesh) and images (OpenEXR, PNG): no OpenCL.
file(GLOB MESHIO_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/meshio/*.cpp)
mltedit_layer(mltedit_meshio meshio SOURCES ${MESHIO_SOURCES}
              DEPENDS mltedit_kernels OpenMeshCore OpenEXR::OpenEXR fmt::fmt ${STB_LIBRARY})
target_include_directories(mltedit_meshio PUBLIC ${STB_INCLUDE_DIR})
target_compile_definitions(mltedit_meshio PUBLIC _USE_MATH_DEFINES)

# ---------------------------------------------------------------------------------------- host
# util: hashing, progress; cl: devices, programs, kernel arguments (and the embedded sources).
file(GLOB HOST_UTIL_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/util/*.cpp)
file(GLOB HOST_CL_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/cl/*.cpp)
mltedit_layer(mltedit_cl cl SOURCES ${HOST_UTIL_SOURCES} ${HOST_CL_SOURCES} ${MLTEDIT_KERNEL_CPP}
              DEPENDS mltedit_kernels OpenCL::OpenCL fmt::fmt Threads::Threads)
target_compile_definitions(mltedit_cl PUBLIC CL_HPP_TARGET_OPENCL_VERSION=120
                           CL_HPP_MINIMUM_OPENCL_VERSION=120 CL_HPP_ENABLE_EXCEPTIONS)
if(MPI_CXX_FOUND)
  target_link_libraries(mltedit_cl PUBLIC MPI::MPI_CXX)
  target_compile_definitions(mltedit_cl PRIVATE MLTEDIT_WITH_MPI=1)
  message(STATUS "mltedit: MPI found (${MPI_CXX_LIBRARY_VERSION_STRING}); mpirun -np N works")
else()
  message(STATUS "mltedit: no MPI; the binary runs as one process")
endif()
# upload: a SceneDesc becomes geometry, BVH, light and material tables, then device buffers.
file(GLOB HOST_UPLOAD_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/upload/*.cpp)
mltedit_layer(mltedit_upload upload SOURCES ${HOST_UPLOAD_SOURCES}
              DEPENDS mltedit_meshio mltedit_cl)
# render: the integrators' drivers (path tracing, Markov chains, RJN16 sampling) and their films.
file(GLOB HOST_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/render/*.cpp)
mltedit_layer(mltedit_render render SOURCES ${HOST_RENDER_SOURCES} DEPENDS mltedit_upload)
# rerender: the methods, their estimators, NL-means and the blend.
file(GLOB HOST_RERENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/rerender/*.cpp)
mltedit_layer(mltedit_rerender rerender SOURCES ${HOST_RERENDER_SOURCES} DEPENDS mltedit_render)
# cli: one file per command.
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/cli/*.cpp)
add_executable(mltedit ${CMAKE_SOURCE_DIR}/host/main.cpp ${CLI_SOURCES})
target_include_directories(mltedit PRIVATE ${CMAKE_BINARY_DIR}/layers/cli)
target_link_libraries(mltedit PRIVATE mltedit_rerender CLI11::CLI11)

# ------------------------------------------------------------------------------------------ tests
# One executable per tests/test_*.cpp, so a test file is built and run on its own.
enable_testing()
if(DEFINED ENV{TMPDIR})
  set(MLTEDIT_TEST_TMP $ENV{TMPDIR})
else()
  set(MLTEDIT_TEST_TMP /tmp)
endif()
set(MLTEDIT_TEST_CACHE ${MLTEDIT_TEST_TMP}/mltedit-test-cache)
add_library(catch_main OBJECT ${CMAKE_SOURCE_DIR}/tests/support/catch_main.cpp)
target_link_libraries(catch_main PUBLIC Catch2::Catch2)
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/test_*.cpp)
file(GLOB TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/support/*.cpp)
list(REMOVE_ITEM TEST_SUPPORT ${CMAKE_SOURCE_DIR}/tests/support/catch_main.cpp)
add_library(mltedit_test_support STATIC ${TEST_SUPPORT})
target_link_libraries(mltedit_test_support PUBLIC mltedit_rerender Catch2::Catch2)
# Tests may include every layer, and tests/support.
mltedit_layer_view(tests ${LAYERS_RERENDER} tests/support)
target_include_directories(mltedit_test_support PUBLIC ${CMAKE_BINARY_DIR}/layers/tests)
target_compile_definitions(mltedit_test_support PUBLIC
  MLTEDIT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  MLTEDIT_SHARED_SCENES="${CMAKE_SOURCE_DIR}/../shared/scenes"
  MLTEDIT_BINARY="$<TARGET_FILE:mltedit>")
foreach(src ${TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} $<TARGET_OBJECTS:catch_main>)
  target_link_libraries(${name} PRIVATE mltedit_test_support)
  add_dependencies(${name} mltedit)
  if(name STREQUAL "test_devices")
    # Two processes, so that llvmpipe's compiles of the two programs run side by side.
    add_test(NAME test_devices_path COMMAND ${name} "rusticl: path tracing*")
    add_test(NAME test_devices_chains COMMAND ${name} "~rusticl: path tracing*")
    set(ctest_names test_devices_path test_devices_chains)
  else()
    add_test(NAME ${name} COMMAND ${name})
    set(ctest_names ${name})
  endif()
  # Tests write only to temporary folders: mltedit's kernel and source caches and PoCL's own
  # kernel cache too. RUSTICL_ENABLE shows Mesa's rusticl device to test_devices (the default
  # device stays PoCL's), and Mesa's shader cache goes to the scratch folder with the others.
  set_tests_properties(${ctest_names} PROPERTIES TIMEOUT 900 ENVIRONMENT
                       "MLTEDIT_CACHE_DIR=${MLTEDIT_TEST_CACHE};POCL_CACHE_DIR=${MLTEDIT_TEST_CACHE}/pocl;RUSTICL_ENABLE=llvmpipe;MESA_SHADER_CACHE_DIR=${MLTEDIT_TEST_CACHE}/mesa")
endforeach()
# llvmpipe compiles each kernel at its first launch; with its LLVM optimisation passes that took
# minutes per chain kernel, most of the suite's time on an empty shader cache. test_devices
# checks what the kernels compute there, not how fast, so it asks Mesa to skip those passes
# (GALLIVM_PERF=nopt; Mesa's code generation still runs). README, Devices, gives the figures.
set_property(TEST test_devices_path test_devices_chains APPEND PROPERTY ENVIRONMENT
             "GALLIVM_PERF=nopt")
# test_mpi exits 77 (skipped, with a notice) in a build without MPI or without mpirun.
set_tests_properties(test_mpi PROPERTIES SKIP_RETURN_CODE 77)

# Every kernel file passes clang's OpenCL C 1.2 front end with warnings as errors (STYLE.md §4).
find_program(CLANG_EXECUTABLE NAMES clang clang-14 clang-15 clang-16)
if(CLANG_EXECUTABLE)
  file(GLOB KERNEL_CL CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/kernels/*.cl)
  foreach(cl ${KERNEL_CL})
    get_filename_component(name ${cl} NAME_WE)
    add_test(NAME clang_cl_${name}
             COMMAND ${CLANG_EXECUTABLE} -x cl -cl-std=CL1.2 -Xclang -finclude-default-header
                     -fsyntax-only -Wall -Wextra -Werror -I${CMAKE_BINARY_DIR}/layers/kernels ${cl})
  endforeach()
  # The chains as built for devices without 64-bit atomics (mlt_chain.h, MLT_SPLIT_ATOMICS).
  add_test(NAME clang_cl_pssmlt_split32
           COMMAND ${CLANG_EXECUTABLE} -x cl -cl-std=CL1.2 -Xclang -finclude-default-header
                   -fsyntax-only -Wall -Wextra -Werror -DMLT_SPLIT_ATOMICS=1
                   -I${CMAKE_BINARY_DIR}/layers/kernels ${CMAKE_SOURCE_DIR}/kernels/pssmlt.cl)
else()
  message(WARNING "clang not found: the OpenCL front-end warning tests are skipped")
endif()

# libFuzzer targets for the scene parser and the mesh loader (tests/fuzz), built by clang in a
# project of their own and fuzzed 25 s each: a crash, sanitizer report, hang or runaway
# allocation fails the test. Skipped (exit 77) where no clang with libFuzzer is installed.
add_test(NAME fuzz_meshio COMMAND ${CMAKE_SOURCE_DIR}/tests/fuzz/run.sh ${CMAKE_BINARY_DIR}/fuzz 25)
set_tests_properties(fuzz_meshio PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)

# ------------------------------------------------------------------------------------- benchmarks
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(bench_${name} ${src})
  target_link_libraries(bench_${name} PRIVATE mltedit_rerender)
endforeach()
