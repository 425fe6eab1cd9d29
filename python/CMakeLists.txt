# The Python package bcid: the extension _bcid (pybind11) and the pure-Python layer, laid out in
# ${PROJECT_BINARY_DIR}/python/bcid so that PYTHONPATH=build/python imports it (the set-up
# scripts add that directory to /usr/bin/python3's path), and installed under
# ${BCID_PYTHON_INSTALL_DIR}.
# Debian's interpreter and headers (python3-dev), not whatever python3 the PATH finds first.
set(PYBIND11_FINDPYTHON ON)
if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 2.6 CONFIG REQUIRED)

set(_pkg ${PROJECT_BINARY_DIR}/python/bcid)
# NO_EXTRAS: no link-time optimisation (minutes of linking the static libraries for nothing measurable).
pybind11_add_module(_bcid NO_EXTRAS src/bindings.cpp)
set_target_properties(_bcid PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(_bcid PRIVATE bcid_app_lib bcid::warnings)
set_target_properties(_bcid PROPERTIES LIBRARY_OUTPUT_DIRECTORY $<1:${_pkg}>)
set(_bcid_python_files __init__.py _dask.py figures.py)
foreach(_py IN LISTS _bcid_python_files)
    configure_file(bcid/${_py} ${_pkg}/${_py} COPYONLY)
endforeach()

install(TARGETS _bcid LIBRARY DESTINATION ${BCID_PYTHON_INSTALL_DIR}/bcid)
list(TRANSFORM _bcid_python_files PREPEND bcid/)
install(FILES ${_bcid_python_files} DESTINATION ${BCID_PYTHON_INSTALL_DIR}/bcid)

# pytest on the package (Debian python3-pytest), with the module of this build.
if(BCID_BUILD_TESTS)
    add_test(NAME python.pytest
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
                     --source ${PROJECT_SOURCE_DIR})
    set_tests_properties(python.pytest PROPERTIES TIMEOUT 600
                         ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;OMP_THREAD_LIMIT=1;BCID_CLI=$<TARGET_FILE:bcid_cli>")
endif()
