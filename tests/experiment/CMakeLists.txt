# Experiment planning and the local executor, called directly (fake stages: no training, fast).
file(GLOB HOCC_EXPERIMENT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
hocc_add_test(NAME test_experiment SOURCES ${HOCC_EXPERIMENT_TESTS} LIBS hocc_experiment)
