# libFuzzer targets, one per reader of user files (fuzz_reader.cpp; cmake --preset fuzz, run by
# bench/robustness/fuzz.sh). The libraries are built with -fsanitize=fuzzer-no-link (top level).
foreach(reader labels_npz lidar_pcd data_config dataset_yaml clip_json report_manifest)
  add_executable(fuzz_${reader} fuzz_reader.cpp)
  target_compile_definitions(fuzz_${reader} PRIVATE HOCC_FUZZ_READER="${reader}")
  target_link_libraries(fuzz_${reader} PRIVATE hocc_data hocc_sim hocc_render hocc_test_paths)
  target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer)
endforeach()
