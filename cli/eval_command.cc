#include "cli/command_line.h"
#include "evaluation/trajectory_evaluation.h"
#include "evaluation/trajectory_io.h"
#include "evaluation/trajectory_plot.h"
#include "evaluation/usm.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>

namespace maskfarm {

namespace po = boost::program_options;

namespace {

std::string Optional(const po::variables_map& v, const char* key) {
  return v.count(key) ? v[key].as<std::string>() : std::string();
}

nlohmann::json OrNull(const std::optional<double>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

void PrintText(const nlohmann::json& r) {
  auto number = [](const nlohmann::json& value, const char* unit) {
    if (value.is_null()) return std::string("absent");
    char text[64];
    std::snprintf(text, sizeof text, "%.6f%s", value.get<double>(), unit);
    return std::string(text);
  };
  std::cout << "matched pairs   " << r["matched"].get<size_t>() << " of "
            << r["est_poses"].get<size_t>() << " estimated poses (" << r["association"].get<std::string>()
            << " association)\n"
            << "alignment       " << r["alignment"].get<std::string>() << ", status "
            << r["status"].get<std::string>() << ", scale " << number(r["scale"], "") << "\n"
            << "ATE RMSE        " << number(r["ate_rmse"], " m") << "\n"
            << "ATE mean        " << number(r["ate_mean"], " m") << "\n"
            << "ATE median      " << number(r["ate_median"], " m") << "\n"
            << "ATE max         " << number(r["ate_max"], " m") << "\n";
  if (r.contains("frames")) {
    std::cout << "tracking rate   " << number(r["tracking_rate"], "") << " ("
              << r["tracked"].get<size_t>() << " of " << r["frames"].get<size_t>() << " frames)\n"
              << "USM             " << number(r["usm"], "") << " (lambda "
              << r["lambda"].get<double>() << " 1/m)\n";
  }
}

int Evaluate(const po::variables_map& v) {
  const TrajectoryFormat est_format = ParseOption(v, "format", ParseTrajectoryFormat);
  const TrajectoryFormat gt_format =
      v.count("gt-format") ? ParseOption(v, "gt-format", ParseTrajectoryFormat) : est_format;
  const bool stamped = !(gt_format == TrajectoryFormat::kKitti && !v.count("gt-times")) &&
                       !(est_format == TrajectoryFormat::kKitti && !v.count("est-times"));
  EvaluationOptions options;
  options.alignment = ParseOption(v, "align", ParseAlignmentKind);
  options.association = v.count("assoc") ? ParseOption(v, "assoc", ParseAssociationKind)
                        : stamped        ? AssociationKind::kTum
                                         : AssociationKind::kIndex;
  // Duplicate stamps are resolved as the tool whose association we replicate does: TUM's scripts
  // keep the last pose of a stamp (a dict), evo keeps every pose and pairs each of the shorter
  // trajectory with the first nearest of the longer.
  const DuplicateStamps duplicates = options.association == AssociationKind::kTum
                                         ? DuplicateStamps::kKeepLast
                                         : DuplicateStamps::kKeepAll;
  const Trajectory reference =
      ReadTrajectory(v["gt"].as<std::string>(), gt_format, Optional(v, "gt-times"), duplicates);
  Trajectory estimate;
  try {
    estimate = ReadTrajectory(v["est"].as<std::string>(), est_format, Optional(v, "est-times"), duplicates);
  } catch (const EmptyTrajectoryError& e) {
    // A SLAM that tracked no frame writes no pose: that is a score (TR = 0), not a bad file.
    std::cerr << "maskfarm eval: warning: " << e.what() << ": scored as no tracked frame\n";
    estimate.has_stamps = stamped;
  }
  for (const Trajectory* t : {&reference, static_cast<const Trajectory*>(&estimate)}) {
    for (const std::string& warning : t->warnings) std::cerr << "maskfarm eval: warning: " << warning << "\n";
  }
  if (v.count("max-dt")) options.max_dt = v["max-dt"].as<double>();
  const TrajectoryEvaluation evaluation = EvaluateTrajectory(reference, estimate, options);

  nlohmann::json r;
  r["gt_poses"] = reference.Size();
  r["est_poses"] = estimate.Size();
  r["association"] = AssociationName(options.association);
  r["max_dt"] = options.association == AssociationKind::kIndex ? nlohmann::json(nullptr)
                                                                : nlohmann::json(options.MaxDt());
  r["alignment"] = AlignmentName(options.alignment);
  r["status"] = AlignmentStatusName(evaluation.alignment.status);
  r["matched"] = evaluation.Matched();
  const auto& ate = evaluation.ate;
  r["ate_rmse"] = OrNull(ate ? std::optional<double>(ate->rmse) : std::nullopt);
  r["ate_mean"] = OrNull(ate ? std::optional<double>(ate->mean) : std::nullopt);
  r["ate_median"] = OrNull(ate ? std::optional<double>(ate->median) : std::nullopt);
  r["ate_max"] = OrNull(ate ? std::optional<double>(ate->max) : std::nullopt);
  r["scale"] = evaluation.alignment.Ok() ? nlohmann::json(evaluation.alignment.scale)
                                         : nlohmann::json(nullptr);

  if (v.count("frames")) {
    const std::vector<double> frames = ReadFrameStamps(v["frames"].as<std::string>());
    const TrackingStats tracking =
        CountTrackedFrames(frames, estimate, EvaluationOptions{AssociationKind::kTum,
                                                               options.max_dt}.MaxDt());
    const double lambda = v.count("lambda") ? v["lambda"].as<double>()
                          : DefaultLambda(gt_format == TrajectoryFormat::kKitti
                                              ? DatasetKind::kKitti
                                              : DatasetKind::kIndoor);
    r["frames"] = tracking.frames;
    r["tracked"] = tracking.tracked;
    r["tracking_rate"] = tracking.Rate();
    r["lambda"] = lambda;
    r["usm"] = OrNull(RunUsm(tracking.Rate(), ate ? std::optional<double>(ate->rmse)
                                                  : std::nullopt, lambda));
  }

  if (v.count("plot")) {
    std::vector<Eigen::Vector3d> ref_points, est_points;
    for (auto [ri, ei] : evaluation.matches) {
      ref_points.push_back(reference.positions[ri]);
      est_points.push_back(evaluation.alignment.Apply(estimate.positions[ei]));
    }
    if (ref_points.empty()) ref_points = reference.positions;
    char title[160];
    std::snprintf(title, sizeof title, "ATE RMSE %s, %s alignment",
                  ate ? (std::to_string(ate->rmse).substr(0, 8) + " m").c_str() : "absent",
                  AlignmentName(options.alignment).c_str());
    WriteTopViewPng(v["plot"].as<std::string>(),
                    {{"ground truth", ref_points, {40, 40, 40}},
                     {"estimate (aligned)", est_points, {30, 30, 220}}},
                    title);
  }

  if (v.count("json")) {
    std::cout << r.dump() << "\n";
  } else {
    PrintText(r);
  }
  return kExitOk;
}

}  // namespace

int EvalCommand(const std::vector<std::string>& args) {
  po::options_description options("eval options");
  options.add_options()
      ("gt", po::value<std::string>()->required(), "ground-truth trajectory file")
      ("est", po::value<std::string>()->required(), "estimated trajectory file")
      ("format", po::value<std::string>()->default_value("tum"),
       "format of --est (and of --gt unless --gt-format): tum, kitti, euroc")
      ("gt-format", po::value<std::string>(), "format of --gt")
      ("gt-times", po::value<std::string>(), "times file for KITTI ground-truth poses")
      ("est-times", po::value<std::string>(), "times file for KITTI estimated poses")
      ("align", po::value<std::string>()->default_value("se3"),
       "se3 (RGB-D, stereo), sim3 (monocular: with scale) or none")
      ("assoc", po::value<std::string>(),
       "tum (one to one, as evaluate_ate.py), nearest (as evo), index (KITTI); default: tum when "
       "both trajectories have stamps, else index")
      ("max-dt", po::value<double>(), "association tolerance in s (default 0.02 tum, 0.01 nearest)")
      ("frames", po::value<std::string>(),
       "the sequence's frame list (rgb.txt or times.txt): adds tracking rate and USM")
      ("lambda", po::value<double>(), "USM lambda in 1/m (default 10, or 0.1 for KITTI)")
      ("json", "print one JSON object")
      ("plot", po::value<std::string>(), "write a top view of ground truth and aligned estimate");
  return RunCommand("eval", "--gt FILE --est FILE [options]", options, args, Evaluate);
}

}  // namespace maskfarm
