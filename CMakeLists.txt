cmake_minimum_required(VERSION 3.25)
project(landkit VERSION 0.1.0 LANGUAGES CXX)

# Build policy: C++20, Release unless told otherwise, warnings on everywhere.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LANDKIT_WERROR "Treat compiler warnings as errors" OFF)
option(LANDKIT_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(LANDKIT_BUILD_TESTS "Build the GoogleTest suites" ON)
option(LANDKIT_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

add_compile_options(-Wall -Wextra -Wpedantic -Wno-deprecated-declarations)
if(LANDKIT_WERROR)
  # GCC 12's -Warray-bounds, -Wrestrict and -Wmaybe-uninitialized fire inside libstdc++ (std::string,
  # std::regex under ASan) and on index arithmetic the
  # optimizer cannot bound (GCC bug 105329 and friends); they stay warnings, not errors.
  add_compile_options(-Werror -Wno-error=array-bounds -Wno-error=restrict
                      -Wno-error=maybe-uninitialized)
endif()
if(LANDKIT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(urdfdom REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

# Layering (see README.md): common <- plant <- solvers; toolkit/* beside; analyses on top.
add_subdirectory(toolkit/common)
add_subdirectory(toolkit/report)
add_subdirectory(toolkit/integrate)
add_subdirectory(toolkit/fit)
add_subdirectory(plant)
add_subdirectory(toolkit/sim)
add_subdirectory(toolkit/logs)
add_subdirectory(solvers)
add_subdirectory(analyses)

if(LANDKIT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(LANDKIT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests/benchmarks)
endif()
