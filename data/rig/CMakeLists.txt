# data/rig: sensor coverage of a rig on the humanoid's body (hocc rig-coverage, docs/RIG.md).
file(GLOB HOCC_RIG_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(hocc_rig ${HOCC_RIG_SOURCES})
target_include_directories(hocc_rig PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(hocc_rig PUBLIC hocc_sim nlohmann_json::nlohmann_json Threads::Threads)
