# CLI tests: they run the built `hocc` binary as a user would.
file(GLOB HOCC_EVAL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
hocc_add_test(NAME test_cli SOURCES ${HOCC_EVAL_TESTS} LIBS hocc_data)
add_dependencies(test_cli hocc)
target_compile_definitions(test_cli PRIVATE HOCC_EXE="$<TARGET_FILE:hocc>")
