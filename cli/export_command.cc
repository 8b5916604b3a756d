#include "cli/command_line.h"
#include "results/label_export.h"

#include <iostream>

namespace maskfarm {

namespace po = boost::program_options;

int ExportCommand(const std::vector<std::string>& args) {
  po::options_description options("export options");
  options.add_options()
      ("db", po::value<std::string>()->required(), "annotation database")
      ("out", po::value<std::string>()->required(), "output folder")
      ("format", po::value<std::string>()->default_value("json"), "json, csv or npy")
      ("training-index", "also write <sequence>.index.json: 49 past frames + frame k, per k >= 49")
      ("seed", po::value<unsigned long long>()->default_value(0), "seed of the training index")
      ("classes", po::value<std::string>(), "the files' column order, comma-separated (default: every sequence's classes as they first appear)")
      ("dataset-root", po::value<std::string>(), "where the dataset is now, if it moved since annotate (image paths start there)");
  return RunCommand("export", "--db FILE --out DIR --format json|csv|npy", options, args,
                    [](const po::variables_map& v) {
                      ExportOptions e;
                      e.format = ParseOption(v, "format", ParseLabelFormat);
                      e.out = v["out"].as<std::string>();
                      e.training_index = v.count("training-index") > 0;
                      e.seed = v["seed"].as<unsigned long long>();
                      if (v.count("classes")) e.classes = SplitNames("classes", v["classes"].as<std::string>());
                      if (v.count("dataset-root")) e.dataset_root = v["dataset-root"].as<std::string>();
                      const Database db(v["db"].as<std::string>(), Database::Mode::kReadOnly);
                      const int written = ExportLabels(db, e);
                      std::cerr << "export: " << written << " sequence(s) -> " << e.out << "\n";
                      return kExitOk;
                    });
}

}  // namespace maskfarm
