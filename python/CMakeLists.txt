# The Python package screwdem, laid out in the build tree as <build>/python/screwdem/ (the C++
# extension _core plus the pure-Python part), so that
#   PYTHONPATH=<build>/python /usr/bin/python3 -c 'import screwdem'
# works without installing; `cmake --install` puts the same package under
# <prefix>/lib/python3/dist-packages/screwdem (docs/library.md).
# NO_EXTRAS: no link-time optimisation or stripping (the static libraries are not LTO objects).
pybind11_add_module(screwdem_python MODULE NO_EXTRAS module.cpp bindings_sim.cpp bindings_theory.cpp)
target_link_libraries(screwdem_python PRIVATE screwdem_sim screwdem_theory)
target_compile_definitions(screwdem_python PRIVATE SCREWDEM_VERSION="${PROJECT_VERSION}")
set(package_dir ${PROJECT_BINARY_DIR}/python/screwdem)
set_target_properties(screwdem_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${package_dir})

file(GLOB py_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/screwdem/*.py)
set(py_outputs)
foreach(src IN LISTS py_sources)
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${package_dir}/${name} COMMAND ${CMAKE_COMMAND} -E copy ${src} ${package_dir}/${name}
                     DEPENDS ${src} COMMENT "python/screwdem/${name}")
  list(APPEND py_outputs ${package_dir}/${name})
endforeach()
add_custom_target(screwdem_python_sources ALL DEPENDS ${py_outputs})
add_dependencies(screwdem_python screwdem_python_sources)

set(SCREWDEM_INSTALL_PYTHONDIR lib/python3/dist-packages CACHE STRING
    "Where the Python package is installed, relative to the prefix (Debian's layout)")
install(TARGETS screwdem_python LIBRARY DESTINATION ${SCREWDEM_INSTALL_PYTHONDIR}/screwdem)
install(FILES ${py_sources} DESTINATION ${SCREWDEM_INSTALL_PYTHONDIR}/screwdem)

if(SCREWDEM_BUILD_TESTS)
  # pytest (python3-pytest) on python/tests, against this build's package and binary.
  add_test(NAME python_pytest
           COMMAND ${PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_pytest PROPERTIES LABELS unit
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SCREWDEM_SOURCE_DIR=${PROJECT_SOURCE_DIR};SCREWDEM_BINARY_DIR=${PROJECT_BINARY_DIR};SCREWDEM_BINARY=$<TARGET_FILE:screwdem>")
endif()
