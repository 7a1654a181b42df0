# cmake --install: message types (C++ headers in lcm-gen's layout, .lcm files, Python types
# from lcm-gen --python), the libraries (common + the control-law libraries) with a CMake
# package (find_package(motionstack): motionstack::common, motionstack::lcmtypes, ...) and
# a pkg-config file, the executables, launch and robot files.
# Components: `dev` (types, libraries, package files) and `runtime` (executables, launch
# files); `cmake --install build --component dev` is what another project needs to build.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(MS_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/motionstack)
set(MS_SHARE_DIR ${CMAKE_INSTALL_DATADIR}/motionstack)
set(MS_PYTHON_DIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages)

# --- message types -------------------------------------------------------------------
install(DIRECTORY ${CMAKE_BINARY_DIR}/lcmtypes/include/motionstack
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev FILES_MATCHING PATTERN "*.hpp")
install(FILES ${MS_LCM_FILES} DESTINATION ${MS_SHARE_DIR}/lcmtypes COMPONENT dev)
set(MS_PY_OUT ${CMAKE_BINARY_DIR}/lcmtypes/python)
set(MS_PY_FILES)
foreach(f ${MS_LCM_FILES})
  get_filename_component(n ${f} NAME_WE)
  list(APPEND MS_PY_FILES ${MS_PY_OUT}/motionstack/${n}.py)
endforeach()
add_custom_command(
  OUTPUT ${MS_PY_FILES} ${MS_PY_OUT}/motionstack/__init__.py
  COMMAND ${CMAKE_COMMAND} -E make_directory ${MS_PY_OUT}
  COMMAND ${LCM_GEN} --python --ppath ${MS_PY_OUT} ${MS_LCM_FILES}
  DEPENDS ${MS_LCM_FILES}
  COMMENT "lcm-gen: Python types for motionstack messages"
  VERBATIM)
add_custom_target(ms_lcmtypes_python ALL DEPENDS ${MS_PY_FILES})
install(DIRECTORY ${MS_PY_OUT}/motionstack DESTINATION ${MS_PYTHON_DIR} COMPONENT dev
        FILES_MATCHING PATTERN "*.py")

# Java: a jar of the types (lcm-gen --java, javac against Debian's lcm.jar, liblcm-java),
# installed as share/java/motionstack.jar (the Debian place for jars). Built when a JDK and
# lcm.jar are there (tools/setup-deps.sh installs both); skipped with a line otherwise.
find_package(Java 1.8 COMPONENTS Development QUIET)
find_file(MS_LCM_JAR lcm.jar PATHS /usr/share/java /usr/local/share/java NO_DEFAULT_PATH)
set(MS_JAVA_JAR "")
if(Java_JAVAC_EXECUTABLE AND Java_JAR_EXECUTABLE AND MS_LCM_JAR)
  set(MS_JAVA_OUT ${CMAKE_BINARY_DIR}/lcmtypes/java)
  set(MS_JAVA_JAR ${CMAKE_BINARY_DIR}/lcmtypes/motionstack.jar)
  set(MS_JAVA_FILES)
  foreach(f ${MS_LCM_FILES})
    get_filename_component(n ${f} NAME_WE)
    list(APPEND MS_JAVA_FILES ${MS_JAVA_OUT}/src/motionstack/${n}.java)
  endforeach()
  add_custom_command(
    OUTPUT ${MS_JAVA_JAR}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${MS_JAVA_OUT}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${MS_JAVA_OUT}/src ${MS_JAVA_OUT}/classes
    COMMAND ${LCM_GEN} --java --jpath ${MS_JAVA_OUT}/src ${MS_LCM_FILES}
    COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -encoding UTF-8 -cp ${MS_LCM_JAR}
            -d ${MS_JAVA_OUT}/classes ${MS_JAVA_FILES}
    COMMAND ${Java_JAR_EXECUTABLE} cf ${MS_JAVA_JAR} -C ${MS_JAVA_OUT}/classes .
    DEPENDS ${MS_LCM_FILES}
    COMMENT "lcm-gen --java + javac: motionstack.jar"
    VERBATIM)
  add_custom_target(ms_lcmtypes_java ALL DEPENDS ${MS_JAVA_JAR})
  install(FILES ${MS_JAVA_JAR} DESTINATION ${CMAKE_INSTALL_DATADIR}/java COMPONENT dev)
else()
  message(STATUS "motionstack.jar not built: needs javac, jar (default-jdk-headless) and "
                 "/usr/share/java/lcm.jar (liblcm-java)")
endif()

