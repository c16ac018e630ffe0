add_library(hilnet_transport STATIC
  data_signal.cc
  governance.cc
  security_files.cc
  fastdds/wire_mapping.cc
  fastdds/fastdds_participant.cc
  fastdds/fastdds_plant_endpoint.cc
  fastdds/fastdds_controller_endpoint.cc
  fastdds/fastdds_operator_endpoint.cc
  fastdds/fastdds_topic_tap.cc
  fastdds/dds_profile.cc
  cyclonedds/wire_mapping.cc
  cyclonedds/cyclonedds_participant.cc
  cyclonedds/cyclonedds_plant_endpoint.cc
  cyclonedds/cyclonedds_controller_endpoint.cc
  cyclonedds/cyclonedds_operator_endpoint.cc
  cyclonedds/cyclonedds_topic_tap.cc)
add_library(hilnet::transport ALIAS hilnet_transport)
target_include_directories(hilnet_transport PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(hilnet_transport PUBLIC hilnet::common PRIVATE hilnet::wire hilnet::wire_cyclonedds OpenSSL::Crypto)
# Cyclone DDS loads its DDS-Security plugins by path; Debian keeps them in a
# directory of the library's package, not on the loader's path.
find_file(HILNET_CYCLONE_SECURITY_AUTH libdds_security_auth.so
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE} /usr/lib PATH_SUFFIXES libddsc0debian . NO_DEFAULT_PATH)
if(HILNET_CYCLONE_SECURITY_AUTH)
  get_filename_component(HILNET_CYCLONE_SECURITY_DIR "${HILNET_CYCLONE_SECURITY_AUTH}" DIRECTORY)
else()
  set(HILNET_CYCLONE_SECURITY_DIR "")
endif()
target_compile_definitions(hilnet_transport PRIVATE
  HILNET_DEFAULT_DDS_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/loopback_profile.xml"
  HILNET_CYCLONE_SECURITY_DIR="${HILNET_CYCLONE_SECURITY_DIR}")
target_compile_features(hilnet_transport PUBLIC cxx_std_20)
target_compile_options(hilnet_transport PRIVATE -Wall -Wextra)

# SocketCAN: the CAN frame layout and bus timing are plain code (tested on
# any host); the socket side needs a kernel with AF_CAN at run time only.
add_library(hilnet_socketcan STATIC
  socketcan/can_bus_timing.cc
  socketcan/can_faults.cc
  socketcan/can_frame_layout.cc
  socketcan/socketcan_transport.cc)
add_library(hilnet::socketcan ALIAS hilnet_socketcan)
target_include_directories(hilnet_socketcan PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(hilnet_socketcan PUBLIC hilnet::common)
target_compile_features(hilnet_socketcan PUBLIC cxx_std_20)
target_compile_options(hilnet_socketcan PRIVATE -Wall -Wextra)
