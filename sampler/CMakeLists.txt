maskfarm_library(maskfarm_sampler
  sample_space.cc
  random.cc
  mask_sampler.cc)
target_link_libraries(maskfarm_sampler PUBLIC maskfarm_core Boost::boost PRIVATE TBB::tbb)
