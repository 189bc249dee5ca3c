# core: grid spec, class sets, camera models, rig, transforms, npz IO, config loading, errors.
file(GLOB HOCC_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(hocc_core ${HOCC_CORE_SOURCES})
target_include_directories(hocc_core PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(hocc_core PRIVATE HOCC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(hocc_core PUBLIC Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json
  ${OpenCV_LIBS} PRIVATE PkgConfig::LIBZIP)
target_include_directories(hocc_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
