# The master, in three layers (docs/architecture.md), each its own library
# so the build keeps them apart:
#   sinew_evolution  populations and their operators (GA, NEAT, hybrids):
#                    pure functions of their state and an Rng
#   sinew_run        the run loop and everything a run or study writes and
#                    reads, over any TaskPool; statistics and reports
#   sinew_transport  the ZeroMQ dispatcher (a TaskPool) and local workers
# Neither of the first two links ZeroMQ; sinew-no-sockets (below) proves it.
# The master never links ODE.
set(src ${CMAKE_CURRENT_SOURCE_DIR}/src)
file(GLOB SINEW_EVOLUTION_SOURCES CONFIGURE_DEPENDS ${src}/ga/*.cpp ${src}/neat/*.cpp)
add_library(sinew_evolution STATIC ${src}/Evolver.cpp ${SINEW_EVOLUTION_SOURCES})
target_include_directories(sinew_evolution PUBLIC include PRIVATE src)
target_link_libraries(sinew_evolution PUBLIC sinew_common)

add_library(sinew_run STATIC
    ${src}/Calibration.cpp
    ${src}/Csv.cpp
    ${src}/FinAnalysis.cpp
    ${src}/InProcessPool.cpp
    ${src}/Provenance.cpp
    ${src}/Report.cpp
    ${src}/Run.cpp
    ${src}/RunLoop.cpp
    ${src}/RunRecorder.cpp
    ${src}/Stats.cpp
    ${src}/Study.cpp
    ${src}/StudyRunner.cpp
    ${src}/TailAnalysis.cpp
    ${src}/TaskPool.cpp)
target_include_directories(sinew_run PUBLIC include PRIVATE src)
target_link_libraries(sinew_run PUBLIC sinew_evolution)
# Statistics (Stats.cpp): Student's t and Fisher's F from Boost.Math, least
# squares from Eigen; both header-only.
find_package(Boost 1.74 REQUIRED)
target_link_libraries(sinew_run PRIVATE Boost::headers Eigen3::Eigen)

add_library(sinew_transport STATIC ${src}/Dispatcher.cpp ${src}/Ledger.cpp
    ${src}/LedgerCalibration.cpp ${src}/LocalWorkers.cpp)
target_include_directories(sinew_transport PUBLIC include PRIVATE src)
target_link_libraries(sinew_transport PUBLIC sinew_run sinew_curve PkgConfig::ZMQ Threads::Threads)

# All of the master, for its programs and tests.
add_library(sinew_master INTERFACE)
target_link_libraries(sinew_master INTERFACE sinew_transport)

# The algorithms and the run loop never see a socket, and the build says so:
# this program links every object of sinew_evolution and sinew_run (whole
# archives, not only what main uses) without ZeroMQ or the transport, so
# one call from them into libzmq or the Dispatcher fails the build.
add_executable(sinew-no-sockets cmake/NoSockets.cpp)
target_link_libraries(sinew-no-sockets PRIVATE
    -Wl,--whole-archive $<TARGET_FILE:sinew_run> $<TARGET_FILE:sinew_evolution>
    -Wl,--no-whole-archive sinew_common)
add_dependencies(sinew-no-sockets sinew_run sinew_evolution)

# The live dashboard (docs/dashboard.md): an HTTP server (Debian's
# cpp-httplib) on a thread of its own, in front of the run; the layers
# above never link it.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_library(sinew_dashboard STATIC ${src}/Dashboard.cpp)
target_include_directories(sinew_dashboard PUBLIC include PRIVATE src)
target_link_libraries(sinew_dashboard PUBLIC sinew_transport
    PRIVATE PkgConfig::HTTPLIB nlohmann_json::nlohmann_json Threads::Threads)

add_executable(sinew src/main_master.cpp)
target_link_libraries(sinew PRIVATE sinew_master sinew_dashboard sinew_cli)

# NEAT's benchmark studies, in process (docs/neat.md). The tasks are plain
# C++ without ODE, so linking them here keeps the master free of physics.
add_executable(sinew-neat-bench src/main_neat_bench.cpp)
target_link_libraries(sinew-neat-bench PRIVATE sinew_run sinew_tasks sinew_cli)
target_compile_definitions(sinew-neat-bench PRIVATE
    SINEW_BENCHMARK_CONFIGS="${PROJECT_SOURCE_DIR}/configs/benchmarks")

# `sinew report` (docs/report.md): the page template, its Vega-Lite specs
# (web/report/) and the browser libraries npm installs into web/node_modules
# (scripts/setup.sh runs `npm ci`) are built into the program, so a report
# is one file that opens offline, from a build folder or an installed copy.
option(SINEW_REPORT "Build the report's page and browser libraries into sinew (needs web/node_modules)" ON)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(sinew_run PRIVATE nlohmann_json::nlohmann_json)
set(SINEW_WEB_DIR ${PROJECT_SOURCE_DIR}/web)
set(report_assets "")
set(report_files "")
if(SINEW_REPORT)
  foreach(lib vega vega-lite vega-embed)
    set(file ${SINEW_WEB_DIR}/node_modules/${lib}/build/${lib}.min.js)
    if(NOT EXISTS ${file})
      message(FATAL_ERROR "${file} is missing: run scripts/setup.sh (it runs `npm ci` in web/), "
                          "or configure with -DSINEW_REPORT=OFF to build sinew without reports")
    endif()
    list(APPEND report_assets "${lib}=${file}")
  endforeach()
  list(APPEND report_assets "template=${SINEW_WEB_DIR}/report/template.html")
  list(APPEND report_assets "dashboard/live=${SINEW_WEB_DIR}/dashboard/live.js")
  file(GLOB report_specs CONFIGURE_DEPENDS ${SINEW_WEB_DIR}/report/specs/*.vl.json)
  foreach(spec IN LISTS report_specs)
    get_filename_component(spec_name ${spec} NAME)
    string(REPLACE ".vl.json" "" spec_name ${spec_name})
    list(APPEND report_assets "spec/${spec_name}=${spec}")
  endforeach()
  foreach(entry IN LISTS report_assets)
    string(REGEX REPLACE "^[^=]*=" "" file "${entry}")
    list(APPEND report_files ${file})
  endforeach()
endif()
set(report_source ${CMAKE_CURRENT_BINARY_DIR}/generated/ReportAssetsData.cpp)
list(JOIN report_assets "|" report_assets_arg)
add_custom_command(
  OUTPUT ${report_source}
  COMMAND ${CMAKE_COMMAND} -DOUT=${report_source} -DASSETS=${report_assets_arg}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedAssets.cmake
  DEPENDS ${report_files} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedAssets.cmake
  COMMENT "Embedding the report's page and libraries"
  VERBATIM)
file(GLOB report_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/report/*.cpp)
target_sources(sinew_run PRIVATE ${report_sources} ${report_source})
