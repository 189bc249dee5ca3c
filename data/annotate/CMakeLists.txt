# data/annotate: the ground-truth pipeline (accumulation, stitching, voxelization, visibility masks).
file(GLOB HOCC_ANNOTATE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(hocc_annotate ${HOCC_ANNOTATE_SOURCES})
target_include_directories(hocc_annotate PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(hocc_annotate PUBLIC hocc_data nlohmann_json::nlohmann_json Threads::Threads)
# Fidelity against the true geometry needs the simulator's scene rebuild (data/sim); without it
# `hocc annotate --fidelity` reports that it is unavailable.
if(TARGET hocc_sim)
  target_link_libraries(hocc_annotate PUBLIC hocc_sim)
  target_compile_definitions(hocc_annotate PUBLIC HOCC_ANNOTATE_WITH_SIM=1)
else()
  target_compile_definitions(hocc_annotate PUBLIC HOCC_ANNOTATE_WITH_SIM=0)
endif()
