# Populations, evolutionary operators, the dispatcher and run management.
# The master never links ODE.
file(GLOB SINEW_MASTER_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/ga/*.cpp)
list(REMOVE_ITEM SINEW_MASTER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/main_master.cpp)
add_library(sinew_master STATIC ${SINEW_MASTER_SOURCES})
target_include_directories(sinew_master PUBLIC include PRIVATE src)
target_link_libraries(sinew_master PUBLIC sinew_common sinew_curve PkgConfig::ZMQ Threads::Threads)

add_executable(sinew src/main_master.cpp)
target_link_libraries(sinew PRIVATE sinew_master CLI11::CLI11)
