find_package(Catch2 2 REQUIRED)
include(Catch)

add_executable(maskfarm_tests
  test_main.cc
  sampler_count_test.cc
  sampler_uniform_test.cc
  aggregator_test.cc
  database_test.cc
  cli_test.cc
  evaluation_test.cc
  evaluation_refdata_test.cc)
target_link_libraries(maskfarm_tests PRIVATE
  maskfarm_sampler maskfarm_aggregator maskfarm_db maskfarm_evaluation Catch2::Catch2 TBB::tbb Boost::boost nlohmann_json::nlohmann_json)
target_compile_definitions(maskfarm_tests PRIVATE
  MASKFARM_BINARY="$<TARGET_FILE:maskfarm>"
  MASKFARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(maskfarm_tests maskfarm)
catch_discover_tests(maskfarm_tests)
