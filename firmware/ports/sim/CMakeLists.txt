# Simulation port: the firmware application fed by the host simulator's sensors (SIL).
if(TARGET rov_app)
  add_library(rov_port_sim STATIC sim_port.c)
  target_include_directories(rov_port_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  # rovplant_static is defined later (host_sim/); CMake resolves the name at generate time.
  target_link_libraries(rov_port_sim PUBLIC rov_app rovplant_static)
  set_target_properties(rov_port_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)
  rov_warnings(rov_port_sim)
endif()
