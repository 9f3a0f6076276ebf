# Benchmarks and measurement tools for the simulation (docs/performance.md).
add_executable(sinew_bench_eval eval_bench.cpp bench_support.cpp)
target_include_directories(sinew_bench_eval PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sinew_bench_eval PRIVATE sinew_sim benchmark::benchmark)

# Random-genome survey: how far random DMM genomes move the robot, how many
# blow up, and how fast it runs (docs/physics.md).
add_executable(sinew_survey survey.cpp bench_support.cpp)
target_include_directories(sinew_survey PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sinew_survey PRIVATE sinew_sim CLI11::CLI11)
