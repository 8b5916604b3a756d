#include "annotator/annotation_job.h"

#include "aggregator/candidates.h"
#include "aggregator/normalized_r.h"
#include "aggregator/r_matrix.h"
#include "aggregator/selection.h"
#include "annotator/mask_conversion.h"
#include "annotator/progress.h"
#include "annotator/run_protocol.h"
#include "annotator/worker_pool.h"
#include "dataset/semantic_masks.h"
#include "dataset/sequence_reader.h"
#include "db/database.h"
#include "evaluation/usm.h"
#include "sampler/mask_sampler.h"
#include "slam_runner/feature_cache.h"

#include <opencv2/imgcodecs.hpp>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <stdexcept>
#include <thread>

namespace maskfarm {

namespace fs = std::filesystem;

uint64_t RunSeed(uint64_t seed, const std::string& sequence, int repetition) {
  // Common random numbers: repetition r of every mask uses the same seed, so two masks are
  // compared under the same RANSAC draws and identical masks score identically.
  return StreamKey(seed, sequence, 0x52554e53ULL, static_cast<uint64_t>(repetition)) >> 1;
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<long>(mid), values.end());
  double m = values[mid];
  if (values.size() % 2 == 0) {
    m = 0.5 * (m + *std::max_element(values.begin(), values.begin() + static_cast<long>(mid)));
  }
  return m;
}

namespace {

const char* kNoMask = "no_mask";
const char* kFullMask = "full_mask";
const char* kLabel = "label";

// --- What is checked before the database is touched ---------------------------------------

struct PreparedSequence {
  Sequence sequence;
  SensorMode mode = SensorMode::kRgbd;
  double lambda = 10.0;
  std::string data_hash;
  std::string cache_path;  // orbvo
};

std::string DataHash(const Sequence& s) {
  std::string identity = s.name + "|" + LayoutName(s.layout) + "|";
  auto add_file = [&](const std::string& path) {
    std::error_code error;
    const auto size = fs::file_size(path, error);
    identity += fs::path(path).filename().string() + ":" + std::to_string(error ? 0 : size) + ";";
  };
  for (const auto& f : s.frames) {
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "%.6f,", f.stamp);
    identity += stamp;
    add_file(f.image);
    if (!f.depth.empty()) add_file(f.depth);
    if (!f.right.empty()) add_file(f.right);
  }
  for (size_t c = 0; c < s.classes.size(); ++c) {
    identity += "#" + s.classes[c];
    if (s.mask_source == MaskSource::kClassFiles) {
      for (const auto& file : s.mask_files[c]) {
        if (file.empty()) identity += "-;";
        else add_file(file);
      }
    }
  }
  for (const auto& file : s.label_files) {
    if (!file.empty()) add_file(file);
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(StableHash(identity)));
  return text;
}

void CheckSequence(const Sequence& s, const FarmConfig& config, SensorMode mode) {
  if (s.Classes() == 0) {
    throw std::runtime_error(s.root + ": no semantic masks (masks/<class>/ or labels/ with classes.json)");
  }
  if (s.Classes() > 32) throw std::runtime_error(s.root + ": more than 32 classes");
  if (s.groundtruth.empty()) throw std::runtime_error(s.root + ": no ground truth to score runs against");
  if (!s.Supports(mode)) {
    throw std::runtime_error(s.root + ": the sequence has no " + SensorModeName(mode) + " data");
  }
  if (s.Frames() < std::min(config.k0, config.k1)) {
    throw std::runtime_error(s.root + ": " + std::to_string(s.Frames()) +
                             " frames, fewer than min(k0, k1) = " +
                             std::to_string(std::min(config.k0, config.k1)) +
                             ": no temporal mask satisfies k0/k1");
  }
}

// Decodes every image and mask once (in parallel): a corrupt file stops the job before it starts.
void CheckImages(const Sequence& s) {
  tbb::parallel_for(0, s.Frames(), [&](int f) {
    const auto& frame = s.frames[static_cast<size_t>(f)];
    for (const std::string* path : {&frame.image, &frame.depth, &frame.right}) {
      if (path->empty()) continue;
      const cv::Mat image = cv::imread(*path, cv::IMREAD_UNCHANGED);
      if (image.empty()) throw std::runtime_error(*path + ": missing or unreadable image");
      if (image.cols != s.calibration.width || image.rows != s.calibration.height) {
        throw std::runtime_error(*path + ": image size differs from the calibration");
      }
    }
    for (int c = 0; c < s.Classes(); ++c) LoadClassMask(s, f, c);
  });
}

