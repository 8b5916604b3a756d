#pragma once
// The labels as files for training a temporal masking network (docs/farm.md, "Results").

#include "db/database.h"

#include <cstdint>
#include <string>
#include <vector>

namespace maskfarm {

enum class LabelFormat { kJson, kCsv, kNpy };
LabelFormat ParseLabelFormat(const std::string& name);  // "json", "csv", "npy"

struct ExportOptions {
  std::string out;  // folder, created when missing
  LabelFormat format = LabelFormat::kJson;
  bool training_index = false;  // also <sequence>.index.json
  std::string dataset_root;     // where the data is now (default: where annotate found it)
  uint64_t seed = 0;            // of the training index
  // The files' column order; a labelled sequence's class not in it is left out (and said), a
  // class of it the sequence lacks is written as absent. Empty: every exported sequence's
  // classes, in the order they first appear.
  std::vector<std::string> classes;
  void Check() const;  // throws UsageError: a --dataset-root that is no folder, a class named twice
};

// Writes every labelled sequence's files (each one whole or not at all) and export.json, what the
// folder holds (docs/training.md); says on stderr which sequences are skipped because they are not
// labelled yet. Reads every sequence's files before it writes any: throws, writing nothing, when
// an image is missing, a folder no longer holds the frames that were annotated, or no sequence is
// labelled. Returns the number written.
int ExportLabels(const Database& db, const ExportOptions& options);

}  // namespace maskfarm
