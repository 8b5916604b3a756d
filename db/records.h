#pragma once
// Plain records the Database stores. Keys are stable names and indices (sequence name, sample
// index, repetition), never autoincrement ids, so databases written on different machines for
// different sequences merge by copying rows.

#include "core/run_status.h"

#include <optional>
#include <string>
#include <vector>

namespace maskfarm {

// Where a sequence's annotation stands: the stage whose runs are under way (docs/farm.md).
enum class SequenceStage { kSampling, kCandidates, kRefining, kEvaluating, kHeldOut, kLabelled };
std::string SequenceStageName(SequenceStage stage);  // "sampling", ..., "labelled"
SequenceStage ParseSequenceStage(const std::string& name);

struct SequenceRecord {
  std::string name;         // key
  // Where it was read from: relative to its dataset folder (`dataset_root`), so that a database
  // made where the data was mounted elsewhere still finds it; absolute in files written before
  // (still read as such).
  std::string root;
  // The dataset folder it was found in (absolute); empty in files written before version 3,
  // where the meta key dataset_root (the last one seen) stands for it.
  std::string dataset_root;
  std::string layout;
  int frames = 0;
  std::vector<std::string> classes;
  std::vector<double> stamps;
  std::vector<std::string> images;  // frame image paths, relative to root (absolute before)
  // Each frame's line in the sequence's frame list (rgb.txt, ...), from 1: rows and lines differ
  // where comments come first or frames were left out. Empty in files before version 3.
  std::vector<int> list_lines;
  std::string config_json;  // the effective farm config the sequence is annotated with
  std::string config_hash;
  std::string data_hash;    // frame lists and mask files
  SequenceStage stage = SequenceStage::kSampling;
  // Why the sequence stopped in `stage` (one line, with the stderr tail of a failed run); empty
  // while it has not failed. A resumed job tries it again; --redo starts it from scratch.
  std::string failure;
};

// A sequence a job refused to annotate, and why (one line naming the file and the problem).
struct SkippedRecord {
  std::string name;
  std::string dataset_root;
  std::string reason;
};

// What the runs are of: a sampled mask, a per-class threshold candidate, a baseline (never mask,
// always mask, and the label run the same way), or a held-out evaluation (seeds no other run used).
enum class RunKind { kSample, kCandidate, kBaseline, kHeldOut, kRefinement };
std::string RunKindName(RunKind kind);  // "sample", "candidate", "baseline", "heldout", "refine"
RunKind ParseRunKind(const std::string& name);

struct RunRecord {
  std::string sequence;
  RunKind kind = RunKind::kSample;
  std::string item;    // sample index, "c<class>.<candidate>", "no_mask" / "full_mask" / "label" / "oracle"
  int repetition = 0;  // 0 .. runs-1
  unsigned long long seed = 0;
  RunStatus status = RunStatus::kOk;
  int exit_code = 0;
  std::string stderr_tail;
  int attempts = 1;
  int frames = 0;
  int tracked = 0;
  double tracking_rate = 0.0;
  std::optional<double> ate_rmse;
  std::optional<double> usm;
  double score = 0.0;  // the value aggregation uses (USM, 0 when undefined)
  double seconds = 0.0;
};

struct SampleRecord {
  std::string sequence;
  int index = 0;
  std::string mask;  // the `maskfarm sample` line format
};

struct RColumnRecord {
  std::string sequence;
  int class_index = 0;
  std::vector<double> r;           // raw R, per frame
  std::vector<double> normalized;  // min-max scaled; all 0 when not informative
  bool informative = false;
};

struct CandidateRecord {
  std::string sequence;
  int class_index = 0;
  int index = 0;  // within the class
  std::vector<double> thresholds;
  std::string column;  // '0'/'1' per frame
  int masked_frames = 0;
  bool fallback = false;
};

struct LabelRecord {
  std::string sequence;
  std::string mask;                     // the label, `maskfarm sample` line format
  std::vector<int> chosen_candidates;   // per class
  std::vector<double> chosen_scores;    // per class, median USM of the winner
  double lambda = 0.0;
  // The selection's label before refinement (docs/method.md); empty when it was not refined.
  std::string selected_mask;
};

}  // namespace maskfarm
