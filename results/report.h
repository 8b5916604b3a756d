#pragma once
// The report of an annotation: per sequence a table of never mask / always mask / label (ATE RMSE,
// tracking rate, USM, failed runs) and a picture of R, the chosen threshold, the label and the
// oracle; then the dataset's medians.

#include "db/database.h"

#include <string>

namespace maskfarm {

// Writes report.md and <sequence>.png into `out` (created when missing); returns the Markdown.
std::string WriteReport(const Database& db, const std::string& out);

}  // namespace maskfarm
