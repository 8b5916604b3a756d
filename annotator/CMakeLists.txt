# The farm as a library: stages, the job loop, the worker pool and its protocol, run scoring, the
# farm config. The only module that knows sampler, slam_runner, aggregator and db.
maskfarm_library(maskfarm_annotator
  farm_config.cc
  progress.cc
  run_scoring.cc
  file_digests.cc
  prepared_sequence.cc
  planned_run.cc
  sequence_state.cc
  sequence_noise.cc
  stage.cc
  paper_stages.cc
  heldout_stage.cc
  joint_stage.cc
  refine_stage.cc
  worker_pool.cc
  frame_protocol.cc
  run_protocol.cc
  run_executor.cc
  run_order.cc
  worker.cc
  job_input.cc
  shard_job.cc
  slurm_job.cc
  interrupt_notice.cc
  annotation_job.cc)
target_link_libraries(maskfarm_annotator
  PUBLIC maskfarm_core maskfarm_db maskfarm_dataset maskfarm_orbvo maskfarm_slam_runner nlohmann_json::nlohmann_json
  PRIVATE maskfarm_sampler maskfarm_aggregator maskfarm_evaluation TBB::tbb)
