add_executable(sampler_bench sampler_bench.cc)
target_link_libraries(sampler_bench PRIVATE maskfarm_sampler TBB::tbb)

add_executable(r_matrix_bench r_matrix_bench.cc)
target_link_libraries(r_matrix_bench PRIVATE maskfarm_aggregator TBB::tbb)
