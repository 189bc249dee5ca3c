# models: libtorch building blocks (image backbone, FPN, PointPillars, camera projection,
# deformable cross-attention, temporal queue, BEV encoder, channel-to-height head, losses) and
# HumanoidOcc. Built only with HOCC_WITH_TORCH (the one folder besides baselines/ that includes torch).
if(NOT HOCC_WITH_TORCH)
  return()
endif()
# GLOBAL: the imported torch targets must be visible to eval/, tests/ and bench/ that link hocc_models.
find_package(Torch REQUIRED GLOBAL)
file(GLOB HOCC_MODELS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(hocc_models ${HOCC_MODELS_SOURCES})
target_link_libraries(hocc_models PUBLIC hocc_core ${TORCH_LIBRARIES} PRIVATE ${CMAKE_DL_LIBS})
# Torch's headers are not -Wextra clean: include them as system headers.
target_include_directories(hocc_models SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
target_compile_options(hocc_models PUBLIC ${TORCH_CXX_FLAGS})
target_precompile_headers(hocc_models PRIVATE <torch/torch.h>)
