# libFuzzer targets (fuzz/<name>_fuzz.cpp -> build-fuzz/bin/sylva_fuzz_<name>), built with clang,
# AddressSanitizer and UBSan when SYLVA_FUZZ=ON; scripts/fuzz.sh configures, builds and runs them.
# Only what the parsers need is compiled for them, instrumented for coverage: the modules core, io,
# calibration and ml (every data, calibration and model file format), plus the files that read
# spreading parameter files and scene descriptions with what they pull in (SYLVA_FUZZ_EXTRA_SOURCES,
# a separate library, so that targets link only the objects they use).
# OpenCV, libpng, libtiff and yaml-cpp are the system libraries and not instrumented.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "SYLVA_FUZZ needs clang's libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++ "
                      "(scripts/fuzz.sh does)")
endif()

set(SYLVA_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                     -fno-omit-frame-pointer -g)
set(SYLVA_FUZZ_MODULES core io calibration ml)
set(SYLVA_FUZZ_LIB_SOURCES "")
foreach(module IN LISTS SYLVA_FUZZ_MODULES)
  file(GLOB module_sources CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/src/${module}/*.cpp")
  list(APPEND SYLVA_FUZZ_LIB_SOURCES ${module_sources})
endforeach()

add_library(sylva_fuzz_parsers STATIC ${SYLVA_FUZZ_LIB_SOURCES})
target_compile_options(sylva_fuzz_parsers PUBLIC ${SYLVA_FUZZ_FLAGS})
target_include_directories(sylva_fuzz_parsers PUBLIC "${PROJECT_SOURCE_DIR}/include" "${PROJECT_BINARY_DIR}/generated")
target_include_directories(sylva_fuzz_parsers SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS} ${LIBSVM_INCLUDE_DIR})
target_link_libraries(sylva_fuzz_parsers PUBLIC ${OpenCV_LIBS} nlohmann_json::nlohmann_json TBB::tbb Eigen3::Eigen
                      yaml-cpp nanoflann::nanoflann ${LIBSVM_LIBRARY})

set(SYLVA_FUZZ_EXTRA_SOURCES "")
foreach(module IN ITEMS spectral segmentation features synth)
  file(GLOB module_sources CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/src/${module}/*.cpp")
  list(APPEND SYLVA_FUZZ_EXTRA_SOURCES ${module_sources})
endforeach()
# The lidar geometry kernels (GCC-only target pragmas) are not needed by any parser.
list(FILTER SYLVA_FUZZ_EXTRA_SOURCES EXCLUDE REGEX "/features/geometry[^/]*\\.cpp$")
list(APPEND SYLVA_FUZZ_EXTRA_SOURCES "${PROJECT_SOURCE_DIR}/src/vegetation/spreading_params.cpp"
     "${PROJECT_SOURCE_DIR}/src/vegetation/spreading_colour_index.cpp" "${PROJECT_SOURCE_DIR}/src/vegetation/spreading_exposure.cpp"
     "${PROJECT_SOURCE_DIR}/src/vegetation/spreading_illumination.cpp"
     "${PROJECT_SOURCE_DIR}/src/sim/scene_builder.cpp" "${PROJECT_SOURCE_DIR}/src/sim/scene.cpp")
add_library(sylva_fuzz_extras STATIC ${SYLVA_FUZZ_EXTRA_SOURCES})
set_target_properties(sylva_fuzz_extras PROPERTIES UNITY_BUILD_BATCH_SIZE 16)
target_link_libraries(sylva_fuzz_extras PUBLIC sylva_fuzz_parsers)

file(GLOB SYLVA_FUZZ_TARGET_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp")
set(SYLVA_FUZZ_TARGETS "")
foreach(src IN LISTS SYLVA_FUZZ_TARGET_SOURCES)
  get_filename_component(stem ${src} NAME_WE)
  string(REGEX REPLACE "_fuzz$" "" name ${stem})
  add_executable(sylva_fuzz_${name} ${src})
  target_link_libraries(sylva_fuzz_${name} PRIVATE sylva_fuzz_extras sylva_fuzz_parsers)
  target_link_options(sylva_fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  set_target_properties(sylva_fuzz_${name} PROPERTIES UNITY_BUILD OFF)
  list(APPEND SYLVA_FUZZ_TARGETS sylva_fuzz_${name})
endforeach()
add_custom_target(sylva_fuzz DEPENDS ${SYLVA_FUZZ_TARGETS})
