# Populations, evolutionary operators, the dispatcher and run management.
# The master never links ODE.
file(GLOB SINEW_MASTER_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/ga/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/neat/*.cpp)
list(REMOVE_ITEM SINEW_MASTER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/main_master.cpp)
list(REMOVE_ITEM SINEW_MASTER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/main_neat_bench.cpp)
add_library(sinew_master STATIC ${SINEW_MASTER_SOURCES})
target_include_directories(sinew_master PUBLIC include PRIVATE src)
target_link_libraries(sinew_master PUBLIC sinew_common sinew_curve PkgConfig::ZMQ Threads::Threads)

add_executable(sinew src/main_master.cpp)
target_link_libraries(sinew PRIVATE sinew_master sinew_cli)

# NEAT's benchmark studies, in process (docs/neat.md). The tasks are plain
# C++ without ODE, so linking them here keeps the master free of physics.
add_executable(sinew-neat-bench src/main_neat_bench.cpp)
target_link_libraries(sinew-neat-bench PRIVATE sinew_master sinew_tasks sinew_cli)
target_compile_definitions(sinew-neat-bench PRIVATE
    SINEW_BENCHMARK_CONFIGS="${PROJECT_SOURCE_DIR}/configs/benchmarks")
