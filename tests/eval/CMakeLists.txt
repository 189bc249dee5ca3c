# CLI tests: they run the built `hocc` binary as a user would.
file(GLOB HOCC_EVAL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
hocc_add_test(NAME test_cli SOURCES ${HOCC_EVAL_TESTS} LIBS hocc_data RUNS_CLI)
