# hocc_evaluate: predictions on disk or in memory scored against a dataset's ground truth (frame
# discovery, masks, ray origins from poses), for `hocc eval` and the training runner.
add_library(hocc_evaluate evaluate.cpp)
target_link_libraries(hocc_evaluate PUBLIC hocc_metrics hocc_data hocc_core nlohmann_json::nlohmann_json)
