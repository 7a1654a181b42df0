# Generates C++ headers for every *.lcm into the build tree (regenerated when a .lcm
# changes) and exposes them as the target ms::lcmtypes.
file(GLOB MS_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(MS_LCM_OUT ${CMAKE_CURRENT_BINARY_DIR}/include)
set(MS_LCM_HEADERS)
foreach(f ${MS_LCM_FILES})
  get_filename_component(n ${f} NAME_WE)
  list(APPEND MS_LCM_HEADERS ${MS_LCM_OUT}/motionstack/${n}.hpp)
endforeach()
add_custom_command(
  OUTPUT ${MS_LCM_HEADERS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${MS_LCM_OUT}
  COMMAND ${LCM_GEN} --cpp --cpp-std c++11 --cpp-hpath ${MS_LCM_OUT} ${MS_LCM_FILES}
  COMMAND ${CMAKE_COMMAND} -DDIR=${MS_LCM_OUT}/motionstack -P ${CMAKE_CURRENT_SOURCE_DIR}/harden_decode.cmake
  DEPENDS ${MS_LCM_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/harden_decode.cmake
  COMMENT "lcm-gen: C++ headers for motionstack message types"
  VERBATIM)
add_custom_target(ms_lcmtypes_gen DEPENDS ${MS_LCM_HEADERS})
add_library(ms_lcmtypes INTERFACE)
add_dependencies(ms_lcmtypes ms_lcmtypes_gen)
target_include_directories(ms_lcmtypes SYSTEM INTERFACE ${MS_LCM_OUT})
target_link_libraries(ms_lcmtypes INTERFACE lcm::lcm)
add_library(ms::lcmtypes ALIAS ms_lcmtypes)
set(MS_LCM_FILES ${MS_LCM_FILES} PARENT_SCOPE)
