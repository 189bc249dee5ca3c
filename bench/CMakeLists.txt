# One Google Benchmark executable per module: bench/<module>/*.cpp -> bench_<module>.
foreach(mod core data sim annotate rig metrics render models baselines runner)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${mod}/*.cpp)
  if(srcs AND TARGET hocc_${mod})
    add_executable(bench_${mod} ${srcs})
    target_link_libraries(bench_${mod} PRIVATE hocc_${mod} hocc_test_paths benchmark::benchmark_main)
    set_target_properties(bench_${mod} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  endif()
endforeach()
