# One module per robot kind (src/robots/, its row in src/robots/Registry.cpp):
# a new robot is a new file there, picked up without editing this list.
file(GLOB SINEW_ROBOT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/robots/*.cpp)
add_library(sinew_common STATIC
    src/Config.cpp
    src/ConfigOverrides.cpp
    src/ConfigReference.cpp
    src/ConfigRules.cpp
    src/ConfigYaml.cpp
    src/Dmm.cpp
    src/Fingerprint.cpp
    src/Log.cpp
    src/Pages.cpp
    src/neat/Decode.cpp
    src/neat/Genome.cpp
    src/neat/Network.cpp
    src/neat/NetworkAvx2.cpp
    src/Protocol.cpp
    src/Random.cpp
    src/Scenario.cpp
    src/Results.cpp
    ${SINEW_ROBOT_SOURCES})
target_include_directories(sinew_common PUBLIC include PRIVATE src)
# The build's flags, for its fingerprint (common/Fingerprint.hpp).
string(TOUPPER "${CMAKE_BUILD_TYPE}" SINEW_BUILD_TYPE_UPPER)
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${SINEW_BUILD_TYPE_UPPER}}" SINEW_CXX_FLAGS)
set_property(SOURCE src/Fingerprint.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             "SINEW_CXX_FLAGS=\"${SINEW_CXX_FLAGS}\"" "SINEW_VERSION=\"${PROJECT_VERSION}\"")
target_link_libraries(sinew_common
    PUBLIC sinew_proto spdlog::spdlog fmt::fmt
    PRIVATE yaml-cpp)

# CURVE key handling needs libzmq; kept apart so sinew_common does not link it.
add_library(sinew_curve STATIC src/Curve.cpp)
target_include_directories(sinew_curve PUBLIC include)
target_link_libraries(sinew_curve PUBLIC sinew_common PRIVATE PkgConfig::ZMQ)

# The command-line rules every program shares (number ranges, exit codes,
# --version); kept apart so sinew_common does not need CLI11.
add_library(sinew_cli STATIC src/Cli.cpp)
target_include_directories(sinew_cli PUBLIC include)
target_link_libraries(sinew_cli PUBLIC sinew_common CLI11::CLI11)

# URDF robots (sinew/common/Urdf.hpp, docs/urdf.md) need liburdfdom; kept
# apart so sinew_common does not link it. Built when liburdfdom-dev is found.
find_package(urdfdom CONFIG QUIET)
if(urdfdom_FOUND)
  add_library(sinew_urdf STATIC src/urdf/Urdf.cpp)
  target_include_directories(sinew_urdf PUBLIC include)
  target_include_directories(sinew_urdf SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
  target_link_libraries(sinew_urdf PUBLIC sinew_common PRIVATE ${urdfdom_LIBRARIES})
endif()
