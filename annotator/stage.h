#pragma once
// A stage of a sequence's annotation (docs/farm.md, "How the farm is built"). A stage is two pure
// functions of what the database records:
//   Plan(state)   -> the runs the stage needs (all of them; the job loop skips recorded ones),
//   Derive(state) -> what it records once those runs are recorded, in one transaction.
// Because neither depends on when, where or in which order runs were done, resuming after a
// kill, --jobs and new stages all come from one job loop (annotator/annotation_job.h).

#include "annotator/farm_config.h"
#include "annotator/planned_run.h"
#include "annotator/prepared_sequence.h"
#include "annotator/sequence_state.h"

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace maskfarm {

// What the stages know of a sequence besides its recorded state.
struct StageContext {
  const PreparedSequence& prepared;
  const FarmConfig& config;

  const std::string& Name() const { return prepared.sequence.name; }
  int Frames() const { return prepared.sequence.Frames(); }
  int Classes() const { return prepared.sequence.Classes(); }
};

struct Stage {
  std::string name;  // for progress lines and messages
  // The recorded stage of a sequence whose runs for this stage are under way; none for the stage
  // that starts a sequence (it is due when nothing is recorded).
  std::optional<SequenceStage> recorded_as;
  // The sequence's stage once this one has recorded what it derives.
  SequenceStage moves_to = SequenceStage::kLabelled;
  std::function<std::vector<PlannedRun>(const StageContext&, const SequenceState&)> plan;
  std::function<DerivedRecords(const StageContext&, const SequenceState&)> derive;

  // True when the sequence is at this stage.
  bool IsDue(const SequenceState& state) const;
};

using StageList = std::vector<Stage>;

// The paper's annotation (Sec. 3.2): start (samples), sampling (sample and baseline runs, then R
// and candidates), candidates (candidate runs, then the label), evaluating (the label's runs);
// then the held-out evaluation (HeldOutStage), which changes no label.
StageList PaperStages();

// The stages of `config.method`: PaperStages(); with JointCandidateStage() for "joint"; and with
// RefinementStage() after it for "refined".
StageList AnnotationStages(const FarmConfig& config);

// Refinement of the selected label by SLAM-evaluated boundary moves (annotator/refine_stage.cc).
Stage RefinementStage();

// The candidates stage with the classes decided one after another (annotator/joint_stage.cc).
Stage JointCandidateStage();

// Label, never mask, always mask and the oracle on `eval_runs` seeds of their own
// (annotator/heldout_stage.cc).
Stage HeldOutStage();

// The seed of repetition r of every mask of a sequence: a function of the config's seed, the
// sequence and r only (common random numbers: masks are compared under the same RANSAC draws, and
// a resumed or differently parallelised job draws the same runs).
uint64_t RunSeed(uint64_t seed, const std::string& sequence, int repetition);
// The seeds of the held-out evaluation: never one of RunSeed's.
uint64_t HeldOutSeed(uint64_t seed, const std::string& sequence, int repetition);

// A stage that plans in rounds by replaying its decisions from the recorded runs: `replay`
// returns the decisions so far, with `.runs` every run they planned.
template <typename Replay>
Stage StageOfRounds(std::string name, SequenceStage recorded_as, SequenceStage moves_to,
                    Replay replay,
                    std::function<DerivedRecords(const StageContext&, const SequenceState&)> derive) {
  return {std::move(name), recorded_as, moves_to,
          [replay](const StageContext& context, const SequenceState& state) {
            return replay(context, state).runs;
          },
          std::move(derive)};
}

// Throws std::logic_error when a stage that plans in rounds is asked to derive before its last
// round is recorded (the job loop never does that).
void RequireComplete(bool complete, const StageContext& context, const std::string& stage);

// `config.runs` repetitions of one item, each with its RunSeed.
void AddRepetitions(const StageContext& context, RunKind kind, const std::string& item,
                    std::shared_ptr<const TemporalMask> mask, std::vector<PlannedRun>& runs);

}  // namespace maskfarm
