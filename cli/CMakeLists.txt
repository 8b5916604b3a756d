# The `maskfarm` command line: parses options and calls the libraries, nothing more.
maskfarm_library(maskfarm_cli
  command_line.cc
  check_command.cc
  count_command.cc
  sample_command.cc
  eval_command.cc
  synth_command.cc
  slam_command.cc
  worker_command.cc
  annotate_command.cc
  slurm_command.cc
  status_command.cc
  export_command.cc
  frames_command.cc
  report_command.cc)
target_link_libraries(maskfarm_cli
  PUBLIC Boost::program_options
  PRIVATE maskfarm_core maskfarm_sampler maskfarm_evaluation maskfarm_synth maskfarm_dataset
          maskfarm_orbvo maskfarm_slam_runner maskfarm_annotator maskfarm_results nlohmann_json::nlohmann_json)
target_compile_definitions(maskfarm_cli PRIVATE MASKFARM_VERSION="${PROJECT_VERSION}")

add_executable(maskfarm main.cc)
target_link_libraries(maskfarm PRIVATE maskfarm_cli)
# build/maskfarm: the one binary users and scripts call.
set_target_properties(maskfarm PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
