# hocc_sim: procedural scenes, the humanoid walk and the sensor simulation (Embree).
find_package(embree 3 REQUIRED)
file(GLOB HOCC_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(hocc_sim ${HOCC_SIM_SOURCES})
target_include_directories(hocc_sim PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(hocc_sim PUBLIC hocc_data PRIVATE embree Threads::Threads)
