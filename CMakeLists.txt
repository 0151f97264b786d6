cmake_minimum_required(VERSION 3.25)
project(stairlab VERSION 0.1.0 LANGUAGES CXX)

# Release by default: every figure this tool reports is a timing or a long simulation.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
add_compile_options(-Wall -Wextra -Wpedantic)

# Sanitized builds (fuzz/sanitize.sh, fuzz/run.sh; docs/fuzzing.md), never the default: every target
# with AddressSanitizer and UndefinedBehaviorSanitizer (a report aborts), and with STAIRLAB_FUZZ
# (clang only) libFuzzer's coverage too, plus the fuzz targets of fuzz/.
option(STAIRLAB_SANITIZE "Build every target with ASan and UBSan" OFF)
option(STAIRLAB_FUZZ "Build the libFuzzer targets of fuzz/ (clang; implies STAIRLAB_SANITIZE)" OFF)
if(STAIRLAB_SANITIZE OR STAIRLAB_FUZZ)
  set(STAIRLAB_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  if(STAIRLAB_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
      message(FATAL_ERROR "STAIRLAB_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
    endif()
    list(APPEND STAIRLAB_SANITIZER_FLAGS -fsanitize=fuzzer-no-link)
  endif()
  add_compile_options(${STAIRLAB_SANITIZER_FLAGS})
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)  # defines BT_USE_DOUBLE_PRECISION
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(NLopt REQUIRED)
find_package(PNG REQUIRED)  # filmstrip images, replay screenshots in tests
# Second physics engine (runner/sim/MujocoWorld.cpp). Debian's mujocoConfig.cmake names qhull
# headers the package does not install, so the library is found directly.
find_library(MUJOCO_LIBRARY mujoco REQUIRED)
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)

# The controller library: pure math, no Bullet, SQLite or YAML.
file(GLOB STABILIZER_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/stabilizer/*.cpp)
add_library(stabilizer STATIC ${STABILIZER_SOURCES})
target_include_directories(stabilizer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stabilizer PUBLIC Eigen3::Eigen PkgConfig::URDFDOM)

# The rooms of runner/: one static library each, linked only to the rooms its layering allows
# (ROOMS), so a room that reaches past them fails to link, and tests/rooms/check_includes.py
# (target `rooms`, built with the binary) refuses any #include across a boundary not listed here.
set_property(GLOBAL PROPERTY STAIRLAB_ROOM_LINES "")
function(stairlab_room room)
  cmake_parse_arguments(R "" "" "ROOMS;LIBS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/runner/${room}/*.cpp)
  list(FILTER srcs EXCLUDE REGEX ".*/main\\.cpp$")
  add_library(runner_${room} STATIC ${srcs})
  target_include_directories(runner_${room} PUBLIC ${PROJECT_SOURCE_DIR})
  set(deps stabilizer)
  foreach(d IN LISTS R_ROOMS)
    list(APPEND deps runner_${d})
  endforeach()
  target_link_libraries(runner_${room} PUBLIC ${deps} ${R_LIBS})
  list(JOIN R_ROOMS " " below)
  set_property(GLOBAL APPEND PROPERTY STAIRLAB_ROOM_LINES "${room}: ${below}")
endfunction()

stairlab_room(common)                                           # files, JSON, exit codes, field-list printing
stairlab_room(config ROOMS common)                              # plant, scene and metric field lists
stairlab_room(experiment ROOMS config common LIBS yaml-cpp)     # experiment files, overrides, validation
stairlab_room(sim ROOMS experiment config common LIBS PkgConfig::BULLET ${MUJOCO_LIBRARY})
stairlab_room(store ROOMS config common LIBS SQLite::SQLite3 yaml-cpp)  # SQLite, and only here
stairlab_room(plot ROOMS sim common)
stairlab_room(replay ROOMS experiment common LIBS PNG::PNG)
stairlab_room(sweep ROOMS store experiment common)
stairlab_room(report ROOMS store experiment config common)
stairlab_room(cluster ROOMS sweep store common)
stairlab_room(tune ROOMS sweep store experiment config common LIBS NLopt::nlopt)
stairlab_room(cli ROOMS tune cluster report sweep replay plot store sim experiment config common)
target_include_directories(runner_sim PRIVATE ${MUJOCO_INCLUDE_DIR})
# The commit at configure time: the installed binary's provenance (runner/common/DataRoot.h).
execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} rev-parse HEAD OUTPUT_VARIABLE STAIRLAB_GIT_COMMIT
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE git_result)
if(NOT git_result EQUAL 0 OR STAIRLAB_GIT_COMMIT STREQUAL "")
  set(STAIRLAB_GIT_COMMIT unknown)
endif()
target_compile_definitions(runner_common PUBLIC STAIRLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  STAIRLAB_VERSION="${PROJECT_VERSION}")
set_source_files_properties(${PROJECT_SOURCE_DIR}/runner/common/DataRoot.cpp PROPERTIES
  COMPILE_DEFINITIONS STAIRLAB_GIT_COMMIT="${STAIRLAB_GIT_COMMIT}")
target_compile_definitions(runner_store PRIVATE STAIRLAB_BULLET_VERSION="${BULLET_VERSION}")
# Every room, for the tests and benchmarks that drive the whole runner.
add_library(runner INTERFACE)
target_link_libraries(runner INTERFACE runner_cli)

