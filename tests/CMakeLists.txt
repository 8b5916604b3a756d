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
  evaluation_refdata_test.cc
  synth_test.cc
  dataset_test.cc
  orbvo_test.cc
  orbslam2_extractor_test.cc
  farm_test.cc
  shard_test.cc
  slurm_test.cc
  stages_test.cc
  layout_test.cc
  job_lock_test.cc
  job_edges_test.cc
  config_test.cc
  worker_pool_test.cc
  run_order_test.cc
  file_digests_test.cc
  external_slam_test.cc
  euroc_test.cc
  user_data_test.cc
  export_test.cc
  orbslam2_test.cc
  local_bundle_adjustment_test.cc)
target_link_libraries(maskfarm_tests PRIVATE
  maskfarm_core maskfarm_sampler maskfarm_aggregator maskfarm_db maskfarm_evaluation maskfarm_synth
  maskfarm_dataset maskfarm_orbvo maskfarm_slam_runner maskfarm_annotator Catch2::Catch2 TBB::tbb Boost::boost nlohmann_json::nlohmann_json
  opencv_imgcodecs  # the tests read and write images directly
  SQLite::SQLite3)  # and a database's rows, to make one as an older version left it
target_compile_definitions(maskfarm_tests PRIVATE
  MASKFARM_BINARY="$<TARGET_FILE:maskfarm>"
  MASKFARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MASKFARM_TEST_DATA_DIR="${CMAKE_BINARY_DIR}/test-data"
  MASKFARM_ORBSLAM2_KIT_FILE="${CMAKE_BINARY_DIR}/orbslam2-kit.txt")
add_dependencies(maskfarm_tests maskfarm)
# The benchmark programs' own refusals, where they are built (bench/ comes after tests/; CMake
# resolves the target at generation).
if(MASKFARM_BUILD_BENCH)
  target_sources(maskfarm_tests PRIVATE proxy_fidelity_test.cc)
  target_compile_definitions(maskfarm_tests PRIVATE MASKFARM_PROXY_FIDELITY="$<TARGET_FILE:proxy_fidelity>")
  add_dependencies(maskfarm_tests proxy_fidelity)
endif()
add_test(NAME synthetic_test_data
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/make_test_data.sh $<TARGET_FILE:maskfarm>
          ${CMAKE_BINARY_DIR}/test-data)
set_tests_properties(synthetic_test_data PROPERTIES FIXTURES_SETUP synthetic_data TIMEOUT 600)
# --warn NoTests: a test name that matches nothing (CTest splits names at ";") fails instead of
# passing silently.
# A test that prints the marker of tests/skip.h is reported as skipped, not passed.
catch_discover_tests(maskfarm_tests TEST_SPEC "~[orbslam2]" EXTRA_ARGS --warn NoTests
                     PROPERTIES FIXTURES_REQUIRED synthetic_data SKIP_REGULAR_EXPRESSION "maskfarm test skipped:")
# Real ORB-SLAM2 (tests/orbslam2_test.cc): built from ../shared/orbslam2 into the cache outside the
# clone when the cache lacks it (about 10 minutes, once per machine), with the server adapter;
# bench/orbslam2_kit.sh prints where, into orbslam2-kit.txt. Without the kit the file stays empty
# and the tests say they are skipped (under CI=true they fail).
add_test(NAME orbslam2_kit
  COMMAND bash -c "rm -f '${CMAKE_BINARY_DIR}/orbslam2-kit.txt'; if [ -f '${PROJECT_SOURCE_DIR}/../shared/orbslam2/build.sh' ]; then bash '${PROJECT_SOURCE_DIR}/bench/orbslam2_kit.sh' > '${CMAKE_BINARY_DIR}/orbslam2-kit.txt'; else echo 'orbslam2_kit: no ../shared/orbslam2 here'; fi")
set_tests_properties(orbslam2_kit PROPERTIES FIXTURES_SETUP orbslam2 TIMEOUT 2400)
# (Registered by hand: a second catch_discover_tests of one target overwrites the first's list.)
add_test(NAME orbslam2_labels_through_command_and_server
  COMMAND maskfarm_tests "[orbslam2]" --warn NoTests)
set_tests_properties(orbslam2_labels_through_command_and_server
  PROPERTIES FIXTURES_REQUIRED "synthetic_data;orbslam2" SKIP_REGULAR_EXPRESSION "maskfarm test skipped:" TIMEOUT 1200)
add_test(NAME demo_gate_fails_on_a_missing_scene
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_demo_report_test.sh ${PROJECT_SOURCE_DIR}/scripts/check_demo_report.sh)
# The training reference (training/, Debian's Python 3 with python3-torch): on a real export of
# two small scenes the farm annotates first. Without torch the tests say they are skipped.
set(MASKFARM_PYTHON /usr/bin/python3 CACHE FILEPATH "Python 3 with Debian's python3-torch, numpy and PIL")
add_test(NAME training_export
  COMMAND bash ${PROJECT_SOURCE_DIR}/training/tests/make_export.sh $<TARGET_FILE:maskfarm> ${CMAKE_BINARY_DIR}/training-export)
set_tests_properties(training_export PROPERTIES FIXTURES_SETUP training_export TIMEOUT 600)
foreach(suite DatasetTest TrainingTest)
  add_test(NAME training_${suite}
    COMMAND ${MASKFARM_PYTHON} ${PROJECT_SOURCE_DIR}/training/tests/test_training.py -v ${suite})
  set_tests_properties(training_${suite} PROPERTIES FIXTURES_REQUIRED training_export SKIP_RETURN_CODE 77 TIMEOUT 900
    ENVIRONMENT "MASKFARM_TRAINING_EXPORT=${CMAKE_BINARY_DIR}/training-export;MASKFARM=$<TARGET_FILE:maskfarm>")
endforeach()