# --- libraries -----------------------------------------------------------------------
# Their include directories become build-tree-only, and the installed headers are found
# under the prefix (common's ms/*.h in include/, a law library's headers in
# include/motionstack/<name>/ so that its own #include "x.h" style keeps working).
set(MS_EXPORTED)
function(ms_export target export_name)
  if(NOT TARGET ${target})
    return()
  endif()
  get_target_property(type ${target} TYPE)
  get_target_property(dir ${target} SOURCE_DIR)
  get_target_property(incs ${target} INTERFACE_INCLUDE_DIRECTORIES)
  set(new)
  if(incs)
    foreach(i ${incs})
      list(APPEND new "$<BUILD_INTERFACE:${i}>")
    endforeach()
  endif()
  if(EXISTS ${dir}/include)
    install(DIRECTORY ${dir}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev
            FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")
  endif()
  list(APPEND new "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
  file(GLOB hdrs ${dir}/*.h ${dir}/*.hpp)
  if(hdrs)
    install(FILES ${hdrs} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/motionstack/${export_name}
            COMPONENT dev)
    list(APPEND new "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/motionstack/${export_name}>")
  endif()
  set_property(TARGET ${target} PROPERTY INTERFACE_INCLUDE_DIRECTORIES "${new}")
  set_property(TARGET ${target} PROPERTY EXPORT_NAME ${export_name})
  set(MS_EXPORTED ${MS_EXPORTED} ${target} PARENT_SCOPE)
endfunction()
# lcmtypes: its generated headers are installed above.
set_property(TARGET ms_lcmtypes PROPERTY INTERFACE_INCLUDE_DIRECTORIES
             "$<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/lcmtypes/include>"
             "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
set_property(TARGET ms_lcmtypes PROPERTY EXPORT_NAME lcmtypes)
set(MS_EXPORTED ms_lcmtypes)
ms_export(ms_common common)
ms_export(ms_avoidance avoidance)
ms_export(ms_posture posture)
ms_export(ms_intercept intercept)
ms_export(ms_ball_estimator ball_estimator)
ms_export(ms_adaptive_nav adaptive_nav)
ms_export(ms_arbiter arbiter)
ms_export(ms_cart cart)
ms_export(ms_o2a o2a)
ms_export(ms_vision vision)
ms_export(ms_range_fusion range_fusion)
install(TARGETS ${MS_EXPORTED} EXPORT motionstackTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT motionstackTargets NAMESPACE motionstack:: DESTINATION ${MS_CMAKE_DIR}
        COMPONENT dev)
set(MS_JAVA_DIR ${CMAKE_INSTALL_DATADIR}/java)
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/motionstackConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/motionstackConfig.cmake
                              INSTALL_DESTINATION ${MS_CMAKE_DIR}
                              PATH_VARS MS_SHARE_DIR MS_PYTHON_DIR MS_JAVA_DIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/motionstackConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/motionstackConfig.cmake
              ${CMAKE_BINARY_DIR}/motionstackConfigVersion.cmake
        DESTINATION ${MS_CMAKE_DIR} COMPONENT dev)
configure_file(${CMAKE_SOURCE_DIR}/cmake/motionstack.pc.in ${CMAKE_BINARY_DIR}/motionstack.pc
               @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/motionstack.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT dev)

# --- executables, launch and robot files -------------------------------------------------
# Every ms-* executable except the test helpers (ms-test-*); OPTIONAL: a partial build
# installs what it has.
function(ms_collect_executables dir out)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  set(res)
  foreach(t ${targets})
    get_target_property(type ${t} TYPE)
    if(type STREQUAL "EXECUTABLE" AND t MATCHES "^ms-" AND NOT t MATCHES "^ms-test-")
      list(APPEND res ${t})
    endif()
  endforeach()
  foreach(s ${subdirs})
    ms_collect_executables(${s} sub)
    list(APPEND res ${sub})
  endforeach()
  set(${out} ${res} PARENT_SCOPE)
endfunction()
ms_collect_executables(${CMAKE_SOURCE_DIR} MS_EXECUTABLES)
foreach(exe ${MS_EXECUTABLES})
  install(PROGRAMS $<TARGET_FILE:${exe}> DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime
          OPTIONAL)
endforeach()
if(EXISTS ${CMAKE_SOURCE_DIR}/tools/launch)
  install(DIRECTORY ${CMAKE_SOURCE_DIR}/tools/launch/ DESTINATION ${MS_SHARE_DIR}/launch
          COMPONENT runtime FILES_MATCHING PATTERN "*.yaml" PATTERN "*.md")
endif()
if(EXISTS ${CMAKE_SOURCE_DIR}/robots)
  install(DIRECTORY ${CMAKE_SOURCE_DIR}/robots/ DESTINATION ${MS_SHARE_DIR}/robots
          COMPONENT runtime)
endif()
install(DIRECTORY ${CMAKE_SOURCE_DIR}/sim/scenarios/ DESTINATION ${MS_SHARE_DIR}/scenarios
        COMPONENT runtime FILES_MATCHING PATTERN "*.yaml")
# Driver parameter files, at the same relative place as in the tree: the hardware launch
# files name them as ${share_dir}/modules/drivers/<driver>/params/<file> (${share_dir} is
# PREFIX/share/motionstack for an installed ms-launch, the source tree for a built one).
file(GLOB MS_DRIVER_PARAMS LIST_DIRECTORIES true ${CMAKE_SOURCE_DIR}/modules/drivers/*/params)
foreach(d ${MS_DRIVER_PARAMS})
  file(RELATIVE_PATH rel ${CMAKE_SOURCE_DIR} ${d})
  install(DIRECTORY ${d}/ DESTINATION ${MS_SHARE_DIR}/${rel} COMPONENT runtime)
endforeach()
