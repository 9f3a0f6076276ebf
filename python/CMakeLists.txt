# The Python package `sinew` (docs/python.md): python/sinew/*.py and the C++
# core _sinew (pybind11), assembled in the build tree's python/sinew/ so that
# PYTHONPATH=build/release/python imports it, and installed by `cmake --install`
# into the interpreter's dist-packages (SINEW_PYTHON_INSTALL_DIR).

set(sinew_python_files __init__.py _files.py _runs.py _evaluate.py _launch.py)
set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/sinew)

pybind11_add_module(_sinew MODULE src/Module.cpp)
# A shared module links only position-independent code: the static libraries
# it links are built so (the programs linking them are unchanged in their
# results: -fPIC changes addressing, not arithmetic; the golden tests hold).
set_target_properties(sinew_sim sinew_tasks sinew_common sinew_proto
                      PROPERTIES POSITION_INDEPENDENT_CODE ON)
# sinew.robot_from_urdf, when liburdfdom-dev is found (common/CMakeLists.txt).
if(TARGET sinew_urdf)
  set_target_properties(sinew_urdf PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(_sinew PRIVATE sinew_urdf)
  target_compile_definitions(_sinew PRIVATE SINEW_HAS_URDF=1)
endif()
target_link_libraries(_sinew PRIVATE sinew_sim)
set_target_properties(_sinew PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})

# The pure-Python files, copied beside the module whenever they change.
foreach(f IN LISTS sinew_python_files)
  add_custom_command(OUTPUT ${package_dir}/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/sinew/${f}
                             ${package_dir}/${f}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sinew/${f}
                     VERBATIM)
  list(APPEND copied ${package_dir}/${f})
endforeach()
# Where the package finds the programs it starts (sinew.run, sinew.experiment):
# the build tree's here, the installed ones in the installed package.
file(GENERATE OUTPUT ${package_dir}/_programs.py CONTENT
"# Written by CMake (python/CMakeLists.txt): the programs of this build.
SINEW = '$<TARGET_FILE:sinew>'
SINEW_WORKER = '$<TARGET_FILE:sinew-worker>'
SINEW_EVAL = '$<TARGET_FILE:sinew-eval>'
")
add_custom_target(sinew_python ALL DEPENDS ${copied})
add_dependencies(_sinew sinew_python)

install(TARGETS _sinew LIBRARY DESTINATION ${SINEW_PYTHON_INSTALL_DIR}/sinew)
list(TRANSFORM sinew_python_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/sinew/)
install(FILES ${sinew_python_files} DESTINATION ${SINEW_PYTHON_INSTALL_DIR}/sinew)
# The installed programs, under the prefix given at install time
# (`cmake --install BUILD --prefix DIR` too).
install(CODE "
  set(bin \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}\")
  file(WRITE \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${SINEW_PYTHON_INSTALL_DIR}/sinew/_programs.py\"
\"# Written by cmake --install (python/CMakeLists.txt): the installed programs.
SINEW = '\${bin}/sinew'
SINEW_WORKER = '\${bin}/sinew-worker'
SINEW_EVAL = '\${bin}/sinew-eval'
\")")
