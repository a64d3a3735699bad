cmake_minimum_required(VERSION 3.22)
project(sylva VERSION 0.1.0 DESCRIPTION "Vegetation detection and terrain classification for outdoor robots"
        LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SYLVA_WERROR "Treat warnings as errors" ON)
option(SYLVA_SANITIZE "Build with ASan + UBSan" OFF)
option(SYLVA_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SYLVA_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(SYLVA_BUILD_TOOLS "Build the developer tools (tools/*.cpp)" ON)
option(SYLVA_BUILD_EXAMPLES "Build the example programs (examples/*.cpp)" ON)
option(SYLVA_BUILD_ROS "Build the ROS 1 adapter (ros/: sylva bag, map --bag, the sylva_ros node) when Debian's ROS 1 is installed" ON)
option(SYLVA_BUILD_PYTHON "Build the Python module when pybind11, numpy and python3-dev are installed" ON)
option(SYLVA_FUZZ "Build the libFuzzer targets of fuzz/ (needs -DCMAKE_CXX_COMPILER=clang++; scripts/fuzz.sh)" OFF)
# Unity build: compile the .cpp files of each target in batches, so the heavy headers (OpenCV, PCL,
# Eigen, GoogleTest, nlohmann-json) are parsed once per batch instead of once per file. CI turns it
# on; it is off by default because an incremental rebuild after one edit recompiles a whole batch.
option(SYLVA_UNITY_BUILD "Compile each target's sources in unity batches (faster clean builds)" OFF)
if(SYLVA_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(Warnings)
include(Sanitizers)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")

set(SYLVA_OPENCV_COMPONENTS core imgproc imgcodecs features2d ximgproc ml calib3d video)
string(REPLACE ";" " " SYLVA_OPENCV_COMPONENTS_SPACE "${SYLVA_OPENCV_COMPONENTS}")
find_package(OpenCV 4 REQUIRED COMPONENTS ${SYLVA_OPENCV_COMPONENTS})
find_package(nlohmann_json 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nanoflann REQUIRED)
# libsvm ships no CMake config on Debian: find the header and library directly.
find_path(LIBSVM_INCLUDE_DIR svm.h PATH_SUFFIXES libsvm REQUIRED)
find_library(LIBSVM_LIBRARY svm REQUIRED)

# ---- library: every src/<module>/*.cpp is part of libsylva ---------------------------------
configure_file(include/sylva/version.hpp.in "${CMAKE_BINARY_DIR}/generated/sylva/version.hpp" @ONLY)
file(GLOB_RECURSE SYLVA_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
add_library(sylva ${SYLVA_SOURCES})
add_library(sylva::sylva ALIAS sylva)
target_include_directories(sylva PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(sylva PUBLIC ${OpenCV_LIBS} nlohmann_json::nlohmann_json TBB::tbb Eigen3::Eigen
                      PRIVATE yaml-cpp nanoflann::nanoflann ${LIBSVM_LIBRARY})
target_include_directories(sylva SYSTEM PRIVATE ${LIBSVM_INCLUDE_DIR})
target_include_directories(sylva SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
set_target_properties(sylva PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME sylva)
sylva_set_warnings(sylva)

# ---- the ROS 1 adapter (ros/): sets SYLVA_ROS1_FOUND, says in the configure output what it builds --
add_subdirectory(ros)

# ---- the CLI: build/bin/sylva ------------------------------------------------------------------
file(GLOB SYLVA_CLI_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/apps/sylva/*.cpp")
if(NOT SYLVA_ROS1_FOUND)
  list(FILTER SYLVA_CLI_SOURCES EXCLUDE REGEX "/bag_[a-z_]*\\.cpp$")  # `sylva bag` needs rosbag
endif()
add_executable(sylva_cli ${SYLVA_CLI_SOURCES})
set_target_properties(sylva_cli PROPERTIES OUTPUT_NAME sylva)
target_link_libraries(sylva_cli PRIVATE sylva::sylva CLI11::CLI11)
if(SYLVA_ROS1_FOUND)
  # Only the files that use ROS see its headers and SYLVA_HAVE_ROS1: the other CLI objects keep
  # their flags (and their ccache entries) whether or not ROS is installed.
  target_link_libraries(sylva_cli PRIVATE $<LINK_ONLY:sylva_ros1>)
  file(GLOB SYLVA_CLI_ROS1_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/apps/sylva/bag_*.cpp")
  list(APPEND SYLVA_CLI_ROS1_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/apps/sylva/main.cpp"
       "${CMAKE_CURRENT_SOURCE_DIR}/apps/sylva/map_command.cpp")
  set_source_files_properties(${SYLVA_CLI_ROS1_SOURCES} PROPERTIES
    INCLUDE_DIRECTORIES "${SYLVA_ROS1_INCLUDE_DIRS}" COMPILE_DEFINITIONS SYLVA_HAVE_ROS1=1 SKIP_UNITY_BUILD_INCLUSION ON)
endif()
# `--params NAME` finds data/params/spreading_NAME.json in the install or, for a build tree, here.
# `--model NAME` finds data/models/NAME/model.json the same way.
target_compile_definitions(sylva_cli PRIVATE SYLVA_SOURCE_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
sylva_set_warnings(sylva_cli)

# ---- developer tools: tools/<name>.cpp -> build/bin/<name> (e.g. re-deriving baked tables) ----
set(SYLVA_TOOL_SOURCES "")
if(SYLVA_BUILD_TOOLS)
  file(GLOB SYLVA_TOOL_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tools/*.cpp")
endif()
foreach(src IN LISTS SYLVA_TOOL_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sylva::sylva)
  sylva_set_warnings(${name})
endforeach()

# ---- install + package config + pkg-config -----------------------------------------------------
include(CMakePackageConfigHelpers)
install(TARGETS sylva EXPORT sylvaTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS sylva_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY data/params data/models DESTINATION ${CMAKE_INSTALL_DATADIR}/sylva)
install(DIRECTORY include/sylva DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(FILES "${CMAKE_BINARY_DIR}/generated/sylva/version.hpp" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sylva)
install(EXPORT sylvaTargets NAMESPACE sylva:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sylva)
configure_package_config_file(cmake/sylvaConfig.cmake.in "${CMAKE_BINARY_DIR}/sylvaConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sylva)
write_basic_package_version_file("${CMAKE_BINARY_DIR}/sylvaConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_BINARY_DIR}/sylvaConfig.cmake" "${CMAKE_BINARY_DIR}/sylvaConfigVersion.cmake"
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sylva)
file(RELATIVE_PATH SYLVA_PC_TO_PREFIX "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
configure_file(cmake/sylva.pc.in "${CMAKE_BINARY_DIR}/sylva.pc" @ONLY)
install(FILES "${CMAKE_BINARY_DIR}/sylva.pc" DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# ---- tests and benchmarks ----------------------------------------------------------------------
if(SYLVA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SYLVA_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SYLVA_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

if(SYLVA_FUZZ)
  add_subdirectory(fuzz)
endif()

# ---- the Python module (python/): not under the sanitizers, whose runtime a stock python3 lacks ----
if(SYLVA_BUILD_PYTHON AND NOT SYLVA_SANITIZE)
  add_subdirectory(python)
endif()
