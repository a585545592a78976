find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_nauplius MODULE nauplius_module.cc)
target_link_libraries(_nauplius PRIVATE nauplius::nauplius)
set(package_dir ${CMAKE_BINARY_DIR}/python/nauplius)
set_target_properties(_nauplius PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})
file(GLOB package_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/nauplius/*.py)
foreach(source ${package_sources})
  get_filename_component(name ${source} NAME)
  configure_file(${source} ${package_dir}/${name} COPYONLY)
endforeach()
# The case files (case="elastica") travel with the package.
file(GLOB case_files CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/examples/*.json)
foreach(case_file ${case_files})
  get_filename_component(name ${case_file} NAME)
  configure_file(${case_file} ${package_dir}/examples/${name} COPYONLY)
endforeach()

# Relative to the prefix: with the default /usr/local this is where Debian's python3 looks
# (/usr/local/lib/python3.X/dist-packages).
set(python_version ${Python_VERSION_MAJOR}.${Python_VERSION_MINOR})
set(default_python_dir lib/python${python_version}/dist-packages)
set(NAUPLIUS_PYTHON_INSTALL_DIR ${default_python_dir} CACHE PATH
    "Where `cmake --install` puts the nauplius Python package")
install(TARGETS _nauplius LIBRARY DESTINATION ${NAUPLIUS_PYTHON_INSTALL_DIR}/nauplius)
install(FILES ${package_sources} DESTINATION ${NAUPLIUS_PYTHON_INSTALL_DIR}/nauplius)
install(FILES ${case_files} DESTINATION ${NAUPLIUS_PYTHON_INSTALL_DIR}/nauplius/examples)

if(NAUPLIUS_BUILD_TESTS)
  # The pytest suite (tests/python), against the module in the build tree and the CLI.
  add_test(NAME python_module
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_SOURCE_DIR}/tests/python)
  set_tests_properties(python_module PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;NAUPLIUS_CLI=$<TARGET_FILE:nauplius>;NAUPLIUS_PYTHON_EXAMPLES=${CMAKE_SOURCE_DIR}/examples/python;MPLBACKEND=Agg"
    TIMEOUT 600)
endif()
