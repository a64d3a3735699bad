# Three short programs that use the library as a user would (examples/README.md):
# examples/<name>.cpp -> build/bin/example_<name>. With the tests on, each runs once on small
# real or simulated input (examples/run_example.sh).
foreach(name detect_vegetation classify_scan sim_frame)
  add_executable(example_${name} ${name}.cpp)
  target_link_libraries(example_${name} PRIVATE sylva::sylva)
  sylva_set_warnings(example_${name})
endforeach()

if(SYLVA_BUILD_TESTS)
  foreach(name detect_vegetation classify_scan sim_frame)
    add_test(NAME examples.${name}
      COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/run_example.sh" ${name} "${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
              "${SYLVA_DATA_DIR}"
      WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
    # The script prints SKIPPED (and exits 0) when the data folder it needs is absent.
    set_tests_properties(examples.${name} PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED")
  endforeach()
endif()
