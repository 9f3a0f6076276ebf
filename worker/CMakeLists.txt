# The simulation library: ODE world, robots, controllers, fitness. Everything
# under src/sim is the evaluation; the worker loop adds ZeroMQ on top.
file(GLOB SINEW_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/sim/*.cpp)
add_library(sinew_sim STATIC ${SINEW_SIM_SOURCES})
target_include_directories(sinew_sim PUBLIC include PRIVATE src)
target_link_libraries(sinew_sim PUBLIC sinew_common sinew_tasks PRIVATE PkgConfig::ODE Eigen3::Eigen)

add_library(sinew_worker_loop STATIC src/WorkerLoop.cpp src/Evaluator.cpp src/ScenarioCache.cpp
    src/Watchdog.cpp src/Handshake.cpp)
target_include_directories(sinew_worker_loop PUBLIC include PRIVATE src)
target_link_libraries(sinew_worker_loop PUBLIC sinew_sim sinew_curve PkgConfig::ZMQ Threads::Threads)

add_executable(sinew-worker src/main_worker.cpp)
target_link_libraries(sinew-worker PRIVATE sinew_worker_loop sinew_cli)

add_executable(sinew-eval src/main_eval.cpp src/ReplayPage.cpp)
target_include_directories(sinew-eval PRIVATE src)
target_link_libraries(sinew-eval PRIVATE sinew_sim sinew_cli)

# `sinew-eval --replay` (docs/report.md): the page (web/replay/) and three.js
# with its OrbitControls (npm, web/node_modules) are built into sinew-eval
# like the report's assets into sinew, so a replay is one offline file.
# Only with SINEW_REPORT (master/CMakeLists.txt), which checks npm ran.
set(replay_assets "")
if(SINEW_REPORT)
  set(web ${PROJECT_SOURCE_DIR}/web)
  set(three ${web}/node_modules/three)
  set(replay_assets
      "three-core=${three}/build/three.core.js"
      "three=${three}/build/three.module.js"
      "orbit-controls=${three}/examples/jsm/controls/OrbitControls.js"
      "template=${web}/replay/template.html"
      "app=${web}/replay/replay.js")
  foreach(entry IN LISTS replay_assets)
    string(REGEX REPLACE "^[^=]*=" "" file "${entry}")
    if(NOT EXISTS ${file})
      message(FATAL_ERROR "${file} is missing: run scripts/setup.sh (it runs `npm ci` in web/), "
                          "or configure with -DSINEW_REPORT=OFF")
    endif()
    list(APPEND replay_files ${file})
  endforeach()
endif()
set(replay_source ${CMAKE_CURRENT_BINARY_DIR}/generated/ReplayAssetsData.cpp)
list(JOIN replay_assets "|" replay_assets_arg)
add_custom_command(
  OUTPUT ${replay_source}
  COMMAND ${CMAKE_COMMAND} -DOUT=${replay_source} -DASSETS=${replay_assets_arg}
          -DNAMESPACE=sinew::worker::replay -DHEADER=ReplayAssets.hpp
          -P ${PROJECT_SOURCE_DIR}/master/cmake/EmbedAssets.cmake
  DEPENDS ${replay_files} ${PROJECT_SOURCE_DIR}/master/cmake/EmbedAssets.cmake
  COMMENT "Embedding the replay page and three.js"
  VERBATIM)
target_sources(sinew-eval PRIVATE ${replay_source})
