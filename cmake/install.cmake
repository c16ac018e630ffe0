# ./hilnet install --prefix DIR: the processes where deploy/systemd/ expects
# them (DIR/lib/hilnet/), the CLI (DIR/bin/hilnet), and the plugin API as a
# CMake package (find_package(hilnet), targets hilnet::controller and
# hilnet::plant_plugin).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS plant_server controller_client RUNTIME DESTINATION lib/hilnet)
install(TARGETS hilnet_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The plugin API: the headers a plugin includes, and ConfigNode's code
# compiled position-independent, for the plugin to link in.
install(FILES controller_client/user_law.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hilnet/controller_client)
install(FILES common/config_node.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hilnet/common)
add_library(hilnet_controller_api INTERFACE)
set_target_properties(hilnet_controller_api PROPERTIES EXPORT_NAME controller)
target_include_directories(hilnet_controller_api INTERFACE
  # <hilnet/controller_client/user_law.h>, which includes "common/config_node.h"
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/hilnet>)
target_link_libraries(hilnet_controller_api INTERFACE hilnet_plugin_support nlohmann_json::nlohmann_json)
target_compile_features(hilnet_controller_api INTERFACE cxx_std_20)

# The plant plugin API: PlantModel and the wire's descriptor types, and
# PlantModel's default integrate() compiled position-independent.
install(FILES plant_server/user_plant.h plant_server/plant_model.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hilnet/plant_server)
install(FILES transport/domain_types.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hilnet/transport)
add_library(hilnet_plant_plugin_api INTERFACE)
set_target_properties(hilnet_plant_plugin_api PROPERTIES EXPORT_NAME plant_plugin)
target_include_directories(hilnet_plant_plugin_api INTERFACE
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/hilnet>)
target_link_libraries(hilnet_plant_plugin_api INTERFACE hilnet_plant_plugin_support nlohmann_json::nlohmann_json)
target_compile_features(hilnet_plant_plugin_api INTERFACE cxx_std_20)

install(TARGETS hilnet_controller_api hilnet_plugin_support hilnet_plant_plugin_api hilnet_plant_plugin_support
        EXPORT hilnetTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT hilnetTargets NAMESPACE hilnet:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hilnet)
configure_package_config_file(cmake/hilnetConfig.cmake.in "${PROJECT_BINARY_DIR}/hilnetConfig.cmake"
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hilnet)
# 0.x: a plugin needs the same minor version (the ABI check refuses the rest at load).
write_basic_package_version_file("${PROJECT_BINARY_DIR}/hilnetConfigVersion.cmake" COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/hilnetConfig.cmake" "${PROJECT_BINARY_DIR}/hilnetConfigVersion.cmake"
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hilnet)
