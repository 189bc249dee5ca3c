# hocc_runner: the training and inference runners of `hocc train`, `hocc predict` and
# `hocc model-info` (docs/TRAINING.md). runner.h is torch-free; the torch code is in frames.cpp,
# train.cpp, predict.cpp and their helpers only.
add_library(hocc_runner schedule.cpp frames.cpp train.cpp predict.cpp val_eval.cpp ema.cpp init_from.cpp run_model.cpp)
target_link_libraries(hocc_runner PUBLIC hocc_evaluate hocc_baselines hocc_models hocc_data hocc_core nlohmann_json::nlohmann_json)
# The hocc CLI registers train / predict / model-info only when this library is built.
target_compile_definitions(hocc_runner PUBLIC HOCC_HAVE_RUNNER=1)
