cmake_minimum_required(VERSION 3.25)
project(sinew VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SINEW_BUILD_TESTS "Build the test suite" ON)
option(SINEW_BUILD_BENCH "Build the benchmarks" ON)
option(SINEW_BUILD_INTEGRATION_TESTS "Build the multi-process and whole-run tests" ON)
option(SINEW_WERROR "Treat warnings as errors" OFF)

# No -ffast-math and no -march=native: both change floating-point results and
# so break the byte-for-byte determinism the project promises.
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wconversion
                    -Wno-sign-conversion)
if(SINEW_WERROR)
  add_compile_options(-Werror)
endif()

find_package(Threads REQUIRED)
find_package(Protobuf REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZMQ REQUIRED IMPORTED_TARGET libzmq)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)

add_subdirectory(proto)
add_subdirectory(common)
add_subdirectory(tasks)
add_subdirectory(master)
add_subdirectory(worker)

if(SINEW_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(SINEW_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
