cmake_minimum_required(VERSION 3.25)
project(d2tsc VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
add_compile_options(-Wall -Wextra -Wpedantic)
# GCC 12's -Wrestrict misfires on std::string concatenation (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()

# A link-time-optimised build (CMAKE_INTERPROCEDURAL_OPTIMIZATION) passes
# every test, but is no faster (BENCHMARKS.md). With GCC 12 it once fitted
# no copula proposal: Eigen's comma initialiser in SampleCovariance came out
# with every entry after the first 0 (sample_covariance.h).

option(D2TSC_BUILD_TESTS "Build the unit and end-to-end tests" ON)
# AddressSanitizer and UndefinedBehaviorSanitizer on everything (a separate
# build directory: ./setup.sh makes build-asan/ and the test command runs its
# sanitize-labelled tests).
option(D2TSC_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(D2TSC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer builds of the fuzz targets (clang only; experiments/fuzz.sh).
option(D2TSC_FUZZ "Build the fuzz targets for libFuzzer (clang)" OFF)
if(D2TSC_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
option(D2TSC_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
# The instruction set the build targets. The default, x86-64-v3 (AVX2 and
# FMA: Intel Haswell, AMD Zen and later), runs on every such node of a
# cluster; the GP kernels inside the sampler (estimation/model/gp_kernels.h)
# carry their AVX-512 path as well and pick it at run time, with the same
# bits as the AVX2 one, so one binary gives the same estimates on every
# machine it runs on. "native" tunes everything to the build machine (its
# binary may not run elsewhere); "x86-64" is the oldest baseline.
set(D2TSC_ARCH "x86-64-v3" CACHE STRING
    "-march= of the build: x86-64-v3 (portable, AVX2), native, x86-64, ...")
if(D2TSC_ARCH)
  # GCC 12 reports false -Wmaybe-uninitialized inside its own AVX-512
  # intrinsics when inlining Eigen's packet code.
  add_compile_options(-march=${D2TSC_ARCH} -Wno-maybe-uninitialized)
endif()
# The model's loops over samples select between computed values; GCC
# if-converts them for AVX2 (vectorises them) only when it may assume that
# floating-point operations do not trap. No result changes: nothing here
# reads the floating-point environment.
add_compile_options(-fno-trapping-math)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# Google Highway 1.0 (libhwy-dev): the SIMD kernels, dispatched at run time.
find_package(hwy 1.0 REQUIRED CONFIG)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
find_package(Ceres 2.1 REQUIRED)
# SUMO 1.15 from Debian: libsumocpp from `sumo`, its CMake package from
# `sumo-tools` (SUMO_HOME=/usr/share/sumo).
find_package(SUMO REQUIRED CONFIG PATHS /usr/share/sumo/cmake)
# NLopt 2.7 from Debian ships two CMake packages under the same name; the C++
# one (libnlopt-cxx-dev) defines NLopt::nlopt_cxx.
# LibTorch 1.13 (CPU) from libtorch-dev, for the offline RL learners.
find_package(Torch REQUIRED CONFIG)
# Debian's Ceres links ATLAS's libf77blas directly. In a binary that also
# uses torch it loads before the libblas.so.3 torch needs, and its sgemm_
# then serves torch: 2.5x slower training steps than OpenBLAS. Such
# binaries link OpenBLAS (libopenblas0-pthread) first.
find_file(D2TSC_OPENBLAS libopenblas.so.0
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE} NO_DEFAULT_PATH)
function(d2tsc_link_openblas_first target)
  if(D2TSC_OPENBLAS)
    target_link_libraries(${target} PRIVATE
      "-Wl,--push-state,--no-as-needed" ${D2TSC_OPENBLAS} "-Wl,--pop-state")
  else()
    message(WARNING "libopenblas.so.0 not found: ${target} trains on the default BLAS")
  endif()
endfunction()
find_package(NLopt 2.7 REQUIRED CONFIG NAMES NLopt
             PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx
             NO_DEFAULT_PATH)

add_compile_definitions(D2TSC_VERSION="${PROJECT_VERSION}")

if(D2TSC_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  include(GoogleTest)
endif()
if(D2TSC_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Adds a GoogleTest executable and registers its tests with CTest.
function(d2tsc_add_test name)
  if(D2TSC_BUILD_TESTS)
    add_executable(${name} ${ARGN})
    target_link_libraries(${name} PRIVATE ${D2TSC_TEST_LIBS} GTest::gtest_main)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                         PROPERTIES ENVIRONMENT "D2TSC_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endif()
endfunction()

add_subdirectory(estimation)
add_subdirectory(fd_calibration)
add_subdirectory(sumo)
add_subdirectory(rl)
add_subdirectory(apps)
add_subdirectory(tests)
if(D2TSC_BUILD_TESTS OR D2TSC_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
