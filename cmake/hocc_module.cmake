# hocc_add_test(NAME name SOURCES a.cpp ... LIBS lib ... [RUNS_CLI])
# RUNS_CLI: the tests run the built `hocc` binary (HOCC_EXE), which is built first.
# One GoogleTest executable per module; tests are discovered so ctest lists every case.
function(hocc_add_test)
  cmake_parse_arguments(T "RUNS_CLI" "NAME" "SOURCES;LIBS" ${ARGN})
  if(HOCC_TESTS AND NOT T_NAME IN_LIST HOCC_TESTS)
    return()  # a build of some suites only (the sanitizer build of scripts/test.sh)
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest_main GTest::gmock)
  target_include_directories(${T_NAME} PRIVATE ${CMAKE_SOURCE_DIR}/tests)  # tests/common/, shared fixtures
  target_compile_definitions(${T_NAME} PRIVATE
    HOCC_REFERENCE_DIR="${HOCC_REFERENCE_DIR}" HOCC_SOURCE_DIR="${HOCC_SOURCE_DIR}"
    HOCC_BINARY_DIR="${CMAKE_BINARY_DIR}")
  if(T_RUNS_CLI)
    add_dependencies(${T_NAME} hocc)
    target_compile_definitions(${T_NAME} PRIVATE HOCC_EXE="$<TARGET_FILE:hocc>")
  endif()
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()
