# STM32F405 port (Cortex-M4F): startup, linker script, board support, the firmware image.
enable_language(ASM)
file(GLOB _bsp_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_executable(rov_fw ${_bsp_srcs})
set_target_properties(rov_fw PROPERTIES SUFFIX ".elf" RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
set(_core_libs rov_math rov_param)
foreach(m control nav proto app)
  if(TARGET rov_${m})
    list(APPEND _core_libs rov_${m})
  endif()
endforeach()
target_link_libraries(rov_fw PRIVATE ${_core_libs})
rov_warnings(rov_fw)
target_link_options(rov_fw PRIVATE
  -T${CMAKE_CURRENT_SOURCE_DIR}/stm32f405.ld -nostartfiles --specs=nano.specs --specs=nosys.specs
  -Wl,-Map=${CMAKE_BINARY_DIR}/rov_fw.map -Wl,--print-memory-usage)
target_link_libraries(rov_fw PRIVATE m)
set_target_properties(rov_fw PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stm32f405.ld)
add_custom_command(TARGET rov_fw POST_BUILD
  COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:rov_fw> ${CMAKE_BINARY_DIR}/rov_fw.bin
  COMMAND ${CMAKE_OBJCOPY} -O ihex $<TARGET_FILE:rov_fw> ${CMAKE_BINARY_DIR}/rov_fw.hex
  COMMENT "rov_fw.bin, rov_fw.hex")
