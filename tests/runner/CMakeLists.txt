# Training / inference runner tests (tiny shapes; the whole suite runs in well under 3 minutes).
if(NOT TARGET hocc_runner)
  return()
endif()
file(GLOB HOCC_RUNNER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
hocc_add_test(NAME test_runner SOURCES ${HOCC_RUNNER_TESTS} LIBS hocc_runner hocc_sim)
