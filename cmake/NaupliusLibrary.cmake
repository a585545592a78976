# How nauplius' libraries are declared, exported and installed.
#
# Headers are included as "nauplius/<module>/<file>.h". In the build tree a symbolic link
# <build>/include/nauplius -> <source root> makes that spelling resolve to the sources; the
# install step copies the headers to <prefix>/include/nauplius/<module>/.
set(NAUPLIUS_INCLUDE_ROOT ${CMAKE_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${NAUPLIUS_INCLUDE_ROOT})
if(NOT EXISTS ${NAUPLIUS_INCLUDE_ROOT}/nauplius)
  file(CREATE_LINK ${CMAKE_SOURCE_DIR} ${NAUPLIUS_INCLUDE_ROOT}/nauplius SYMBOLIC)
endif()

# nauplius_library(<name> SOURCES <files...> [PUBLIC <targets...>] [PRIVATE <targets...>])
# declares the static library nauplius_<name>, exported as nauplius::<name>.
function(nauplius_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(nauplius_${name} STATIC ${ARG_SOURCES})
  add_library(nauplius::${name} ALIAS nauplius_${name})
  set_target_properties(nauplius_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(nauplius_${name} PUBLIC
    $<BUILD_INTERFACE:${NAUPLIUS_INCLUDE_ROOT}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(nauplius_${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
  set_property(GLOBAL APPEND PROPERTY NAUPLIUS_LIBRARIES nauplius_${name})
endfunction()

# Installs every library, the public headers and naupliusConfig.cmake (find_package(nauplius)
# then provides nauplius::<name> for each library and nauplius::nauplius for all of them).
function(nauplius_install_package)
  get_property(libraries GLOBAL PROPERTY NAUPLIUS_LIBRARIES)
  add_library(nauplius_all INTERFACE)
  add_library(nauplius::nauplius ALIAS nauplius_all)
  set_target_properties(nauplius_all PROPERTIES EXPORT_NAME nauplius)
  target_link_libraries(nauplius_all INTERFACE ${libraries})
  install(TARGETS ${libraries} nauplius_all EXPORT naupliusTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  foreach(module core hamiltonian shooting abnormal)
    install(DIRECTORY ${CMAKE_SOURCE_DIR}/${module}
            DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/nauplius
            FILES_MATCHING PATTERN "*.h" PATTERN "*_internal.h" EXCLUDE)
  endforeach()
  set(config_dir ${CMAKE_INSTALL_LIBDIR}/cmake/nauplius)
  install(EXPORT naupliusTargets NAMESPACE nauplius:: DESTINATION ${config_dir})
  include(CMakePackageConfigHelpers)
  configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/naupliusConfig.cmake.in
    ${CMAKE_BINARY_DIR}/naupliusConfig.cmake INSTALL_DESTINATION ${config_dir})
  write_basic_package_version_file(${CMAKE_BINARY_DIR}/naupliusConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_BINARY_DIR}/naupliusConfig.cmake
                ${CMAKE_BINARY_DIR}/naupliusConfigVersion.cmake
          DESTINATION ${config_dir})
endfunction()
