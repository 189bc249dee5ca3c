# baselines: the comparison networks of the report (BEVDet4D-style, BEVFusion-style, FB-OCC-style), built from the models/
# blocks behind the same OccupancyModel interface. register_baselines() adds them to the registry.
if(NOT TARGET hocc_models)
  return()
endif()
add_library(hocc_baselines baselines.cpp bevdet.cpp bevfusion.cpp depth_net.cpp fbocc.cpp lss.cpp references.cpp voxel3d.cpp)
target_link_libraries(hocc_baselines PUBLIC hocc_models)
target_precompile_headers(hocc_baselines REUSE_FROM hocc_models)
