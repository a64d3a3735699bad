# The Python module `sylva` (pybind11 + numpy from Debian): built into build/python/sylva/ when
# python3-dev, pybind11-dev and python3-numpy are installed (scripts/setup-debian.sh installs them);
# use it with PYTHONPATH=build/python. Debian's interpreter (/usr/bin/python3) is preferred over
# any other python3 on PATH, because Debian's numpy and pytest belong to it.
if(EXISTS /usr/bin/python3 AND NOT Python3_EXECUTABLE)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
find_package(pybind11 CONFIG QUIET)
if(NOT Python3_FOUND OR NOT Python3_NumPy_FOUND OR NOT pybind11_FOUND)
  message(STATUS "sylva Python module: not built (needs python3-dev, python3-numpy, pybind11-dev)")
  return()
endif()

set(SYLVA_PYTHON_DIR "${CMAKE_BINARY_DIR}/python/sylva")
file(GLOB SYLVA_PYTHON_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
pybind11_add_module(sylva_python MODULE NO_EXTRAS ${SYLVA_PYTHON_SOURCES})
set_target_properties(sylva_python PROPERTIES OUTPUT_NAME _sylva LIBRARY_OUTPUT_DIRECTORY "${SYLVA_PYTHON_DIR}")
target_link_libraries(sylva_python PRIVATE sylva::sylva)
# Shipped models by name (data/models/<name>), as the CLI's --model NAME.
target_compile_definitions(sylva_python PRIVATE SYLVA_SOURCE_DATA_DIR="${CMAKE_SOURCE_DIR}/data")
target_include_directories(sylva_python SYSTEM PRIVATE ${Python3_NumPy_INCLUDE_DIRS})
sylva_set_warnings(sylva_python)
# The pure-Python part of the package sits beside the extension.
foreach(f __init__.py __init__.pyi py.typed)
  configure_file("${CMAKE_CURRENT_SOURCE_DIR}/sylva/${f}" "${SYLVA_PYTHON_DIR}/${f}" COPYONLY)
endforeach()

if(SYLVA_BUILD_TESTS)
  execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import pytest" RESULT_VARIABLE SYLVA_NO_PYTEST OUTPUT_QUIET ERROR_QUIET)
  if(SYLVA_NO_PYTEST)
    message(STATUS "sylva Python tests: not run (needs python3-pytest)")
  else()
    add_test(NAME python.pytest
             COMMAND "${Python3_EXECUTABLE}" -m pytest -q -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}/tests")
    set_tests_properties(python.pytest PROPERTIES
      WORKING_DIRECTORY "${CMAKE_SOURCE_DIR}"
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;SYLVA_CLI=$<TARGET_FILE:sylva_cli>;PYTHONDONTWRITEBYTECODE=1")
  endif()
endif()
