#include "results/report.h"

#include "core/atomic_file.h"
#include "core/image_file.h"
#include "core/statistics.h"
#include "core/temporal_mask.h"
#include "dataset/sequence.h"
#include "results/results.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <filesystem>
#include <iostream>

namespace maskfarm {

namespace fs = std::filesystem;

namespace {

std::string Cell(const std::optional<double>& v, int decimals) {
  if (!v) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", decimals, *v);
  return text;
}

// Held-out figures first (median USM, its range over the seeds, ATE, TR, failures); the
// in-sample USM, on the seeds that chose the label, beside them.
std::string Row(const std::string& name, const MaskSummaries& m) {
  const ItemSummary& h = m.held_out;
  return "| " + name + " | " + Cell(h.usm, 3) + " | " + Cell(h.usm_min, 3) + " – " +
         Cell(h.usm_max, 3) + " | " + Cell(h.ate_rmse, 4) + " | " + Cell(h.tracking_rate, 3) +
         " | " + std::to_string(h.failures) + "/" + std::to_string(h.runs) + " | " +
         Cell(m.in_sample.usm, 3) + " |\n";
}

std::string SequenceSection(const SequenceResults& r) {
  std::string md = "## " + r.sequence.name +
                   "\n\n| | held-out USM | range over seeds | ATE RMSE | TR | failed runs | "
                   "in-sample USM |\n|---|---|---|---|---|---|---|\n";
  md += Row("never mask", r.no_mask) + Row("always mask", r.full_mask) + Row("label", r.labelled);
  if (r.oracle.held_out.runs > 0) md += Row("oracle", r.oracle);
  const auto& label = r.labelled.held_out.usm;
  const auto& never = r.no_mask.held_out.usm;
  const auto& always = r.full_mask.held_out.usm;
  char line[200];
  if (label && never && always) {
    std::snprintf(line, sizeof line, "\nheld-out label - best held-out baseline: %+.4f USM\n",
                  *label - std::max(*never, *always));
    md += line;
  }
  if (label && r.oracle.held_out.usm) {
    std::snprintf(line, sizeof line, "held-out label - oracle: %+.4f USM\n",
                  *label - *r.oracle.held_out.usm);
    md += line;
  }
  if (r.oracle_agreement) {
    std::snprintf(line, sizeof line,
                  "label agrees with the oracle on %.1f %% of frame x class decisions\n",
                  100.0 * *r.oracle_agreement);
    md += line;
  }
  std::snprintf(line, sizeof line, "noise: sigma_a %.4f (%s; the sample runs of one mask spread by %.4f, median)\n",
                r.sigma_a, r.noise == "runs" ? "measured from the runs" : "fixed", r.run_spread);
  md += line;
  md += "\nSLAM runs per stage:";
  for (const auto& [stage, runs] : r.stage_runs) md += " " + stage + " " + std::to_string(runs);
  return md + "\n";
}

// Per class: the normalised R curve, the chosen threshold, the label and the oracle, over frames.
void WritePicture(const SequenceResults& r, const fs::path& path) {
  const auto& s = r.sequence;
  const int width = 1000, panel = 170, margin = 50;
  const int classes = static_cast<int>(s.classes.size());
  cv::Mat image(40 + panel * classes, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const TemporalMask label = ParseMaskLine(r.label->mask);
  // The selection's label before refinement (the paper's, with "method": "paper").
  const TemporalMask selected =
      r.label->selected_mask.empty() ? label : ParseMaskLine(r.label->selected_mask);
  const TemporalMask oracle = r.oracle_mask.value_or(TemporalMask());
  auto x_of = [&](int f) {
    return margin + static_cast<int>((width - 2 * margin) * (f + 0.5) / s.frames);
  };
  cv::putText(image,
              s.name + ": normalised R, threshold, selected (grey), label (blue), oracle (red)",
              {margin, 26},
              cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  for (int c = 0; c < classes; ++c) {
    const int top = 40 + c * panel, plot = panel - 60;
    auto y_of = [&](double v) { return top + 10 + static_cast<int>((1.0 - v) * plot); };
    cv::rectangle(image, {margin, y_of(1.0)}, {width - margin, y_of(0.0)},
                  cv::Scalar(200, 200, 200));
    const RColumnRecord& column = r.r[static_cast<size_t>(c)];
    std::vector<cv::Point> curve;
    for (int f = 0; f < s.frames; ++f)
      curve.emplace_back(x_of(f), y_of(column.normalized[static_cast<size_t>(f)]));
    cv::polylines(image, curve, false, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
    const int chosen = r.label->chosen_candidates[static_cast<size_t>(c)];
    for (const CandidateRecord& cand : r.candidates) {
      if (cand.class_index != c || cand.index != chosen || cand.thresholds.empty()) continue;
      const double t = *std::min_element(cand.thresholds.begin(), cand.thresholds.end());
      cv::line(image, {margin, y_of(t)}, {width - margin, y_of(t)}, cv::Scalar(0, 160, 0), 1);
      cv::putText(image, "t=" + Cell(t, 2), {width - margin + 4, y_of(t) + 4},
                  cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 120, 0), 1, cv::LINE_AA);
    }
    const int band = top + plot + 18;
    for (int f = 0; f < s.frames; ++f) {
      const int x0 = x_of(f) - (width - 2 * margin) / (2 * s.frames),
                x1 = x_of(f) + (width - 2 * margin) / (2 * s.frames) + 1;
      if (selected.At(f, c)) {
        cv::rectangle(image, {x0, band}, {x1, band + 9}, cv::Scalar(150, 150, 150), cv::FILLED);
      }
      if (label.At(f, c)) {
        cv::rectangle(image, {x0, band + 12}, {x1, band + 21}, cv::Scalar(200, 90, 20), cv::FILLED);
      }
      if (oracle.frames == s.frames && oracle.classes == classes && oracle.At(f, c)) {
        cv::rectangle(image, {x0, band + 24}, {x1, band + 33}, cv::Scalar(40, 40, 220), cv::FILLED);
      }
    }
    cv::putText(image,
                s.classes[static_cast<size_t>(c)] +
                    (column.informative ? "" : " (R constant: no evidence)"),
                {margin + 4, top + 26}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  if (!WriteImageFile(path.string(), image))
    throw std::runtime_error(path.string() + ": cannot write PNG");
}

}  // namespace

std::string WriteReport(const Database& db, const std::string& out) {
  fs::create_directories(out);
  std::string md =
      "# maskfarm report\n\nMedians over each mask's runs on held-out seeds (seeds that chose "
      "nothing), with their range; the in-sample USM is on the seeds that chose the label. ATE "
      "RMSE in metres.\n\n";
  std::vector<double> ate[3], tr[3], usm[3];
  const char* names[3] = {"never mask", "always mask", "label"};
  for (const SequenceRecord& s : db.Sequences()) {
    const SequenceResults r = LoadResults(db, s);
    if (!r.label || s.stage != SequenceStage::kLabelled) {
      md += "## " + s.name + "\n\n" +
            (s.failure.empty() ? "not labelled yet (stage " + SequenceStageName(s.stage) + ")"
                               : "failed in stage " + SequenceStageName(s.stage) + ": " + s.failure) +
            "\n\n";
      continue;
    }
    md += SequenceSection(r);
    const ItemSummary* items[3] = {&r.no_mask.held_out, &r.full_mask.held_out, &r.labelled.held_out};
    for (int i = 0; i < 3; ++i) {
      if (items[i]->ate_rmse) ate[i].push_back(*items[i]->ate_rmse);
      if (items[i]->tracking_rate) tr[i].push_back(*items[i]->tracking_rate);
      if (items[i]->usm) usm[i].push_back(*items[i]->usm);
    }
    const std::string picture = s.name + ".png";
    WritePicture(r, fs::path(out) / picture);
    md += "\n![" + s.name + "](" + picture + ")\n\n";
  }
  md += "## Dataset (held-out, medians over sequences)\n\n| | ATE RMSE | TR | USM |\n|---|---|---|---|\n";
  for (int i = 0; i < 3; ++i) {
    auto median = [](const std::vector<double>& v) {
      return v.empty() ? std::optional<double>() : std::optional<double>(Median(v));
    };
    md += "| " + std::string(names[i]) + " | " + Cell(median(ate[i]), 4) + " | " +
          Cell(median(tr[i]), 3) + " | " + Cell(median(usm[i]), 3) + " |\n";
  }
  WriteFileAtomically((fs::path(out) / "report.md").string(), md);
  return md;
}

}  // namespace maskfarm