std::string WorkDir(const std::string& database) { return database + ".work"; }

PreparedSequence Prepare(Sequence sequence, const AnnotateOptions& options) {
  PreparedSequence p;
  const FarmConfig& config = options.config;
  p.mode = config.mode.empty() ? sequence.default_mode : ParseSensorMode(config.mode);
  CheckSequence(sequence, config, p.mode);
  p.lambda = config.lambda ? *config.lambda
                           : DefaultLambda(sequence.layout == SequenceLayout::kKitti ? DatasetKind::kKitti
                                                                                     : DatasetKind::kIndoor);
  p.data_hash = DataHash(sequence);
  if (config.backend == "orbvo") {
    // The feature cache is derived data, keyed by the content it was built from.
    const fs::path dir = fs::path(WorkDir(options.database)) / "cache";
    fs::create_directories(dir);
    p.cache_path = (dir / (sequence.name + "-" + SensorModeName(p.mode) + "-" + p.data_hash + ".features")).string();
    if (!fs::exists(p.cache_path)) {
      FeatureCacheOptions cache_options;
      cache_options.mode = p.mode;
      Progress progress("features " + sequence.name, sequence.Frames(), options.progress);
      FeatureCache::Build(sequence, cache_options, [&](int done, int) { progress.Update(done); })
          .Save(p.cache_path);
      progress.Finish();
    }
  } else {
    CheckImages(sequence);
  }
  p.sequence = std::move(sequence);
  return p;
}

// What differs between two config JSON objects, for a message a person can act on.
std::string ConfigDifference(const std::string& recorded, const std::string& current) {
  const auto a = nlohmann::json::parse(recorded), b = nlohmann::json::parse(current);
  std::string keys;
  for (const auto& [key, value] : b.items()) {
    if (!a.contains(key) || a.at(key) != value) keys += (keys.empty() ? "" : ", ") + key;
  }
  return keys.empty() ? "the config" : keys;
}

void CheckRecorded(const Database& db, const PreparedSequence& p, const AnnotateOptions& options) {
  const auto record = db.FindSequence(p.sequence.name);
  if (!record || options.redo.count(p.sequence.name)) return;
  const std::string hint = "; give --redo " + p.sequence.name + " to annotate it again from scratch";
  if (record->config_hash != options.config.Hash()) {
    throw std::runtime_error(db.Path() + ": sequence " + p.sequence.name + " was annotated with another " +
                             ConfigDifference(record->config_json, options.config.ToJson().dump()) +
                             hint);
  }
  if (record->data_hash != p.data_hash) {
    throw std::runtime_error(db.Path() + ": the data of sequence " + p.sequence.name +
                             " (frames, images or masks) changed since it was annotated" + hint);
  }
}

// --- The job, per sequence -----------------------------------------------------------------

class SequenceJob {
 public:
  SequenceJob(Database& db, const PreparedSequence& p, const AnnotateOptions& options)
      : db_(db), p_(p), options_(options), config_(options.config), name_(p.sequence.name) {}

  void Run() {
    if (!db_.FindSequence(name_)) Start();
    if (db_.FindSequence(name_)->stage == "labelled") {
      Report();
      return;
    }
    StartWorkers();
    RunAll(SampleAndBaselineTasks(), "samples " + name_);
    if (db_.Candidates(name_).empty()) Aggregate();
    RunAll(CandidateTasks(), "candidates " + name_);
    if (!db_.FindLabel(name_)) Select();
    // The label as a whole, run as the baselines are: the comparison of the paper's Table 1 (with
    // several classes the concatenated label is a mask no candidate run has tried).
    RunAll(LabelTasks(), "label " + name_);
    db_.SetStage(name_, "labelled");
    pool_.reset();
    Report();
  }

