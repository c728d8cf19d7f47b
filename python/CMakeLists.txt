# The Python module `smurf`: the C++ extension smurf._smurf (pybind11) and the package
# around it (python/smurf/*.py), laid out in ${PROJECT_BINARY_DIR}/python so that the build
# tree is importable (PYTHONPATH=build/python), installed into the Debian layout
# lib/python3/dist-packages/smurf.
set(SMURF_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/smurf)

# NO_EXTRAS: no link-time optimisation (a slow serial link on 2 cores for no measured gain).
pybind11_add_module(smurf_python MODULE NO_EXTRAS src/module.cpp src/arrays.cpp src/queries.cpp src/surfaces.cpp src/drawing.cpp)
target_link_libraries(smurf_python PRIVATE smurf::smurf)
target_compile_options(smurf_python PRIVATE ${SMURF_WARNINGS})
set_target_properties(smurf_python PROPERTIES
  OUTPUT_NAME _smurf
  LIBRARY_OUTPUT_DIRECTORY ${SMURF_PYTHON_PACKAGE_DIR}
  INSTALL_RPATH "$ORIGIN/../../..")  # lib/python3/dist-packages/smurf -> lib

set(smurf_python_files smurf/__init__.py)
foreach(f ${smurf_python_files})
  configure_file(${f} ${PROJECT_BINARY_DIR}/python/${f} COPYONLY)
endforeach()

set(SMURF_PYTHON_INSTALL_DIR lib/python3/dist-packages/smurf CACHE STRING
    "Where cmake --install puts the Python package, under the prefix")
install(TARGETS smurf_python LIBRARY DESTINATION ${SMURF_PYTHON_INSTALL_DIR})
install(FILES ${smurf_python_files} DESTINATION ${SMURF_PYTHON_INSTALL_DIR})
