# libFuzzer targets, one per entry point that reads outside input (docs/fuzzing.md). Built only with
# -DSTAIRLAB_FUZZ=ON (clang), where the top-level CMakeLists.txt instruments every target for
# libFuzzer, ASan and UBSan; fuzz/run.sh builds and runs them. A target compiles the one source
# of its entry point with the rooms below it, not that entry's whole room (a shorter CI build).
function(stairlab_fuzz_target name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp ${F_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set(STAIRLAB_FUZZ_TARGETS ${STAIRLAB_FUZZ_TARGETS} ${name} PARENT_SCOPE)
endfunction()

set(R ${PROJECT_SOURCE_DIR}/runner)
stairlab_fuzz_target(fuzz_experiment_yaml LIBS runner_experiment)
stairlab_fuzz_target(fuzz_sweep_spec SOURCES ${R}/sweep/SweepSpec.cpp LIBS runner_experiment)
stairlab_fuzz_target(fuzz_urdf LIBS stabilizer)
stairlab_fuzz_target(fuzz_resolved_config LIBS runner_experiment)
stairlab_fuzz_target(fuzz_trace_table SOURCES ${R}/replay/TraceTable.cpp)
stairlab_fuzz_target(fuzz_sql_guard
  SOURCES ${R}/store/ResultsDatabase.cpp ${R}/store/NewDatabaseFile.cpp ${R}/store/StorageReserve.cpp ${R}/store/ValueFormat.cpp
          ${R}/store/SqliteHeapLimit.cpp
  LIBS runner_config SQLite::SQLite3 yaml-cpp)
target_compile_definitions(fuzz_sql_guard PRIVATE STAIRLAB_BULLET_VERSION="${BULLET_VERSION}")
add_custom_target(fuzz_targets DEPENDS ${STAIRLAB_FUZZ_TARGETS})
