# hocc_experiment: the experiments of `hocc run` (docs/EXPERIMENTS.md): the experiment file read
# and planned into cached stages (experiment.h), the executors that run them (executor.h; Slurm
# jobs: slurm.h) and the
# report manifest (manifest.h). Knows the stages only as hocc subcommands: links no pipeline code.
add_library(hocc_experiment experiment.cpp plan.cpp executor.cpp slurm.cpp manifest.cpp)
target_link_libraries(hocc_experiment PUBLIC hocc_core nlohmann_json::nlohmann_json)
