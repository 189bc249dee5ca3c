# hocc_add_test(NAME name SOURCES a.cpp ... LIBS lib ... [RUNS_CLI])
# RUNS_CLI: the tests run the built `hocc` binary (test::hocc_exe()), which is built first.
# One GoogleTest executable per module; tests are discovered so ctest lists every case.
function(hocc_add_test)
  cmake_parse_arguments(T "RUNS_CLI" "NAME" "SOURCES;LIBS" ${ARGN})
  if(HOCC_TESTS AND NOT T_NAME IN_LIST HOCC_TESTS)
    return()  # a build of some suites only (the sanitizer build of scripts/test.sh)
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  # hocc_test_paths: tests/common/ (shared fixtures) and the paths of tests/common/paths.h
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} hocc_test_paths GTest::gtest_main GTest::gmock)
  if(T_RUNS_CLI)
    add_dependencies(${T_NAME} hocc)
  endif()
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()
