# bisac::python - the Python module `bisac` (issue 14): the pybind11 extension
# bisac._bisac and the pure-Python package python/bisac/, assembled in the
# build tree so that, without installing,
#
#   PYTHONPATH=build/python /usr/bin/python3 -c "import bisac"
#
# works. The extension is built when pybind11 (Debian: pybind11-dev) and the
# Python headers (python3-dev) are found, skipped with a message otherwise;
# the pure-Python part (bisac.report, bisac.figstyle) is always there.

# The interpreter: Debian's python3 with numpy and matplotlib, found as
# scripts/find_python.sh finds it (another python3, e.g. pyenv's, may come
# first on PATH without them). -DPython_EXECUTABLE=... overrides.
if(NOT DEFINED Python_EXECUTABLE)
  execute_process(COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/find_python.sh
                  OUTPUT_VARIABLE BISAC_FOUND_PYTHON OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE BISAC_FIND_PYTHON_RESULT ERROR_QUIET)
  if(BISAC_FIND_PYTHON_RESULT EQUAL 0)
    set(Python_EXECUTABLE ${BISAC_FOUND_PYTHON} CACHE FILEPATH "The Python the module is built for")
  endif()
endif()
find_package(Python 3 COMPONENTS Interpreter Development.Module)
set(BISAC_PYTHON_DIR ${CMAKE_CURRENT_BINARY_DIR} CACHE INTERNAL "PYTHONPATH for the built module")

# The pure-Python part (the package's functions, bisac.figstyle and bisac.report, which draws
# without the extension: `bisac report` runs it), copied into the build tree whenever a file
# changes and installed, also where the extension is not built.
set(BISAC_PYTHON_SOURCES
  __init__.py
  figstyle.py
  report/__init__.py
  report/__main__.py
  report/folder.py
  report/figures.py
  report/page.py
)
foreach(f IN LISTS BISAC_PYTHON_SOURCES)
  configure_file(bisac/${f} ${BISAC_PYTHON_DIR}/bisac/${f} COPYONLY)
endforeach()
# Installed beside the C++ package: P/lib/pythonX.Y/site-packages/bisac
# (Python's own layout, also where Debian's multiarch LIBDIR differs).
if(Python_Interpreter_FOUND)
  set(BISAC_INSTALL_PYTHONDIR
      lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages
      CACHE STRING "Where the Python package bisac is installed (relative to the prefix)")
  foreach(f IN LISTS BISAC_PYTHON_SOURCES)
    get_filename_component(sub ${f} DIRECTORY)
    install(FILES bisac/${f} DESTINATION ${BISAC_INSTALL_PYTHONDIR}/bisac/${sub})
  endforeach()
endif()

# No extension in sanitizer or fuzzer builds: an instrumented extension does not load into an
# uninstrumented python3 (the pure-Python part above is there).
if(BISAC_SANITIZE OR BISAC_BUILD_FUZZERS)
  return()
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "bisac: the Python module's extension is not built (needs pybind11-dev and "
                 "python3-dev; scripts/setup.sh installs them); the pure-Python bisac.report is")
  return()
endif()
message(STATUS "bisac: Python module for ${Python_EXECUTABLE} (${Python_VERSION})")

# The static libraries go into a shared object.
set_target_properties(bisac_core bisac_montecarlo PROPERTIES POSITION_INDEPENDENT_CODE ON)

pybind11_add_module(bisac_python MODULE NO_EXTRAS  # no LTO: the libraries are not LTO objects
  bisac_module.cc
  interruptible_call.cc
  python_planner.cc
  python_values.cc
  tracker_binding.cc  # bisac.tracker_update
)
add_library(bisac::python ALIAS bisac_python)
target_link_libraries(bisac_python PRIVATE bisac::montecarlo bisac::options)
target_compile_definitions(bisac_python PRIVATE BISAC_VERSION="${PROJECT_VERSION}")
bisac_add_build_id(bisac_python)  # bisac.build_info()["build_id"]; checkpoints record it
# For the tests (tests/CMakeLists.txt): the interpreter and the PYTHONPATH.
set(BISAC_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "The Python the module is built for")
set_target_properties(bisac_python PROPERTIES
  OUTPUT_NAME _bisac
  LIBRARY_OUTPUT_DIRECTORY ${BISAC_PYTHON_DIR}/bisac)
install(TARGETS bisac_python LIBRARY DESTINATION ${BISAC_INSTALL_PYTHONDIR}/bisac)
