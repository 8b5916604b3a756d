#pragma once
// `maskfarm annotate`: the self-supervised annotation of a dataset (paper, Sec. 3.2), as a
// resumable batch job whose every finished run is committed to SQLite.

#include "annotator/farm_config.h"

#include <set>
#include <string>
#include <vector>

namespace maskfarm {

struct AnnotateOptions {
  std::string dataset;
  std::string database;
  FarmConfig config;
  int jobs = 0;                        // worker processes; 0 = number of cores
  std::vector<std::string> sequences;  // only these (all when empty)
  std::set<std::string> redo;          // start these again even when recorded with another config
  bool progress = true;                // on stderr
};

// Throws std::runtime_error / std::invalid_argument with a one-line message naming the file and
// the problem. Everything that can be checked is checked before the database is touched.
void Annotate(const AnnotateOptions& options);

// The seed of one run: a function of the config's seed, the sequence and the repetition only, so a
// resumed or differently parallelised job draws the same runs, and every mask is compared under
// the same draws.
uint64_t RunSeed(uint64_t seed, const std::string& sequence, int repetition);

// numpy's median.
double Median(std::vector<double> values);

}  // namespace maskfarm
