# Simulation port: the firmware application driven by the host simulator (SIL).
# Populated by the SIL work; nothing to build until then.
file(GLOB _sim_port_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
if(_sim_port_srcs AND TARGET rov_app)
  add_library(rov_port_sim STATIC ${_sim_port_srcs})
  target_include_directories(rov_port_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(rov_port_sim PUBLIC rov_app)
  set_target_properties(rov_port_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)
  rov_warnings(rov_port_sim)
endif()
