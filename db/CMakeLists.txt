maskfarm_library(maskfarm_db database.cc records.cc job_lock.cc)
target_link_libraries(maskfarm_db PUBLIC maskfarm_core PRIVATE SQLite::SQLite3 nlohmann_json::nlohmann_json)
