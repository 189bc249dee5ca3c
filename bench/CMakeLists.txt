# One Google Benchmark executable per module: bench/<module>/*.cpp -> bench_<module>.
foreach(mod core data sim annotate rig metrics render models baselines runner)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${mod}/*.cpp)
  if(srcs AND TARGET hocc_${mod})
    add_executable(bench_${mod} ${srcs})
    target_link_libraries(bench_${mod} PRIVATE hocc_${mod} benchmark::benchmark_main)
    target_compile_definitions(bench_${mod} PRIVATE HOCC_REFERENCE_DIR="${HOCC_REFERENCE_DIR}"
      HOCC_SOURCE_DIR="${HOCC_SOURCE_DIR}")
    set_target_properties(bench_${mod} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  endif()
endforeach()
