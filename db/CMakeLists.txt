maskfarm_library(maskfarm_db database.cc)
target_link_libraries(maskfarm_db PRIVATE SQLite::SQLite3)
