# core: grid spec, class sets, camera models, rig, transforms, npz IO, config loading, errors.
file(GLOB HOCC_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(hocc_core ${HOCC_CORE_SOURCES})
target_include_directories(hocc_core PUBLIC ${CMAKE_SOURCE_DIR})
# The source tree's configs/ is where config_dir() finds the shipped configs unless HOCC_CONFIG_DIR
# names another folder; the path is given to one source only, so the others compile the same in
# any checkout (and a clone elsewhere is served from the compiler cache).
set_source_files_properties(classset.cpp PROPERTIES COMPILE_DEFINITIONS HOCC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(hocc_core PUBLIC Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json
  ${OpenCV_LIBS} PRIVATE PkgConfig::LIBZIP)
target_include_directories(hocc_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# The build's identity (core/build_info.h): regenerated at every build, rewritten only on change.
set(HOCC_BUILD_INFO_HEADER ${CMAKE_BINARY_DIR}/generated/hocc_build_info.h)
add_custom_target(hocc_build_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${HOCC_BUILD_INFO_HEADER} -P ${CMAKE_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${HOCC_BUILD_INFO_HEADER}
  COMMENT "build info" VERBATIM)
add_dependencies(hocc_core hocc_build_info)
target_include_directories(hocc_core PRIVATE ${CMAKE_BINARY_DIR}/generated)
