# The Python module: partix/ (this folder's package) plus the compiled
# _partix extension, assembled in ${PROJECT_BINARY_DIR}/python so that
# PYTHONPATH=build/python imports it from the build tree.
pybind11_add_module(_partix NO_EXTRAS module.cpp simulation.cpp particles.cpp callback_force.cpp scene_dict.cpp)
target_link_libraries(_partix PRIVATE partix_scene tomlplusplus::tomlplusplus partix_flags)
set(_partix_package ${PROJECT_BINARY_DIR}/python/partix)
set_target_properties(_partix PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${_partix_package})
# The pure-Python half, copied next to the extension at every build.
set(_partix_py ${CMAKE_CURRENT_SOURCE_DIR}/partix/__init__.py)
add_custom_command(OUTPUT ${_partix_package}/__init__.py
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${_partix_py} ${_partix_package}/__init__.py
  DEPENDS ${_partix_py} VERBATIM)
add_custom_target(partix_python_files ALL DEPENDS ${_partix_package}/__init__.py)
add_dependencies(_partix partix_python_files)

# Debian's python3 looks in <prefix>/lib/python3.X/dist-packages for
# /usr/local; override for another interpreter or prefix.
set(PARTIX_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where cmake --install puts the partix Python package (relative to the prefix)")
install(TARGETS _partix LIBRARY DESTINATION ${PARTIX_PYTHON_INSTALL_DIR}/partix)
install(FILES ${_partix_py} DESTINATION ${PARTIX_PYTHON_INSTALL_DIR}/partix)
