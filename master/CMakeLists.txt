# The master, in folders that show its layers (docs/architecture.md), each
# folder one library with one job; the arrows between them run downward only
# (tests/layering/check_layers.py checks every #include):
#
#   app        the command line: one file per command
#   dashboard  the live HTTP view of a running master
#   dispatch   the ZeroMQ transport: sessions, the fault ledger, local workers
#   study      studies: plans, many runs on one pool, summaries and tests
#   analysis   the dissertation's analyses of finished runs (fins, tails)
#   report     HTML reports of runs and studies
#   run        one run: its loop in named stages and its directory
#   evolution  populations and their operators (GA, NEAT): pure functions of state and an Rng
#   pool       where a generation's tasks are evaluated: the interface, and in process
#   stats      statistics of samples
#
# Nothing below dispatch links ZeroMQ; sinew-no-sockets (below) proves it.
# The master never links ODE.
set(master_include ${CMAKE_CURRENT_SOURCE_DIR}/include)
set(master_src ${CMAKE_CURRENT_SOURCE_DIR}/src)

# sinew_master_library(NAME FOLDER [PUBLIC libs...] [PRIVATE libs...]): the
# library of one folder, every .cpp of master/src/FOLDER (and below).
function(sinew_master_library name folder)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "" "PUBLIC;PRIVATE")
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${master_src}/${folder}/*.cpp)
  add_library(${name} STATIC ${sources})
  target_include_directories(${name} PUBLIC ${master_include} PRIVATE ${master_src})
  target_link_libraries(${name} PUBLIC ${arg_PUBLIC} PRIVATE ${arg_PRIVATE})
endfunction()

find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

sinew_master_library(sinew_stats stats PUBLIC sinew_common PRIVATE Boost::headers Eigen3::Eigen)
sinew_master_library(sinew_evolution evolution PUBLIC sinew_common)
sinew_master_library(sinew_pool pool PUBLIC sinew_common)
sinew_master_library(sinew_run run PUBLIC sinew_evolution sinew_pool sinew_stats)
sinew_master_library(sinew_study study PUBLIC sinew_run)
sinew_master_library(sinew_analysis analysis PUBLIC sinew_run)
sinew_master_library(sinew_report report PUBLIC sinew_study PRIVATE nlohmann_json::nlohmann_json)
sinew_master_library(sinew_dispatch dispatch PUBLIC sinew_pool sinew_curve PkgConfig::ZMQ
                     Threads::Threads)
# The dashboard: an HTTP server (Debian's cpp-httplib) on a thread of its own.
sinew_master_library(sinew_dashboard dashboard PUBLIC sinew_report
                     PRIVATE PkgConfig::HTTPLIB nlohmann_json::nlohmann_json Threads::Threads)

# All of the master but its command line, for its programs, tests and benchmarks.
add_library(sinew_master INTERFACE)
target_link_libraries(sinew_master INTERFACE sinew_study sinew_analysis sinew_report sinew_dispatch
                                             sinew_dashboard)

# The algorithms and the run loop never see a socket, and the build says so:
# this program links every object of the folders below dispatch (whole
# archives, not only what main uses) without ZeroMQ or the transport, so one
# call from them into libzmq or the Dispatcher fails the build.
add_executable(sinew-no-sockets cmake/NoSockets.cpp)
target_link_libraries(sinew-no-sockets PRIVATE
    -Wl,--whole-archive $<TARGET_FILE:sinew_report> $<TARGET_FILE:sinew_analysis>
    $<TARGET_FILE:sinew_study> $<TARGET_FILE:sinew_run> $<TARGET_FILE:sinew_evolution>
    $<TARGET_FILE:sinew_pool> $<TARGET_FILE:sinew_stats> -Wl,--no-whole-archive
    sinew_common Boost::headers nlohmann_json::nlohmann_json)
add_dependencies(sinew-no-sockets sinew_report sinew_analysis sinew_study sinew_run
                 sinew_evolution sinew_pool sinew_stats)

# The command line (app/): sinew, and NEAT's benchmark studies in process
# (docs/neat.md; the tasks are plain C++ without ODE, so linking them here
# keeps the master free of physics).
file(GLOB sinew_app_sources CONFIGURE_DEPENDS ${master_src}/app/*.cpp)
list(REMOVE_ITEM sinew_app_sources ${master_src}/app/neat_bench.cpp)
add_executable(sinew ${sinew_app_sources})
target_include_directories(sinew PRIVATE ${master_src})
target_link_libraries(sinew PRIVATE sinew_master sinew_cli)
add_executable(sinew-neat-bench ${master_src}/app/neat_bench.cpp)
target_include_directories(sinew-neat-bench PRIVATE ${master_src})
target_link_libraries(sinew-neat-bench PRIVATE sinew_study sinew_tasks sinew_cli)
target_compile_definitions(sinew-neat-bench PRIVATE
    SINEW_BENCHMARK_CONFIGS="${PROJECT_SOURCE_DIR}/configs/benchmarks")

# `sinew report` (docs/report.md): the page template, its Vega-Lite specs
# (web/report/) and the browser libraries npm installs into web/node_modules
# (scripts/setup.sh runs `npm ci`) are built into the program, so a report
# is one file that opens offline, from a build folder or an installed copy.
option(SINEW_REPORT "Build the report's page and browser libraries into sinew (needs web/node_modules)" ON)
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
target_sources(sinew_report PRIVATE ${report_source})
