# One GoogleTest binary per module folder: tests/<module>/*_test.cpp -> sylva_<module>_tests.
find_package(GTest REQUIRED)
include(GoogleTest)

# Where the real datasets live. Tests that need one skip with a visible message when it is absent.
set(SYLVA_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Folder holding the shared datasets")

add_library(sylva_test_support INTERFACE)
target_include_directories(sylva_test_support INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}/support")
target_compile_definitions(sylva_test_support INTERFACE
  SYLVA_DEFAULT_DATA_DIR="${SYLVA_DATA_DIR}"
  SYLVA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SYLVA_CLI_PATH="$<TARGET_FILE:sylva_cli>")

file(GLOB SYLVA_TEST_MODULES LIST_DIRECTORIES true RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}"
     "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(module IN LISTS SYLVA_TEST_MODULES)
  file(GLOB module_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp")
  if(NOT module_tests)
    continue()
  endif()
  if(module STREQUAL "ros" AND NOT SYLVA_ROS1_FOUND)
    continue()  # the ROS 1 adapter's tests need the adapter (ros/CMakeLists.txt says why it is absent)
  endif()
  set(target sylva_${module}_tests)
  add_executable(${target} ${module_tests})
  target_link_libraries(${target} PRIVATE sylva::sylva sylva_test_support GTest::gtest GTest::gtest_main)
  if(module STREQUAL "ros")
    # The node test talks to a real rosmaster and starts build/bin/sylva_ros.
    target_link_libraries(${target} PRIVATE sylva_ros1 PkgConfig::SYLVA_ROSCPP)
    target_compile_definitions(${target} PRIVATE SYLVA_ROS_NODE_PATH="$<TARGET_FILE:sylva_ros>")
    add_dependencies(${target} sylva_ros)
  endif()
  # Tests run the CLI binary; the concurrency tests use the library alone (the TSan pass builds
  # only them).
  if(NOT module STREQUAL "concurrency")
    add_dependencies(${target} sylva_cli)
  endif()
  sylva_set_warnings(${target})
  # Under ThreadSanitizer the tests are listed when ctest runs rather than right after linking, so
  # that a binary the sanitizer cannot start fails its test, not the build.
  set(discovery_mode POST_BUILD)
  if(SYLVA_SANITIZE_THREAD)
    set(discovery_mode PRE_TEST)
  endif()
  gtest_discover_tests(${target}
    DISCOVERY_MODE ${discovery_mode}
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
    PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]"
    DISCOVERY_TIMEOUT 60)
endforeach()

# A tiny consumer project must build against the installed package (find_package and pkg-config).
add_test(NAME package.consumer_builds_against_install
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/package/check_install.sh" "${PROJECT_BINARY_DIR}"
          "${CMAKE_CURRENT_SOURCE_DIR}/package/consumer")

# The hostile-input tests write real deflate streams (PNG decompression bombs).
find_package(ZLIB REQUIRED)
target_link_libraries(sylva_cli_tests PRIVATE ZLIB::ZLIB)