find_program(ROOMS_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
get_property(room_lines GLOBAL PROPERTY STAIRLAB_ROOM_LINES)
list(JOIN room_lines "\n" room_text)
file(WRITE ${CMAKE_BINARY_DIR}/rooms.txt "${room_text}\n")
file(GLOB_RECURSE ROOM_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/runner/*.h ${PROJECT_SOURCE_DIR}/runner/*.cpp)
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/rooms.ok
  COMMAND ${ROOMS_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/rooms/check_includes.py ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/rooms.txt
  COMMAND ${CMAKE_COMMAND} -E touch ${CMAKE_BINARY_DIR}/rooms.ok
  DEPENDS ${ROOM_FILES} ${CMAKE_BINARY_DIR}/rooms.txt ${PROJECT_SOURCE_DIR}/tests/rooms/check_includes.py
  COMMENT "Checking the includes of runner/ against its rooms")
add_custom_target(rooms ALL DEPENDS ${CMAKE_BINARY_DIR}/rooms.ok)

add_executable(stairlab runner/cli/main.cpp)
target_link_libraries(stairlab PRIVATE runner_cli CLI11::CLI11)
add_dependencies(stairlab rooms)

# `cmake --install build --prefix P`: P/bin/stairlab and its data under P/share/stairlab (the
# binary finds them there, runner/common/DataRoot.h); `make deb` packs the same with CPack.
include(GNUInstallDirs)
install(TARGETS stairlab RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
set(STAIRLAB_SHARE ${CMAKE_INSTALL_DATADIR}/stairlab)
install(DIRECTORY assets experiments DESTINATION ${STAIRLAB_SHARE})
install(FILES runner/plot/plot_traces.py runner/plot/trace_format.py DESTINATION ${STAIRLAB_SHARE}/runner/plot)
install(FILES runner/replay/replay.html DESTINATION ${STAIRLAB_SHARE}/runner/replay)
file(GLOB REPORT_SCRIPTS ${PROJECT_SOURCE_DIR}/runner/report/*.py)
install(FILES ${REPORT_SCRIPTS} DESTINATION ${STAIRLAB_SHARE}/runner/report)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME stairlab)
set(CPACK_PACKAGE_CONTACT "stairlab maintainers <stairlab@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "offline experiment runner for humanoid stair-climbing stabilizers (HRP-4, Bullet, MuJoCo)")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)  # the shared libraries' packages, from dpkg-shlibdeps
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3-matplotlib, libjs-three")  # plot/report, replay
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
include(CPack)

if(STAIRLAB_FUZZ)
  add_subdirectory(fuzz)
endif()

# Tests and benchmarks need GoogleTest, Google Benchmark and ALGLIB; `make run` builds without them.
option(STAIRLAB_TESTS "Build the tests and benchmarks" ON)
if(NOT STAIRLAB_TESTS)
  return()
endif()
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
enable_testing()
include(GoogleTest)
# One GoogleTest executable per test file: tests/unit (no simulator) and tests/integration (HRP-4).
file(GLOB UNIT_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/unit/*.cpp)
foreach(src ${UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE stabilizer GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE STAIRLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
endforeach()
# The QP solver is checked against ALGLIB's, a second solver used only in tests.
find_library(ALGLIB_LIBRARY alglib REQUIRED)
target_link_libraries(test_qp_solver PRIVATE ${ALGLIB_LIBRARY})
file(GLOB INTEGRATION_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/integration/*.cpp)
foreach(src ${INTEGRATION_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE runner GTest::gtest_main)
  gtest_discover_tests(${name} PROPERTIES LABELS integration DISCOVERY_TIMEOUT 60)
endforeach()

# Benchmarks (Google Benchmark), never part of the tests.
file(GLOB BENCHMARKS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/*.cpp)
foreach(src ${BENCHMARKS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE stabilizer benchmark::benchmark_main)
  target_compile_definitions(${name} PRIVATE STAIRLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
# The sweep expansion benchmark reads experiment files: it needs the runner.
target_link_libraries(bench_sweep_spec PRIVATE runner)

# scripts/findings.py (`make findings`): its pieces, a tiny run of it, and the README's summary
# block against docs/findings/summary.md. Debian's Python (stdlib and sqlite3 only).
find_program(DEBIAN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT DEBIAN_PYTHON3)
  find_program(DEBIAN_PYTHON3 python3 REQUIRED)
endif()
add_test(NAME findings.units COMMAND ${DEBIAN_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/integration/test_findings.py units)
add_test(NAME findings.smoke COMMAND ${DEBIAN_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/integration/test_findings.py smoke
  $<TARGET_FILE:stairlab> ${CMAKE_BINARY_DIR}/findings-test)
# The report's "Beyond the paper" section on a small real database (10 short runs).
add_test(NAME report.beyond COMMAND ${DEBIAN_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/integration/test_report_beyond.py
  $<TARGET_FILE:stairlab> ${CMAKE_BINARY_DIR}/report-beyond-test)
add_test(NAME findings.readme_summary COMMAND ${DEBIAN_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/findings.py --check-readme)
# The rooms checker refuses what crosses a room (a tiny tree of its own).
add_test(NAME rooms.checker COMMAND ${DEBIAN_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/rooms/test_check_includes.py)
set_tests_properties(rooms.checker PROPERTIES LABELS unit)
# The installed binary without its source tree (tests/install/run.sh; the Debian package: .ci/run).
add_test(NAME install.prefix COMMAND bash ${PROJECT_SOURCE_DIR}/tests/install/run.sh ${CMAKE_BINARY_DIR})
set_tests_properties(findings.units findings.smoke findings.readme_summary report.beyond install.prefix PROPERTIES LABELS integration)
set_tests_properties(report.beyond PROPERTIES TIMEOUT 300)
set_tests_properties(findings.smoke PROPERTIES TIMEOUT 300)
