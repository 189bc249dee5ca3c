# One test executable per module; each module's tests live in tests/<module>/.
file(GLOB HOCC_CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
hocc_add_test(NAME test_core SOURCES ${HOCC_CORE_TESTS} LIBS hocc_core)
foreach(mod ${HOCC_MODULES})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${mod}/CMakeLists.txt)
    add_subdirectory(${mod})
  endif()
endforeach()
