# hocc_gate: the regression gate of `hocc gate` and the `gate` stage of `hocc run` (docs/GATES.md).
add_library(hocc_gate gate.cpp)
target_link_libraries(hocc_gate PUBLIC hocc_core nlohmann_json::nlohmann_json)
