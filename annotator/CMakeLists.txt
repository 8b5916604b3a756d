maskfarm_library(maskfarm_cli
  command_line.cc
  count_command.cc
  sample_command.cc
  eval_command.cc
  synth_command.cc
  slam_command.cc
  farm_config.cc
  progress.cc
  worker_pool.cc
  run_protocol.cc
  mask_conversion.cc
  worker_command.cc
  annotation_job.cc
  results.cc
  annotate_command.cc
  status_command.cc
  export_command.cc
  report_command.cc)
target_link_libraries(maskfarm_cli
  PUBLIC Boost::program_options
  PRIVATE maskfarm_sampler maskfarm_aggregator maskfarm_evaluation maskfarm_synth maskfarm_dataset maskfarm_slam_runner maskfarm_db nlohmann_json::nlohmann_json TBB::tbb)
target_compile_definitions(maskfarm_cli PRIVATE MASKFARM_VERSION="${PROJECT_VERSION}")

add_executable(maskfarm main.cc)
target_link_libraries(maskfarm PRIVATE maskfarm_cli)
