# One test binary per component; a test file per source file inside each.
include(GoogleTest)
find_program(SINEW_PYTHON3 python3 REQUIRED)  # the layering and findings checks

# sinew_test(NAME DIR [SERIAL] LIBS...): SERIAL tests run alone, nothing else
# beside them (they load the machine on purpose).
function(sinew_test name dir)
  cmake_parse_arguments(PARSE_ARGV 2 arg "SERIAL" "" "")
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(srcs)
    add_executable(${name} ${srcs} ${CMAKE_CURRENT_SOURCE_DIR}/support/TestPaths.cpp
                           ${CMAKE_CURRENT_SOURCE_DIR}/support/Process.cpp)
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${name} PRIVATE ${arg_UNPARSED_ARGUMENTS} GTest::gtest
                                          GTest::gtest_main GTest::gmock)
    target_compile_definitions(${name} PRIVATE
        SINEW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        SINEW_BINARY_DIR="${PROJECT_BINARY_DIR}")
    # The longest test takes about 30 s on a loaded machine (a serial one,
    # 2 minutes): one that hangs fails after 240 s (480 s) rather than
    # holding CI for long.
    if(arg_SERIAL)
      gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 480 RUN_SERIAL TRUE)
    else()
      gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 240)
    endif()
  endif()
endfunction()

sinew_test(test_common common sinew_common)
sinew_test(test_worker worker sinew_sim)
add_dependencies(test_worker sinew-eval)  # EvalCliTest runs the built program
sinew_test(test_master master sinew_master sinew_dashboard)
# The dashboard's tests talk HTTP to it with cpp-httplib's client: its
# flags on those files alone, so the other tests keep their compiled objects.
pkg_check_modules(HTTPLIB_TEST REQUIRED cpp-httplib)
function(sinew_http_client target file)
  set_source_files_properties(${file} TARGET_DIRECTORY ${target}
                              PROPERTIES COMPILE_OPTIONS "${HTTPLIB_TEST_CFLAGS}")
  target_link_libraries(${target} PRIVATE ${HTTPLIB_TEST_LINK_LIBRARIES})
endfunction()
sinew_http_client(test_master ${CMAKE_CURRENT_SOURCE_DIR}/master/DashboardTest.cpp)
sinew_test(test_tasks tasks sinew_tasks)
if(SINEW_BUILD_INTEGRATION_TESTS)
  # In-process evolution with real physics: links both sides, as only tests may.
  sinew_test(test_evolution evolution sinew_master sinew_sim)
  # Real processes on loopback.
  sinew_test(test_integration integration sinew_common sinew_curve PkgConfig::ZMQ)
  # Runs under a machine its tests load themselves (busy loops): alone.
  sinew_test(test_load load SERIAL sinew_common)
  foreach(t test_evolution test_integration test_load)
    if(TARGET ${t})
      add_dependencies(${t} sinew sinew-worker sinew-eval)
    endif()
  endforeach()
  if(TARGET test_integration)
    add_dependencies(test_integration sinew-neat-bench)  # NeatBenchTest runs it
    sinew_http_client(test_integration ${CMAKE_CURRENT_SOURCE_DIR}/integration/DashboardTest.cpp)
  endif()
endif()