 private:
  // Records the sequence and its sampled masks in one transaction.
  void Start() {
    SamplerOptions sampler_options;
    sampler_options.space = {p_.sequence.Frames(), config_.k0, config_.k1};
    sampler_options.classes = p_.sequence.Classes();
    sampler_options.seed = config_.seed;
    const MaskSampler sampler(sampler_options);
    const auto masks = sampler.SampleRange(name_, 0, static_cast<uint64_t>(config_.samples));
    SequenceRecord record;
    record.name = name_;
    record.root = p_.sequence.root;
    record.layout = LayoutName(p_.sequence.layout);
    record.frames = p_.sequence.Frames();
    record.classes = p_.sequence.classes;
    record.stamps = p_.sequence.Stamps();
    for (const auto& f : p_.sequence.frames) record.images.push_back(f.image);
    record.config_json = config_.ToJson().dump();
    record.config_hash = config_.Hash();
    record.data_hash = p_.data_hash;
    record.stage = "sampling";
    db_.Transaction([&] {
      db_.PutSequence(record);
      for (size_t i = 0; i < masks.size(); ++i) {
        db_.PutSample({name_, static_cast<int>(i), FormatMaskLine(masks[i])});
      }
    });
  }

  void StartWorkers() {
    const fs::path work = fs::path(WorkDir(options_.database)) / name_;
    fs::create_directories(work);
    const std::string config_path = (work / "config.json").string();
    {
      std::ofstream out(config_path);
      out << config_.ToJson().dump(2) << "\n";
      if (!out) throw std::runtime_error(config_path + ": cannot write (disk full?)");
    }
    char self[4096];
    const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0) throw std::runtime_error("cannot find the maskfarm executable (/proc/self/exe)");
    self[n] = '\0';
    char lambda[32];
    std::snprintf(lambda, sizeof lambda, "%.17g", p_.lambda);
    const int jobs = options_.jobs > 0 ? options_.jobs : static_cast<int>(std::thread::hardware_concurrency());
    pool_ = std::make_unique<WorkerPool>(
        std::vector<std::string>{self, "worker", "--sequence", p_.sequence.root, "--config", config_path,
                                 "--mode", SensorModeName(p_.mode), "--cache", p_.cache_path,
                                 "--workdir", work.string(), "--lambda", lambda},
        std::max(1, jobs));
  }

  struct Pending {
    RunRecord key;
    RunTask task;
    int attempts = 0;
  };

  void AddTasks(std::vector<Pending>& tasks, const std::set<Database::RunKey>& done, RunKind kind,
                const std::string& item, const std::string& mask) {
    for (int r = 0; r < config_.runs; ++r) {
      if (done.count({kind, item, r})) continue;
      Pending p;
      p.key.sequence = name_;
      p.key.kind = kind;
      p.key.item = item;
      p.key.repetition = r;
      p.task = {kind, item, r, RunSeed(config_.seed, name_, r), mask};
      p.key.seed = p.task.seed;
      tasks.push_back(std::move(p));
    }
  }

  std::vector<Pending> SampleAndBaselineTasks() {
    const auto done = db_.RunKeys(name_);
    std::vector<Pending> tasks;
    const int frames = p_.sequence.Frames(), classes = p_.sequence.Classes();
    AddTasks(tasks, done, RunKind::kBaseline, kNoMask, FormatMaskLine(TemporalMask(frames, classes, 0)));
    AddTasks(tasks, done, RunKind::kBaseline, kFullMask, FormatMaskLine(TemporalMask(frames, classes, 1)));
    for (const SampleRecord& s : db_.Samples(name_)) {
      AddTasks(tasks, done, RunKind::kSample, std::to_string(s.index), s.mask);
    }
    return tasks;
  }

  std::vector<Pending> LabelTasks() {
    std::vector<Pending> tasks;
    AddTasks(tasks, db_.RunKeys(name_), RunKind::kBaseline, kLabel, db_.FindLabel(name_)->mask);
    return tasks;
  }

  static std::string CandidateItem(int cls, int index) {
    return "c" + std::to_string(cls) + "." + std::to_string(index);
  }

  std::string CandidateMask(const CandidateRecord& c) const {
    TemporalMask mask(p_.sequence.Frames(), p_.sequence.Classes(), 0);
    for (int f = 0; f < mask.frames; ++f) mask.Set(f, c.class_index, c.column[static_cast<size_t>(f)] == '1');
    return FormatMaskLine(mask);
  }

  std::vector<Pending> CandidateTasks() {
    const auto done = db_.RunKeys(name_);
    std::vector<Pending> tasks;
    for (const CandidateRecord& c : db_.Candidates(name_)) {
      AddTasks(tasks, done, RunKind::kCandidate, CandidateItem(c.class_index, c.index), CandidateMask(c));
    }
    return tasks;
  }

  // Runs the tasks on the workers; each finished run is committed as it finishes. A run whose
  // worker crashed or hung is tried again up to `retries` times, then recorded as the failure it is.
  void RunAll(std::vector<Pending> tasks, const std::string& what) {
    if (tasks.empty()) return;
    Progress progress(what, static_cast<long>(tasks.size()), options_.progress);
    const double timeout = config_.backend == "command" ? config_.run_timeout + 60.0 : config_.run_timeout;
    for (size_t i = 0; i < tasks.size(); ++i) {
      pool_->Submit({i, tasks[i].task.ToLine(), timeout});
    }
    long finished = 0;
    while (auto outcome = pool_->Next()) {
      Pending& pending = tasks[outcome->id];
      ++pending.attempts;
      RunRecord record;
      const size_t error_at = outcome->stderr_tail.find("maskfarm worker: error:");
      if (!outcome->answered && error_at != std::string::npos) {
        // The worker could not even start (its input broke under it): stop rather than record
        // every run as failed. Committed runs stay; the job resumes once the cause is fixed.
        std::string line = outcome->stderr_tail.substr(error_at);
        throw std::runtime_error(line.substr(0, line.find('\n')));
      }
      if (outcome->answered) {
        record = ParseRunReply(outcome->reply);
      } else {
        record.status = outcome->timed_out ? "timeout" : "crashed";
        record.exit_code = outcome->exit_status;
        record.stderr_tail = outcome->stderr_tail;
        record.frames = p_.sequence.Frames();
      }
      const bool failed = record.status == "crashed" || record.status == "timeout";
      if (failed && pending.attempts <= config_.retries) {
        pool_->Submit({outcome->id, pending.task.ToLine(), timeout});
        continue;
      }
      record.sequence = name_;
      record.kind = pending.key.kind;
      record.item = pending.key.item;
      record.repetition = pending.key.repetition;
      record.seed = pending.key.seed;
      record.attempts = pending.attempts;
      db_.PutRun(record);
      progress.Update(++finished);
    }
    progress.Finish();
  }

  // Median score per item over its repetitions.
  std::map<std::pair<RunKind, std::string>, double> ItemScores() const {
    std::map<std::pair<RunKind, std::string>, std::vector<double>> scores;
    for (const RunRecord& r : db_.Runs(name_)) scores[{r.kind, r.item}].push_back(r.score);
    std::map<std::pair<RunKind, std::string>, double> medians;
    for (auto& [key, values] : scores) medians[key] = Median(values);
    return medians;
  }

  AggregationOptions Aggregation() const {
    AggregationOptions a;
    a.noise = {config_.sigma_a, config_.sigma_r};
    a.thresholds = config_.thresholds;
    return a;
  }

  void Aggregate() {
    const auto scores = ItemScores();
    std::vector<MaskMatrix> masks;
    std::vector<double> values;
    for (const SampleRecord& s : db_.Samples(name_)) {
      masks.push_back(ToMaskMatrix(ParseMaskLine(s.mask)));
      values.push_back(scores.at({RunKind::kSample, std::to_string(s.index)}));
    }
    const AggregationOptions aggregation = Aggregation();
    const Eigen::MatrixXd r = ComputeR(masks, values, aggregation.noise);
    const NormalizedR normalized = NormalizeColumns(r);
    const MinRuns min_runs = config_.label_min_runs ? MinRuns{config_.k0, config_.k1} : MinRuns{};
    const std::vector<Candidate> candidates = BuildCandidates(normalized, aggregation.thresholds, min_runs);
    db_.Transaction([&] {
      for (int c = 0; c < static_cast<int>(r.cols()); ++c) {
        RColumnRecord column;
        column.sequence = name_;
        column.class_index = c;
        column.r.assign(r.col(c).data(), r.col(c).data() + r.rows());
        column.normalized.assign(normalized.values.col(c).data(), normalized.values.col(c).data() + r.rows());
        column.informative = normalized.informative[static_cast<size_t>(c)];
        db_.PutRColumn(column);
      }
      std::map<int, int> next_index;
      for (const Candidate& c : candidates) {
        CandidateRecord record;
        record.sequence = name_;
        record.class_index = c.class_index;
        record.index = next_index[c.class_index]++;
        record.thresholds = c.thresholds;
        for (uint8_t b : c.column) record.column += b ? '1' : '0';
        record.masked_frames = c.masked_frames;
        record.fallback = c.fallback;
        db_.PutCandidate(record);
      }
      db_.SetStage(name_, "candidates");
    });
  }

  void Select() {
    const auto scores = ItemScores();
    const auto records = db_.Candidates(name_);
    std::vector<Candidate> candidates;
    std::vector<double> values;
    for (const CandidateRecord& r : records) {
      Candidate c;
      c.class_index = r.class_index;
      c.thresholds = r.thresholds;
      for (char b : r.column) c.column.push_back(b == '1');
      c.masked_frames = r.masked_frames;
      c.fallback = r.fallback;
      candidates.push_back(c);
      values.push_back(scores.at({RunKind::kCandidate, CandidateItem(r.class_index, r.index)}));
    }
    const auto winners = SelectPerClass(candidates, values, Aggregation().noise);
    const MaskMatrix label =
        ConcatenateLabel(candidates, winners, p_.sequence.Frames(), p_.sequence.Classes());
    LabelRecord record;
    record.sequence = name_;
    record.mask = FormatMaskLine(ToTemporalMask(label));
    for (const ClassSelection& w : winners) {
      record.chosen_candidates.push_back(records[w.candidate].index);
      record.chosen_scores.push_back(w.score);
    }
    record.lambda = p_.lambda;
    db_.Transaction([&] {
      db_.PutLabel(record);
      db_.SetStage(name_, "evaluating");
    });
  }

  void Report() const {
    if (!options_.progress) return;
    const auto scores = ItemScores();
    std::cerr << "annotate: " << name_ << " labelled; median USM: never mask "
              << scores.at({RunKind::kBaseline, kNoMask}) << ", always mask "
              << scores.at({RunKind::kBaseline, kFullMask}) << ", label "
              << scores.at({RunKind::kBaseline, kLabel}) << "\n";
  }

  Database& db_;
  const PreparedSequence& p_;
  const AnnotateOptions& options_;
  const FarmConfig& config_;
  const std::string name_;
  std::unique_ptr<WorkerPool> pool_;
};

}  // namespace

void Annotate(const AnnotateOptions& options) {
  options.config.Check();
  std::vector<Sequence> found = FindSequences(options.dataset);
  if (!options.sequences.empty()) {
    std::vector<Sequence> chosen;
    for (const std::string& name : options.sequences) {
      auto it = std::find_if(found.begin(), found.end(), [&](const Sequence& s) { return s.name == name; });
      if (it == found.end()) throw std::runtime_error(options.dataset + ": no sequence named '" + name + "'");
      chosen.push_back(*it);
    }
    found = chosen;
  }
  // Everything that can fail on the input fails here, before the database is opened for writing.
  std::vector<PreparedSequence> prepared;
  for (Sequence& s : found) prepared.push_back(Prepare(std::move(s), options));
  if (fs::exists(options.database)) {
    const Database existing(options.database, Database::Mode::kReadOnly);
    for (const auto& p : prepared) CheckRecorded(existing, p, options);
  }
  Database db(options.database);
  for (const auto& p : prepared) {
    if (options.redo.count(p.sequence.name) && db.FindSequence(p.sequence.name)) {
      db.DeleteSequence(p.sequence.name);
    }
    SequenceJob(db, p, options).Run();
  }
}

}  // namespace maskfarm
