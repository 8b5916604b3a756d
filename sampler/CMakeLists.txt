maskfarm_library(maskfarm_sampler
  sample_space.cc
  random.cc
  mask_sampler.cc
  temporal_mask.cc)
target_link_libraries(maskfarm_sampler PUBLIC Boost::boost PRIVATE TBB::tbb nlohmann_json::nlohmann_json)
