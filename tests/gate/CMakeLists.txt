hocc_add_test(NAME test_gate SOURCES test_gate.cpp LIBS hocc_gate)
