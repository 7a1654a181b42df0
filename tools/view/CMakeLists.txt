# ms-view: the browser viewer (cpp-httplib server, page embedded in the binary).
find_package(CLI11 REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
set(MS_VIEW_PAGE_H ${CMAKE_CURRENT_BINARY_DIR}/page.h)
add_custom_command(
  OUTPUT ${MS_VIEW_PAGE_H}
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/page.html -DOUT=${MS_VIEW_PAGE_H}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/page.html ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  VERBATIM)
add_executable(ms-view view.cpp world.cpp ${MS_VIEW_PAGE_H})
target_include_directories(ms-view PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(ms-view PRIVATE ms_lcmjson ms_scenario_lib ms::common CLI11::CLI11 PkgConfig::HTTPLIB
                      opencv_core opencv_imgproc opencv_imgcodecs)
