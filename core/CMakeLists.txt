# The vocabulary every module shares (the temporal mask, run statuses) and a few helpers that
# would otherwise be written once per module. It links no other project library.
maskfarm_library(maskfarm_core
  temporal_mask.cc
  statistics.cc
  atomic_file.cc
  content_hash.cc
  usable_cpus.cc)
target_link_libraries(maskfarm_core PRIVATE nlohmann_json::nlohmann_json)
