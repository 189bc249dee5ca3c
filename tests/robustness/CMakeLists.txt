# The bad-input catalogue (docs/ROBUSTNESS.md): runs the built `hocc` binary on each bad input;
# the readers of user files fuzzed in process (test_fuzz.cpp).
file(GLOB HOCC_ROBUSTNESS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
hocc_add_test(NAME test_robustness SOURCES ${HOCC_ROBUSTNESS_TESTS} LIBS hocc_data hocc_sim hocc_render)
add_dependencies(test_robustness hocc)
target_compile_definitions(test_robustness PRIVATE HOCC_EXE="$<TARGET_FILE:hocc>")
