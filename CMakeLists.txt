cmake_minimum_required(VERSION 3.25)
# C is declared because FindHDF5 needs it (notes-debian12.md, trap 2).
project(blunt VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(BLUNT_ARCH "native" CACHE STRING "Target ISA: native, portable (x86-64-v2), or any -march value")
option(BLUNT_ENABLE_SIMD "Vectorise the kernels with xsimd" ON)
option(BLUNT_ENABLE_BENCH "Build the Google Benchmark suites" ON)
option(BLUNT_ENABLE_TESTS "Build the GoogleTest suite" ON)
option(BLUNT_WERROR "Treat warnings as errors" OFF)

include(CheckCXXCompilerFlag)
set(BLUNT_ARCH_FLAGS "")
if(BLUNT_ARCH STREQUAL "native")
  check_cxx_compiler_flag("-march=native" BLUNT_HAS_MARCH_NATIVE)
  if(BLUNT_HAS_MARCH_NATIVE)
    set(BLUNT_ARCH_FLAGS -march=native)
  else()
    message(STATUS "blunt: -march=native unsupported, using the portable x86-64-v2 target")
    set(BLUNT_ARCH_FLAGS -march=x86-64-v2)
  endif()
elseif(BLUNT_ARCH STREQUAL "portable")
  set(BLUNT_ARCH_FLAGS -march=x86-64-v2)
else()
  set(BLUNT_ARCH_FLAGS -march=${BLUNT_ARCH})
endif()
message(STATUS "blunt: arch flags '${BLUNT_ARCH_FLAGS}', SIMD ${BLUNT_ENABLE_SIMD}")

# Common compile settings. -ffp-contract=off: no implicit FMA contraction, so a scalar lane and a
# SIMD lane evaluate the same operations in the same order (notes-debian12.md, trap 8).
add_library(blunt_options INTERFACE)
target_compile_options(blunt_options INTERFACE ${BLUNT_ARCH_FLAGS} -ffp-contract=off
                       -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(BLUNT_WERROR)
  target_compile_options(blunt_options INTERFACE -Werror)
endif()
target_compile_definitions(blunt_options INTERFACE
  BLUNT_ENABLE_SIMD=$<BOOL:${BLUNT_ENABLE_SIMD}>
  BLUNT_ARCH_NAME="${BLUNT_ARCH}")

find_package(TBB REQUIRED)
find_package(xsimd REQUIRED)
# xsimd 8.1's target links a non-existent xtl library (notes-debian12.md, trap 1).
set_property(TARGET xsimd PROPERTY INTERFACE_LINK_LIBRARIES "")
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(ZLIB REQUIRED)  # PNG pictures (io/render.cpp); zlib1g-dev comes with libhdf5-dev
find_package(CLI11 REQUIRED)

# kernels: header-only physics, no dependencies.
add_library(blunt_kernels INTERFACE)
add_library(blunt::kernels ALIAS blunt_kernels)
target_include_directories(blunt_kernels INTERFACE ${PROJECT_SOURCE_DIR})

# engine: stores, passes, executor, time loop.
add_library(blunt_engine STATIC
  engine/model.cpp engine/executor.cpp engine/passes.cpp engine/solver.cpp engine/history.cpp
  engine/contact.cpp engine/rigid.cpp engine/particles.cpp engine/sph_neighbours.cpp
  engine/sph.cpp engine/shells.cpp)
add_library(blunt::engine ALIAS blunt_engine)
# GCC 12 warns inside its own AVX-512 headers (_mm512_undefined_*); silence it where xsimd is used.
set(BLUNT_SIMD_WARNING_FIXES -Wno-uninitialized -Wno-maybe-uninitialized)
set_source_files_properties(engine/passes.cpp engine/contact.cpp PROPERTIES COMPILE_OPTIONS "${BLUNT_SIMD_WARNING_FIXES}")
target_link_libraries(blunt_engine PUBLIC blunt::kernels blunt_options PRIVATE TBB::tbb xsimd)

# scenes: model builders (structured blocks, test specimens).
add_library(blunt_scenes STATIC scenes/builder.cpp scenes/shapes.cpp scenes/specimen.cpp
  scenes/particle_fill.cpp scenes/thorax.cpp)
add_library(blunt::scenes ALIAS blunt_scenes)
target_link_libraries(blunt_scenes PUBLIC blunt::engine)

# io: units, scene files, histories (HDF5 for checkpoints and fields comes with issue 6).
add_library(blunt_io STATIC io/units.cpp io/scene_reader.cpp io/history_csv.cpp io/run.cpp io/homogenize.cpp
  io/materials.cpp io/specimen_io.cpp io/h5.cpp io/field_output.cpp io/checkpoint.cpp
  io/keyword_reader.cpp io/keyword_scene.cpp io/keyword_writer.cpp io/thorax_scene.cpp
  io/render.cpp io/measure.cpp io/corridor.cpp io/bir_case.cpp io/report.cpp)
add_library(blunt::io ALIAS blunt_io)
target_link_libraries(blunt_io PUBLIC blunt::engine blunt::scenes
  PRIVATE tomlplusplus::tomlplusplus hdf5::hdf5 fmt::fmt ZLIB::ZLIB)
set_source_files_properties(io/materials.cpp io/specimen_io.cpp io/thorax_scene.cpp PROPERTIES
  COMPILE_DEFINITIONS BLUNT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# the command-line tool
add_executable(blunt io/app/main.cpp io/app/commands.cpp io/app/progress.cpp)
target_link_libraries(blunt PRIVATE blunt::io CLI11::CLI11 fmt::fmt)
# the git revision in run summaries and reports, taken at every build (not at configure time,
# which left an old revision in the outputs of later commits)
find_package(Git QUIET)
set(BLUNT_GIT_REV_H ${CMAKE_BINARY_DIR}/generated/blunt_git_rev.h)
add_custom_target(blunt_git_rev
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${BLUNT_GIT_REV_H}
          -DGIT_EXECUTABLE=${GIT_EXECUTABLE} -P ${PROJECT_SOURCE_DIR}/cmake/git_rev.cmake
  BYPRODUCTS ${BLUNT_GIT_REV_H} COMMENT "" VERBATIM)
add_dependencies(blunt blunt_git_rev)
target_include_directories(blunt PRIVATE ${CMAKE_BINARY_DIR}/generated)
target_compile_definitions(blunt PRIVATE BLUNT_VERSION="${PROJECT_VERSION}"
  BLUNT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(BLUNT_ENABLE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BLUNT_ENABLE_BENCH)
  add_subdirectory(bench)
endif()
