# NEAT's benchmark tasks (XOR, pole balancing) in plain C++, without ODE or
# sockets: the worker scores them, and sinew-neat-bench runs them in the
# master's process, so they live apart from both.
file(GLOB SINEW_TASKS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(sinew_tasks STATIC ${SINEW_TASKS_SOURCES})
target_include_directories(sinew_tasks PUBLIC include)
target_link_libraries(sinew_tasks PUBLIC sinew_common)