# `sinew report` in headless Chromium: a short run and a tiny study, their
# reports loaded and their charts read back (about 30 s; screenshots stay in
# the build folder's report-test/).
if(SINEW_BUILD_INTEGRATION_TESTS AND SINEW_REPORT)
  add_test(NAME ReportInBrowser
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report/browser_test.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(ReportInBrowser PROPERTIES TIMEOUT 180)
  # The live dashboard of a running master in the same browser (about 20 s).
  add_test(NAME DashboardInBrowser
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report/dashboard_test.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(DashboardInBrowser PROPERTIES TIMEOUT 180)
endif()

# Hosts in network namespaces (tests/netns/netns_test.sh; needs root): a
# master and three workers over veths with CURVE, delay and jitter (the
# relay below: this kernel has no netem), packet loss (nftables), a
# partition, a slow link and a master restarted; outputs equal a local run.
if(SINEW_BUILD_INTEGRATION_TESTS)
  add_executable(sinew-delay-relay ${CMAKE_CURRENT_SOURCE_DIR}/netns/delay_relay.cpp)
  target_link_libraries(sinew-delay-relay PRIVATE CLI11::CLI11 Threads::Threads)
  add_test(NAME NetworkNamespaces
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netns/netns_test.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(NetworkNamespaces PROPERTIES TIMEOUT 180)
  if(TARGET test_integration)
    add_dependencies(test_integration sinew-delay-relay)
  endif()
endif()

# Sinew under a real single-node Slurm that the test starts itself
# (tests/slurm/slurm_test.sh, docs/slurm.md): a run, a run scancel'ed and
# resubmitted, and a study, each equal to the same run locally (about 40 s).
# Needs root and scripts/setup.sh --with-slurm; it fails, never skips, without.
if(SINEW_BUILD_INTEGRATION_TESTS)
  add_test(NAME SlurmCluster
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_test.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(SlurmCluster PROPERTIES TIMEOUT 240)
endif()

# docs/findings.md and docs/parameters.md against the committed studies'
# outputs (docs/results/) and against `sinew config` of every config they
# audit: scripts/findings.py --check (python3, standard library; about 2 s).
if(SINEW_BUILD_INTEGRATION_TESTS)
  add_test(NAME FindingsPageMatchesStudies
           COMMAND ${SINEW_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/findings.py --check
                   --sinew $<TARGET_FILE:sinew>)
  set_tests_properties(FindingsPageMatchesStudies PROPERTIES TIMEOUT 120)
endif()

# The water tests check the drag model's functions (worker/src/sim/Water.hpp)
# directly, besides whole evaluations, and step the world (sim/World.hpp, ODE)
# themselves for prescribed strokes.
if(TARGET test_worker)
  target_include_directories(test_worker PRIVATE ${PROJECT_SOURCE_DIR}/worker/src)
  target_link_libraries(test_worker PRIVATE Eigen3::Eigen PkgConfig::ODE)
endif()

# The algorithms and the run loop link without ZeroMQ (master/CMakeLists.txt,
# sinew-no-sockets): the program exists only if that holds.
add_test(NAME NoSocketsInEvolutionOrRunLoop COMMAND sinew-no-sockets)

# master/'s layering (docs/architecture.md): every #include on an arrow of the
# map, ZeroMQ only in dispatch/, CLI11 only in app/, run files named only by
# RunFiles and StudyFiles; and the check fails on a planted upward include.
add_test(NAME Layering
         COMMAND ${SINEW_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layers.py
                 ${PROJECT_SOURCE_DIR})
add_test(NAME LayeringCatchesAPlantedUpwardInclude
         COMMAND ${SINEW_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layers.py
                 ${CMAKE_CURRENT_SOURCE_DIR}/layering/planted)
set_tests_properties(LayeringCatchesAPlantedUpwardInclude PROPERTIES
    PASS_REGULAR_EXPRESSION "run/ includes dispatch/.*Dispatcher.hpp.*an arrow not in the map")

# The image build (docker/Dockerfile) gets every folder and file this build
# reads, and .dockerignore keeps none of them out: a static check in a second,
# without docker, since the end-to-end docker test (tests/docker/compose_test.sh,
# docs/docker.md) is not part of CI.
add_test(NAME DockerBuildContext
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docker/build_context_test.sh ${PROJECT_SOURCE_DIR})

# The Python package (python/, docs/python.md) with pytest (Debian's
# python3-pytest): reading runs and studies, and evaluations bit-identical to
# sinew-eval, on small real runs it makes with the built programs (about
# 15 s).
if(TARGET _sinew AND SINEW_BUILD_INTEGRATION_TESTS)
  add_test(NAME PythonPackage
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   --basetemp=${CMAKE_CURRENT_BINARY_DIR}/python-test
                   ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(PythonPackage PROPERTIES TIMEOUT 240
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SINEW_BUILD_DIR=${PROJECT_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1")
endif()
# `cmake --install` into a scratch prefix and the installed package used from
# there (tests/python/install_test.sh; a second or two). Like the two beside
# it, not in the sanitizer build, which builds only the unit tests.
if(TARGET _sinew AND SINEW_BUILD_INTEGRATION_TESTS)
  add_test(NAME PythonPackageInstalls
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/python/install_test.sh ${PROJECT_BINARY_DIR}
                   ${Python_EXECUTABLE} ${SINEW_PYTHON_INSTALL_DIR})
  set_tests_properties(PythonPackageInstalls PROPERTIES TIMEOUT 120)
endif()
# docs/python-study.ipynb's outputs are what its cells give with this build
# (scripts/python_notebook.py --check; matplotlib, python3-matplotlib; 2 s).
if(TARGET _sinew AND SINEW_BUILD_INTEGRATION_TESTS)
  add_test(NAME PythonNotebookIsCurrent
           COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/python_notebook.py --check)
  set_tests_properties(PythonNotebookIsCurrent PROPERTIES TIMEOUT 120
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1")
endif()
