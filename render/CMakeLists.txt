# render: OSMesa off-screen voxel / point renderer, image panels, animations, VTK export, HTML report.
# Links only libOSMesa for OpenGL (no libGL, no X).
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(WEBPMUX REQUIRED IMPORTED_TARGET libwebpmux libwebp)
# .vti export: VTK's own XML image-data writer (data model and IO only: nothing that opens a display).
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
file(GLOB HOCC_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# Sources that read a hocc dataset need hocc_data; they are built only when it exists.
set(HOCC_RENDER_DATA_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/dataset_views.cpp ${CMAKE_CURRENT_SOURCE_DIR}/report_dataset.cpp)
if(NOT TARGET hocc_data)
  list(REMOVE_ITEM HOCC_RENDER_SOURCES ${HOCC_RENDER_DATA_SOURCES})
endif()
# The report's difference tables need hocc_metrics (metrics/compare.h).
if(NOT TARGET hocc_metrics)
  list(REMOVE_ITEM HOCC_RENDER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/report_differences.cpp)
endif()
# The report page's style and script (render/assets/page/) are compiled in: see embedded_assets.h.
set(HOCC_RENDER_EMBEDDED "")
foreach(file report.css report.js viewer.js leaderboard.js)
  string(MAKE_C_IDENTIFIER ${file} name)  # report.css -> report_css()
  set(gen ${CMAKE_CURRENT_BINARY_DIR}/embedded/${name}.cpp)
  add_custom_command(OUTPUT ${gen}
    COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/assets/page/${file} -DOUT=${gen}
            -DHEADER=render/embedded_assets.h -DNAMESPACE=hocc::render::embedded -DNAME=${name}
            -P ${CMAKE_SOURCE_DIR}/cmake/embed_file.cmake
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/assets/page/${file} ${CMAKE_SOURCE_DIR}/cmake/embed_file.cmake
    COMMENT "embed render/assets/page/${file}" VERBATIM)
  list(APPEND HOCC_RENDER_EMBEDDED ${gen})
endforeach()
add_library(hocc_render ${HOCC_RENDER_SOURCES} ${HOCC_RENDER_EMBEDDED})
target_link_libraries(hocc_render PUBLIC hocc_core PRIVATE PkgConfig::OSMESA PkgConfig::WEBPMUX
  VTK::CommonCore VTK::CommonDataModel VTK::IOXML Threads::Threads)
# The source tree (assets, git commit of the provenance) on the two sources that read it only.
set_source_files_properties(report.cpp report_provenance.cpp PROPERTIES COMPILE_DEFINITIONS HOCC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
if(TARGET hocc_metrics)
  target_link_libraries(hocc_render PRIVATE hocc_metrics)
  target_compile_definitions(hocc_render PRIVATE HOCC_RENDER_HAS_METRICS=1)
endif()
if(TARGET hocc_data)
  target_link_libraries(hocc_render PUBLIC hocc_data)
  target_compile_definitions(hocc_render PUBLIC HOCC_RENDER_HAS_DATA=1)
endif()
