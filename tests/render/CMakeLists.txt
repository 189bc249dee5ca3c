file(GLOB HOCC_RENDER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# The animation test decodes what the encoder wrote with libwebp's own demuxer.
pkg_check_modules(WEBPDEMUX REQUIRED IMPORTED_TARGET libwebpdemux)
# The .vti test reads the file back with VTK's own reader.
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
# The difference-table test scores tiny results with the evaluator (tests/common/scored_results.h).
hocc_add_test(NAME test_render SOURCES ${HOCC_RENDER_TESTS} LIBS hocc_render hocc_metrics PkgConfig::WEBPDEMUX
  VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
