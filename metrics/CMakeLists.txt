# metrics: mIoU (confusion matrix), exact ray casting, RayIoU / RayPQ / AVE, presets, evaluation.
# Depends on hocc_core only (metrics never include data/ or sim/).
file(GLOB HOCC_METRICS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(hocc_metrics ${HOCC_METRICS_SOURCES})
target_include_directories(hocc_metrics PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(hocc_metrics PUBLIC hocc_core nlohmann_json::nlohmann_json Threads::Threads)
