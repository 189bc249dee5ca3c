# render: OSMesa off-screen voxel / point renderer, image panels, animations, VTK export, HTML report.
# Links only libOSMesa for OpenGL (no libGL, no X): see ../shared/spec/platform.md.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(WEBPMUX REQUIRED IMPORTED_TARGET libwebpmux libwebp)
file(GLOB HOCC_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# Sources that read a hocc dataset need hocc_data; they are built only when it exists.
set(HOCC_RENDER_DATA_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/dataset_views.cpp)
if(NOT TARGET hocc_data)
  list(REMOVE_ITEM HOCC_RENDER_SOURCES ${HOCC_RENDER_DATA_SOURCES})
endif()
add_library(hocc_render ${HOCC_RENDER_SOURCES})
target_link_libraries(hocc_render PUBLIC hocc_core PRIVATE PkgConfig::OSMESA PkgConfig::WEBPMUX Threads::Threads)
target_compile_definitions(hocc_render PRIVATE HOCC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
if(TARGET hocc_data)
  target_link_libraries(hocc_render PUBLIC hocc_data)
  target_compile_definitions(hocc_render PUBLIC HOCC_RENDER_HAS_DATA=1)
endif()
