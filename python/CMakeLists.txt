# The Python module `coactive` (docs/python.md), built with pybind11 against Debian's python3
# into <build>/python: PYTHONPATH=build/python python3 -c "import coactive".
set(PYBIND11_FINDPYTHON ON)
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)  # Debian's, whatever else is first on PATH
endif()
find_package(Python 3.9 COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "coactive: the Python module is not built (python3-dev and python3-pybind11 are needed)")
  return()
endif()
# NO_EXTRAS: no link-time optimisation over the static libraries (it would multiply the link time).
pybind11_add_module(coactive_python NO_EXTRAS coactive_module.cpp)
set_target_properties(coactive_python PROPERTIES OUTPUT_NAME coactive LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(coactive_python PRIVATE coactive::coactive $<BUILD_INTERFACE:coactive_warnings>)
set(COACTIVE_PYTHON_DIR ${PROJECT_BINARY_DIR}/python PARENT_SCOPE)
set(COACTIVE_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)
