add_executable(sampler_bench sampler_bench.cc)
target_link_libraries(sampler_bench PRIVATE maskfarm_sampler TBB::tbb)

add_executable(r_matrix_bench r_matrix_bench.cc)
target_link_libraries(r_matrix_bench PRIVATE maskfarm_aggregator TBB::tbb)

add_executable(synth_bench synth_bench.cc)
target_link_libraries(synth_bench PRIVATE maskfarm_synth TBB::tbb)

add_executable(orbvo_bench orbvo_bench.cc)
target_link_libraries(orbvo_bench PRIVATE maskfarm_synth maskfarm_dataset maskfarm_orbvo TBB::tbb)

add_executable(farm_bench farm_bench.cc)
target_link_libraries(farm_bench PRIVATE maskfarm_db)
target_compile_definitions(farm_bench PRIVATE MASKFARM_BINARY="$<TARGET_FILE:maskfarm>")
add_dependencies(farm_bench maskfarm)

add_executable(data_hash_bench data_hash_bench.cc)
target_link_libraries(data_hash_bench PRIVATE maskfarm_annotator maskfarm_synth maskfarm_dataset maskfarm_orbvo)

add_executable(shard_bench shard_bench.cc)
target_link_libraries(shard_bench PRIVATE maskfarm_db)
target_compile_definitions(shard_bench PRIVATE MASKFARM_BINARY="$<TARGET_FILE:maskfarm>")
add_dependencies(shard_bench maskfarm)

add_executable(external_bench external_bench.cc)
target_link_libraries(external_bench PRIVATE maskfarm_dataset maskfarm_slam_runner)
target_compile_definitions(external_bench PRIVATE MASKFARM_BINARY="$<TARGET_FILE:maskfarm>"
                                                  MASKFARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(external_bench maskfarm)

add_executable(proxy_fidelity proxy_fidelity.cc)
target_link_libraries(proxy_fidelity PRIVATE maskfarm_annotator maskfarm_dataset maskfarm_orbvo nlohmann_json::nlohmann_json)
target_compile_definitions(proxy_fidelity PRIVATE MASKFARM_BINARY="$<TARGET_FILE:maskfarm>"
                                                  MASKFARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(proxy_fidelity maskfarm)

add_executable(orbslam2_scores orbslam2_scores.cc)
target_link_libraries(orbslam2_scores PRIVATE maskfarm_annotator maskfarm_dataset maskfarm_slam_runner nlohmann_json::nlohmann_json)
target_compile_definitions(orbslam2_scores PRIVATE MASKFARM_BINARY="$<TARGET_FILE:maskfarm>")
add_dependencies(orbslam2_scores maskfarm)

add_executable(paper_scale paper_scale.cc)
target_link_libraries(paper_scale PRIVATE maskfarm_db)
target_compile_definitions(paper_scale PRIVATE MASKFARM_BINARY="$<TARGET_FILE:maskfarm>")
add_dependencies(paper_scale maskfarm)
