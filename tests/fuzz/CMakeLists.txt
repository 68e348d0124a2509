# tests/fuzz: libFuzzer targets for the pbrt parser and the mesh loader (issue 13), a project of
# its own because they are built by clang with -fsanitize=fuzzer,address,undefined while the
# product is built by the system compiler. tests/fuzz/run.sh configures, builds and runs it; the
# test suite runs it for a short bounded time (CTest entry fuzz_meshio).
cmake_minimum_required(VERSION 3.18)
project(mltedit_fuzz CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

get_filename_component(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
find_package(OpenMesh REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(fmt REQUIRED)
find_path(STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)
find_library(STB_LIBRARY stb REQUIRED)

set(SANITIZE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
file(GLOB MESHIO_SOURCES ${ROOT}/meshio/*.cpp)
add_library(meshio_fuzz STATIC ${MESHIO_SOURCES})
# meshio needs only itself and kernels/ (the shared headers): the repository root serves both.
target_include_directories(meshio_fuzz PUBLIC ${ROOT} ${STB_INCLUDE_DIR})
target_compile_definitions(meshio_fuzz PUBLIC _USE_MATH_DEFINES)
target_compile_options(meshio_fuzz PUBLIC -O1 -g -fsanitize=fuzzer-no-link,address,undefined)
target_link_libraries(meshio_fuzz PUBLIC OpenMeshCore OpenEXR::OpenEXR fmt::fmt ${STB_LIBRARY})

foreach(target fuzz_scene fuzz_ply)
  add_executable(${target} ${CMAKE_CURRENT_SOURCE_DIR}/${target}.cpp)
  target_compile_options(${target} PRIVATE -O1 -g ${SANITIZE})
  target_link_options(${target} PRIVATE ${SANITIZE})
  target_link_libraries(${target} PRIVATE meshio_fuzz)
endforeach()
