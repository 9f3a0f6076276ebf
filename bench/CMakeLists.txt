# Benchmarks and measurement tools for the simulation (docs/performance.md).
add_executable(sinew_bench_eval eval_bench.cpp bench_support.cpp)
target_include_directories(sinew_bench_eval PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sinew_bench_eval PRIVATE sinew_sim benchmark::benchmark Eigen3::Eigen)
# BM_DragOneBody times the drag model's function itself (worker/src/sim/Water.hpp).
target_include_directories(sinew_bench_eval PRIVATE ${PROJECT_SOURCE_DIR}/worker/src)
# The hopper and the amphibian are measured as their shipped configs run them.
target_compile_definitions(sinew_bench_eval PRIVATE SINEW_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")

# Random-genome survey: how far random DMM genomes move the robot, how many
# blow up, and how fast it runs (docs/physics.md).
add_executable(sinew_survey survey.cpp bench_support.cpp)
target_include_directories(sinew_survey PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sinew_survey PRIVATE sinew_sim CLI11::CLI11)

# NEAT: one epoch at populations 150 and 1000 with 1,000-link genomes, and
# network activation (docs/performance.md, "NEAT").
add_executable(sinew_bench_neat neat_bench.cpp)
target_link_libraries(sinew_bench_neat PRIVATE sinew_master benchmark::benchmark)

# What one master can feed: the real Dispatcher against many fake workers
# that answer at once, in a child process; and the wire size of each
# message (docs/scaling.md, docs/performance.md "Dispatch throughput").
add_executable(sinew-dispatch-bench dispatch_bench.cpp fake_workers.cpp bench_support.cpp)
target_include_directories(sinew-dispatch-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
pkg_check_modules(HTTPLIB_BENCH REQUIRED IMPORTED_TARGET cpp-httplib)  # --dashboard's clients
target_link_libraries(sinew-dispatch-bench PRIVATE sinew_master sinew_dashboard sinew_cli
    CLI11::CLI11 PkgConfig::HTTPLIB_BENCH)
target_compile_definitions(sinew-dispatch-bench PRIVATE
    SINEW_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
if(SINEW_BUILD_TESTS)
  # The short mode, as a test: every result of every batch must arrive, for
  # its own task, with no peer counted bad on either side (a few seconds).
  add_test(NAME DispatchBenchShort COMMAND sinew-dispatch-bench --short)
  add_test(NAME DispatchBenchWireSizes COMMAND sinew-dispatch-bench --wire-sizes)
  set_tests_properties(DispatchBenchWireSizes PROPERTIES
      PASS_REGULAR_EXPRESSION "hexapod_sc.yaml \\(NEAT genomes of 1000 links[^\n]*\n +task [0-9]+ B")
  set_tests_properties(DispatchBenchShort DispatchBenchWireSizes PROPERTIES
      LABELS "bench;quick" TIMEOUT 120)
endif()

# Per-task overhead of a worker: one-step tasks through a real worker loop
# against a scripted master over loopback, and the evaluation alone
# (docs/performance.md, "Per-task overhead").
add_executable(sinew_bench_worker worker_bench.cpp bench_support.cpp)
target_include_directories(sinew_bench_worker PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sinew_bench_worker PRIVATE sinew_worker_loop benchmark::benchmark)

# The master's recording: individuals.csv rows per second (docs/performance.md,
# "Recording every individual").
add_executable(sinew_bench_recorder recorder_bench.cpp)
target_link_libraries(sinew_bench_recorder PRIVATE sinew_master benchmark::benchmark)
