# Generated protobuf code for the wire and config schemas. Generated headers
# are system includes so their warnings do not count against ours.
set(SINEW_PROTOS
    ${CMAKE_CURRENT_SOURCE_DIR}/sinew/v1/options.proto
    ${CMAKE_CURRENT_SOURCE_DIR}/sinew/v1/robot.proto
    ${CMAKE_CURRENT_SOURCE_DIR}/sinew/v1/config.proto
    ${CMAKE_CURRENT_SOURCE_DIR}/sinew/v1/wire.proto
    ${CMAKE_CURRENT_SOURCE_DIR}/sinew/v1/checkpoint.proto
    ${CMAKE_CURRENT_SOURCE_DIR}/sinew/v1/neat.proto
    ${CMAKE_CURRENT_SOURCE_DIR}/sinew/v1/replay.proto)

set(GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${GEN_DIR})
set(GEN_SRCS)
set(GEN_HDRS)
foreach(p ${SINEW_PROTOS})
  get_filename_component(stem ${p} NAME_WE)
  list(APPEND GEN_SRCS ${GEN_DIR}/sinew/v1/${stem}.pb.cc)
  list(APPEND GEN_HDRS ${GEN_DIR}/sinew/v1/${stem}.pb.h)
endforeach()

add_custom_command(
  OUTPUT ${GEN_SRCS} ${GEN_HDRS}
  COMMAND protobuf::protoc --cpp_out=${GEN_DIR} -I ${CMAKE_CURRENT_SOURCE_DIR} ${SINEW_PROTOS}
  DEPENDS ${SINEW_PROTOS}
  COMMENT "Generating C++ from sinew/v1/*.proto")

add_library(sinew_proto STATIC ${GEN_SRCS})
target_include_directories(sinew_proto SYSTEM PUBLIC ${GEN_DIR})
target_link_libraries(sinew_proto PUBLIC protobuf::libprotobuf)
target_compile_options(sinew_proto PRIVATE -w)
