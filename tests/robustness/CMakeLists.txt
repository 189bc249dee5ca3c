# The bad-input catalogue (docs/ROBUSTNESS.md): runs the built `hocc` binary on each bad input.
hocc_add_test(NAME test_robustness SOURCES test_catalogue.cpp LIBS hocc_data hocc_sim hocc_render RUNS_CLI)
# The readers of user files fuzzed in process (test_fuzz.cpp): no binary needed, so that the
# sanitizer build of scripts/test.sh runs it too.
hocc_add_test(NAME test_fuzz SOURCES test_fuzz.cpp LIBS hocc_data hocc_sim hocc_render)
