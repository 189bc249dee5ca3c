# eval: the `hocc` CLI (one cmd_*.cpp per subcommand), runners and orchestration.
# Command files link the libraries of the pieces they drive; add them to HOCC_EVAL_LIBS.
file(GLOB HOCC_CMD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(hocc main.cpp ${HOCC_CMD_SOURCES})
set(HOCC_EVAL_LIBS hocc_core)
foreach(lib hocc_data hocc_sim hocc_annotate hocc_metrics hocc_render hocc_models hocc_baselines)
  if(TARGET ${lib})
    list(APPEND HOCC_EVAL_LIBS ${lib})
  endif()
endforeach()
target_link_libraries(hocc PRIVATE ${HOCC_EVAL_LIBS} CLI11::CLI11)
set_target_properties(hocc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
