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
option(SINEW_PYTHON "Build the Python package (python/, docs/python.md) when pybind11 is found" ON)

# No -ffast-math and no -march=native: both change floating-point results and
# so break the byte-for-byte determinism the project promises.
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wconversion
                    -Wno-sign-conversion)
if(SINEW_WERROR)
  add_compile_options(-Werror)
endif()

include(GNUInstallDirs)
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
install(TARGETS sinew sinew-worker sinew-eval sinew-neat-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The Python package: on when pybind11 (Debian's pybind11-dev) is found. The
# interpreter is the first python3 that imports pandas (on PATH, then
# /usr/bin/python3, Debian's, with python3-pandas), unless Python_EXECUTABLE
# is given.
if(SINEW_PYTHON)
  if(NOT Python_EXECUTABLE)
    find_program(SINEW_PATH_PYTHON3 python3)
    foreach(candidate IN ITEMS ${SINEW_PATH_PYTHON3} /usr/bin/python3)
      execute_process(COMMAND ${candidate} -c "import pandas" RESULT_VARIABLE has_pandas
                      OUTPUT_QUIET ERROR_QUIET)
      if(has_pandas EQUAL 0)
        set(Python_EXECUTABLE ${candidate} CACHE FILEPATH "The Python of the sinew package")
        break()
      endif()
    endforeach()
  endif()
  find_package(Python 3 COMPONENTS Interpreter Development.Module)
  set(PYBIND11_FINDPYTHON ON)
  if(Python_FOUND)
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(pybind11_FOUND)
    # lib/python3.X/dist-packages on Debian (its site-packages elsewhere),
    # under CMAKE_INSTALL_PREFIX: /usr/local's is on Debian's sys.path.
    execute_process(COMMAND ${Python_EXECUTABLE} -c
                            "import sys; print('dist' if any(p.endswith('dist-packages') for p in sys.path) else 'site')"
                    OUTPUT_VARIABLE site_kind OUTPUT_STRIP_TRAILING_WHITESPACE)
    set(SINEW_PYTHON_INSTALL_DIR
        "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/${site_kind}-packages"
        CACHE STRING "Where `cmake --install` puts the sinew package, under the prefix")
    add_subdirectory(python)
    message(STATUS "The Python package: ${Python_EXECUTABLE} (${Python_VERSION}), pybind11 ${pybind11_VERSION}")
  else()
    message(STATUS "The Python package is off: no pybind11 (pybind11-dev) or no Python headers (python3-dev)")
  endif()
endif()

if(SINEW_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(SINEW_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
