# The simulation library: ODE world, robots, controllers, fitness. Everything
# under src/sim is the evaluation; the worker loop adds ZeroMQ on top.
file(GLOB SINEW_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/sim/*.cpp)
add_library(sinew_sim STATIC ${SINEW_SIM_SOURCES})
target_include_directories(sinew_sim PUBLIC include PRIVATE src)
target_link_libraries(sinew_sim PUBLIC sinew_common sinew_tasks PRIVATE PkgConfig::ODE Eigen3::Eigen)

add_library(sinew_worker_loop STATIC src/WorkerLoop.cpp)
target_include_directories(sinew_worker_loop PUBLIC include PRIVATE src)
target_link_libraries(sinew_worker_loop PUBLIC sinew_sim sinew_curve PkgConfig::ZMQ Threads::Threads)

add_executable(sinew-worker src/main_worker.cpp)
target_link_libraries(sinew-worker PRIVATE sinew_worker_loop sinew_cli)

add_executable(sinew-eval src/main_eval.cpp)
target_link_libraries(sinew-eval PRIVATE sinew_sim sinew_cli)
