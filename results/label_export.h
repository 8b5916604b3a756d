#pragma once
// The labels as files for training a temporal masking network (docs/farm.md, "Results").

#include "db/database.h"

#include <cstdint>
#include <string>

namespace maskfarm {

enum class LabelFormat { kJson, kCsv, kNpy };
LabelFormat ParseLabelFormat(const std::string& name);  // "json", "csv", "npy"

struct ExportOptions {
  std::string out;  // folder, created when missing
  LabelFormat format = LabelFormat::kJson;
  bool training_index = false;  // also <sequence>.index.json
  std::string dataset_root;     // where the data is now (default: where annotate found it)
  uint64_t seed = 0;            // of the training index
};

// Writes every labelled sequence's files (each one whole or not at all); says on stderr which
// sequences are skipped because they are not labelled yet. Returns the number written.
int ExportLabels(const Database& db, const ExportOptions& options);

}  // namespace maskfarm
