maskfarm_library(maskfarm_aggregator
  aggregation_options.cc
  r_matrix.cc
  normalized_r.cc
  candidates.cc
  selection.cc)
target_link_libraries(maskfarm_aggregator PUBLIC maskfarm_core Eigen3::Eigen PRIVATE TBB::tbb)
