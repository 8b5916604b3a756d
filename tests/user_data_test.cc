// Your own data (docs/dataset.md, "Bring your own data"): the worked example passes maskfarm check
// and is annotated; each mistake users make is refused with one line naming the file and the
// problem, or read correctly with a warning, and a bad sequence never stops the good ones.
#include "dataset/sequence_check.h"
#include "dataset/semantic_masks.h"
#include "dataset/sequence_reader.h"
#include "db/database.h"
#include "farm_fixture.h"
#include "run_command.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <array>
#include <fstream>
#include <regex>
#include <sstream>

using namespace maskfarm;
using namespace maskfarm_test;

namespace {

std::string ShellWord(const std::string& s) { return "'" + std::regex_replace(s, std::regex("'"), "'\\''") + "'"; }

// A fresh scratch folder `name` with data/seq01: the worked example made from a small render.
fs::path UserDataset(const std::string& name) {
  const fs::path root = fs::temp_directory_path() / "maskfarm_user_data" / name;
  fs::remove_all(root);
  fs::create_directories(root / "data");
  const CommandResult made = RunCommand("bash " + std::string(MASKFARM_SOURCE_DIR) + "/docs/examples/render_as_user_data.sh " +
                                        ShellWord(SmallSequence("late-mover")) + " " + ShellWord((root / "data" / "seq01").string()));
  INFO(made.out);
  REQUIRE(made.exit_code == 0);
  return root;
}

std::string Read(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void Write(const fs::path& file, const std::string& text) { std::ofstream(file) << text; }

// The data lines of a `stamp ...` list, each through `edit` (returning "" drops the line).
void EditLines(const fs::path& file, const std::function<std::string(const std::string&, int)>& edit) {
  std::istringstream in(Read(file));
  std::string out, line;
  int index = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') {
      out += line + "\n";
      continue;
    }
    const std::string edited = edit(line, index++);
    if (!edited.empty()) out += edited + "\n";
  }
  Write(file, out);
}

// The line's first number moved by `seconds`.
std::string Shifted(const std::string& line, double seconds) {
  const size_t space = line.find(' ');
  char stamp[40];
  std::snprintf(stamp, sizeof stamp, "%.6f", std::stod(line.substr(0, space)) + seconds);
  return stamp + line.substr(space);
}

CommandResult Check(const fs::path& dataset, const std::string& more = "") {
  return RunMaskfarm("check " + ShellWord(dataset.string()) + more);
}

// The one-line verdict maskfarm check prints on stderr for an unusable sequence.
void RequireRefused(const CommandResult& r, const std::string& file, const std::string& problem) {
  INFO(r.out);
  REQUIRE(r.exit_code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("check: seq01: unusable: ") && Catch::Contains(file) && Catch::Contains(problem));
}

// A PNG with a palette (colour type 3, 8-bit indices), the way PIL and VOC-style segmenters
// write label images; stored (uncompressed) deflate blocks, so no zlib is needed.
uint32_t Crc32(const std::string& bytes) {
  uint32_t crc = 0xffffffffu;
  for (unsigned char b : bytes) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

std::string BigEndian(uint32_t v) {
  return {static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8), static_cast<char>(v)};
}

std::string Chunk(const std::string& type, const std::string& data) {
  return BigEndian(static_cast<uint32_t>(data.size())) + type + data + BigEndian(Crc32(type + data));
}

void WritePalettePng(const fs::path& file, const cv::Mat& indices, const std::vector<cv::Vec3b>& rgb_palette) {
  std::string raw;
  for (int y = 0; y < indices.rows; ++y) {
    raw += '\0';  // filter: none
    raw.append(reinterpret_cast<const char*>(indices.ptr(y)), static_cast<size_t>(indices.cols));
  }
  std::string zlib = "\x78\x01";
  uint32_t a = 1, b = 0;
  for (unsigned char c : raw) a = (a + c) % 65521, b = (b + a) % 65521;
  for (size_t at = 0; at < raw.size(); at += 65535) {
    const size_t n = std::min<size_t>(65535, raw.size() - at);
    zlib += static_cast<char>(at + n == raw.size() ? 1 : 0);
    zlib += {static_cast<char>(n & 0xff), static_cast<char>(n >> 8), static_cast<char>(~n & 0xff), static_cast<char>((~n >> 8) & 0xff)};
    zlib += raw.substr(at, n);
  }
  zlib += BigEndian((b << 16) | a);
  std::string palette;
  for (const cv::Vec3b& c : rgb_palette) palette += {static_cast<char>(c[0]), static_cast<char>(c[1]), static_cast<char>(c[2])};
  const std::string ihdr = BigEndian(static_cast<uint32_t>(indices.cols)) + BigEndian(static_cast<uint32_t>(indices.rows)) +
                           std::string("\x08\x03\x00\x00\x00", 5);
  std::ofstream(file, std::ios::binary) << std::string("\x89PNG\r\n\x1a\n", 8) << Chunk("IHDR", ihdr)
                                        << Chunk("PLTE", palette) << Chunk("IDAT", zlib) << Chunk("IEND", "");
}

}  // namespace

TEST_CASE("the worked example passes maskfarm check and is annotated", "[user-data]") {
  const fs::path root = UserDataset("example");
  const CommandResult check = Check(root / "data");
  INFO(check.out);
  REQUIRE(check.exit_code == 0);
  REQUIRE_THAT(check.out, Catch::Contains("seq01: usable") && Catch::Contains("covers 100 % of the frames") &&
                              Catch::Contains("class dynamic: mask files for 90 frames"));
  const CommandResult json = Check(root / "data", " --json");
  const auto report = nlohmann::json::parse(json.out.substr(0, json.out.rfind('}') + 1));
  REQUIRE(report["sequences"][0]["usable"] == true);
  REQUIRE(report["sequences"][0]["groundtruth"]["coverage"] == 1.0);

  Write(root / "farm.json", kSmallConfig);
  const CommandResult r = RunMaskfarm("annotate " + (root / "data").string() + " --db " + (root / "labels.sqlite").string() +
                                      " --config " + (root / "farm.json").string() + " --jobs 2 --quiet");
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  const Database db((root / "labels.sqlite").string(), Database::Mode::kReadOnly);
  REQUIRE(db.FindSequence("seq01")->stage == SequenceStage::kLabelled);
  REQUIRE(db.FindSequence("seq01")->dataset_root == (root / "data").string());
}

TEST_CASE("maskfarm check passes every synthetic scene the tests render, in every layout and mode", "[user-data]") {
  const fs::path root = fs::temp_directory_path() / "maskfarm_user_data" / "scenes";
  fs::remove_all(root);
  fs::create_directories(root);
  std::vector<std::string> scenes;
  for (const char* scenario : {"inversion", "static-dominant", "late-mover", "late-mover-near", "two-class"}) {
    scenes.push_back(SyntheticSequence(scenario, "rgbd"));
  }
  for (const char* mode : {"stereo", "mono"}) scenes.push_back(SyntheticSequence("static", mode));
  scenes.push_back(StaticEurocSequence());
  scenes.push_back(SmallEurocSequence());
  for (const std::string& scene : scenes) fs::create_directory_symlink(scene, root / fs::path(scene).filename());
  const CommandResult r = Check(root);
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  REQUIRE_THAT(r.out, Catch::Contains(std::to_string(scenes.size()) + " of " + std::to_string(scenes.size()) + " sequence(s) usable"));
  REQUIRE_THAT(r.out, !Catch::Contains("warning"));
}

TEST_CASE("masks named other than the frames are refused, naming what was found", "[user-data]") {
  const fs::path root = UserDataset("mask-names");
  const fs::path masks = root / "data" / "seq01" / "masks" / "dynamic";
  int i = 0;
  std::vector<fs::path> files(fs::directory_iterator(masks), fs::directory_iterator{});
  std::sort(files.begin(), files.end());
  for (const fs::path& file : files) {
    char name[16];
    std::snprintf(name, sizeof name, "%06d.png", i++);
    fs::rename(file, masks / name);
  }
  RequireRefused(Check(root / "data"), masks.string(), "no file is a frame's mask");
  REQUIRE_THAT(Check(root / "data").out, Catch::Contains("found 000000.png, 000001.png, 000002.png, ..."));
  // JPEG masks: the same.
  for (const fs::path& file : std::vector<fs::path>(fs::directory_iterator(masks), fs::directory_iterator{})) {
    fs::rename(file, fs::path(file).replace_extension(".jpg"));
  }
  RequireRefused(Check(root / "data"), masks.string(), "found 000000.jpg");
}

TEST_CASE("ground truth on another clock, or covering a third of the frames, is refused", "[user-data]") {
  const fs::path root = UserDataset("clock");
  const fs::path gt = root / "data" / "seq01" / "groundtruth.txt";
  const std::string original = Read(gt);
  EditLines(gt, [](const std::string& line, int) { return Shifted(line, 1000); });
  const CommandResult clock = Check(root / "data");
  RequireRefused(clock, gt.string(), "within 0.02 s of 0 of 90 frames");
  REQUIRE_THAT(clock.out, Catch::Contains("its first stamp is 1000") && Catch::Contains("one clock?"));

  Write(gt, original);
  EditLines(gt, [](const std::string& line, int i) { return i < 30 ? line : std::string(); });
  RequireRefused(Check(root / "data"), gt.string(), "within 0.02 s of 30 of 90 frames (33.3 %), at least 90 % needed");
  REQUIRE(Check(root / "data", " --min-gt-coverage 0.3").exit_code == 0);
  REQUIRE(Check(root / "data", " --min-gt-coverage 2").exit_code == 2);
}

TEST_CASE("non-finite or unsorted ground truth is refused before anything is run", "[user-data]") {
  const fs::path root = UserDataset("bad-gt");
  const fs::path gt = root / "data" / "seq01" / "groundtruth.txt";
  const std::string original = Read(gt);
  EditLines(gt, [](const std::string& line, int i) { return i == 5 ? line.substr(0, line.find(' ')) + " nan 0 0 0 0 0 1" : line; });
  RequireRefused(Check(root / "data"), gt.string() + ":", "not a finite number");
  Write(gt, original);
  EditLines(gt, [](const std::string& line, int i) { return i == 5 ? Shifted(line, -1) : line; });
  RequireRefused(Check(root / "data"), gt.string() + ":", "sorted");
}

TEST_CASE("hidden and stray mask folders: skipped with a warning, or refused", "[user-data]") {
  const fs::path root = UserDataset("stray");
  const fs::path masks = root / "data" / "seq01" / "masks";
  fs::create_directories(masks / ".ipynb_checkpoints");
  fs::copy(masks / "dynamic", masks / ".ipynb_checkpoints" / "dynamic");
  const CommandResult hidden = Check(root / "data");
  INFO(hidden.out);
  REQUIRE(hidden.exit_code == 0);
  REQUIRE_THAT(hidden.out, Catch::Contains(".ipynb_checkpoints: hidden folder skipped"));
  REQUIRE(ReadSequence((root / "data" / "seq01").string()).classes == std::vector<std::string>{"dynamic"});

  fs::create_directories(masks / "person_vis");
  RequireRefused(Check(root / "data"), (masks / "person_vis").string(), "the folder is empty");
  Write(masks / "person_vis" / "overlay_0001.jpg", "not a mask");
  RequireRefused(Check(root / "data"), (masks / "person_vis").string(), "found overlay_0001.jpg");
}

TEST_CASE("classes.json must be an object of label ids, and palette label images are read as ids", "[user-data]") {
  const fs::path root = UserDataset("labels");
  const fs::path seq = root / "data" / "seq01";
  // The class masks as one label image per frame, as VOC-style segmenters write them: palette
  // PNGs whose index 0 is background and 15 is the class (VOC's "person").
  fs::create_directories(seq / "labels");
  std::vector<cv::Vec3b> palette(21, cv::Vec3b(0, 0, 0));
  for (int i = 1; i < 21; ++i) palette[static_cast<size_t>(i)] = cv::Vec3b(static_cast<uchar>(i * 12), 128, static_cast<uchar>(255 - i * 12));
  const Sequence with_masks = ReadSequence(seq.string());
  long pixels = 0;
  for (int f = 0; f < with_masks.Frames(); ++f) {
    const cv::Mat mask = LoadClassMask(with_masks, f, 0);
    cv::Mat ids = cv::Mat::zeros(mask.size(), CV_8U);
    ids.setTo(15, mask);
    pixels += cv::countNonZero(mask);
    WritePalettePng(seq / "labels" / fs::path(with_masks.frames[static_cast<size_t>(f)].image).filename(), ids, palette);
  }
  fs::remove_all(seq / "masks");
  Write(seq / "classes.json", R"(["background", "person"])");
  RequireRefused(Check(root / "data"), (seq / "classes.json").string(), "expected an object");

  Write(seq / "classes.json", R"({"15": "person"})");
  const CommandResult ok = Check(root / "data");
  INFO(ok.out);
  REQUIRE(ok.exit_code == 0);
  const Sequence labelled = ReadSequence(seq.string());
  REQUIRE(labelled.classes == std::vector<std::string>{"person"});
  long read = 0;
  for (int f = 0; f < labelled.Frames(); ++f) read += cv::countNonZero(LoadClassMask(labelled, f, 0));
  REQUIRE(read == pixels);  // every pixel of index 15, and nothing else
  REQUIRE(pixels > 0);
}

TEST_CASE("an unknown calibration key is refused with the key it was meant to be", "[user-data]") {
  const fs::path root = UserDataset("calibration");
  const fs::path calibration = root / "data" / "seq01" / "calibration.json";
  std::string text = Read(calibration);
  text.replace(text.find("\"depth_factor\""), 14, "\"depth_scale\"");
  Write(calibration, text);
  RequireRefused(Check(root / "data"), calibration.string(), "unknown key \"depth_scale\" (did you mean \"depth_factor\"?)");
  // Depth in another unit by a factor that no room has (1 value per metre: kilometres away).
  text.replace(text.find("\"depth_scale\""), 13, "\"depth_factor\"");
  text.replace(text.find("5000"), 4, "1");
  Write(calibration, text);
  RequireRefused(Check(root / "data"), "depth", "m with depth_factor 1: another unit?");
}

TEST_CASE("frames with no depth are refused unless allowed, then exported with their list lines", "[user-data]") {
  const fs::path root = UserDataset("dropped");
  const fs::path depth = root / "data" / "seq01" / "depth.txt";
  EditLines(depth, [](const std::string& line, int i) { return i == 10 || i == 11 ? std::string() : line; });
  RequireRefused(Check(root / "data"), (root / "data" / "seq01" / "rgb.txt").string(),
                 "2 listed frame(s) left out, first line 13");
  REQUIRE(Check(root / "data", " --allow-dropped-frames").exit_code == 0);

  Write(root / "farm.json", kSmallConfig);
  const std::string annotate = "annotate " + (root / "data").string() + " --db " + (root / "labels.sqlite").string() +
                               " --config " + (root / "farm.json").string() + " --jobs 2 --quiet";
  REQUIRE(RunMaskfarm(annotate).exit_code == 1);
  REQUIRE(RunMaskfarm(annotate + " --allow-dropped-frames").exit_code == 0);
  REQUIRE(RunMaskfarm("export --db " + (root / "labels.sqlite").string() + " --format csv --out " + (root / "out").string()).exit_code == 0);
  std::istringstream csv(Read(root / "out" / "seq01.csv"));
  std::string line;
  std::vector<std::string> list_lines;
  std::getline(csv, line);
  while (std::getline(csv, line)) list_lines.push_back(line.substr(line.find(',') + 1, line.find(',', line.find(',') + 1) - line.find(',') - 1));
  REQUIRE(list_lines.size() == 88);
  REQUIRE(list_lines[9] == "12");  // rgb.txt: two comment lines, then frames 0..9 on lines 3..12
  REQUIRE(list_lines[10] == "15");  // lines 13 and 14 had no depth
}

TEST_CASE("one bad sequence never stops the good ones, and status says why it was skipped", "[user-data]") {
  const fs::path root = UserDataset("mixed");
  // Two folders named seq01, one a year below the other: two sequences, named by their paths.
  fs::create_directories(root / "data" / "2023");
  fs::create_directories(root / "data" / "2024");
  fs::rename(root / "data" / "seq01", root / "data" / "2023" / "seq01");
  fs::copy(root / "data" / "2023" / "seq01", root / "data" / "2024" / "seq01", fs::copy_options::recursive);
  const fs::path bad_gt = root / "data" / "2024" / "seq01" / "groundtruth.txt";
  EditLines(bad_gt, [](const std::string& line, int) { return Shifted(line, 1000); });
  Write(root / "farm.json", kSmallConfig);
  const std::string annotate = "annotate " + (root / "data").string() + " --db " + (root / "labels.sqlite").string() +
                               " --config " + (root / "farm.json").string() + " --jobs 2";
  const CommandResult r = RunMaskfarm(annotate);
  INFO(r.out);
  REQUIRE(r.exit_code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("annotate: skipped 2024/seq01: unusable: " + bad_gt.string()));
  REQUIRE_THAT(r.out, Catch::Contains("2023/seq01 labelled"));
  REQUIRE_THAT(r.out, Catch::Contains("1 of 2 sequence(s) skipped as unusable (2024/seq01"));
  const Database db((root / "labels.sqlite").string(), Database::Mode::kReadOnly);
  REQUIRE(db.FindSequence("2023/seq01")->stage == SequenceStage::kLabelled);
  REQUIRE_FALSE(db.FindSequence("2024/seq01"));
  const CommandResult status = RunMaskfarm("status --db " + (root / "labels.sqlite").string());
  REQUIRE_THAT(status.out, Catch::Contains("2024/seq01") && Catch::Contains("skipped") && Catch::Contains("one clock?"));
  // The export writes both years' files apart.
  REQUIRE(RunMaskfarm("export --db " + (root / "labels.sqlite").string() + " --out " + (root / "out").string()).exit_code == 0);
  REQUIRE(fs::exists(root / "out" / "2023" / "seq01.json"));

  // Fixed, the sequence is annotated by the same command; the skip is gone.
  EditLines(bad_gt, [](const std::string& line, int) { return Shifted(line, -1000); });
  const CommandResult fixed = RunMaskfarm(annotate + " --quiet");
  INFO(fixed.out);
  REQUIRE(fixed.exit_code == 0);
  REQUIRE(Database((root / "labels.sqlite").string(), Database::Mode::kReadOnly).Skipped().empty());

  // Names that are not there are usage errors.
  REQUIRE(RunMaskfarm(annotate + " --redo nothere").exit_code == 2);
  REQUIRE(RunMaskfarm(annotate + " --sequences ,").exit_code == 2);
  REQUIRE(RunMaskfarm(annotate + " --sequences seq01").exit_code == 2);
  REQUIRE(RunMaskfarm("check " + (root / "data").string() + " --sequences nothere").exit_code == 2);
}

TEST_CASE("a sequence the SLAM cannot track is not labelled: its runs are lost", "[user-data]") {
  const fs::path root = fs::temp_directory_path() / "maskfarm_user_data" / "tiny";
  fs::remove_all(root);
  REQUIRE(RunMaskfarm("synth --out " + (root / "data" / "tiny").string() +
                      " --scenario late-mover --seed 2 --frames 60 --size 160x120").exit_code == 0);
  // Shot with the lens cap on: valid images without a corner, which no SLAM can track. (Until
  // 2026-12-21 the small render alone did it, under orbvo's start rule of 200 selected features;
  // ORB-SLAM2's 500 keypoints, which orbvo now counts, pass on it, and orbvo tracks it.)
  for (const auto& image : fs::directory_iterator(root / "data" / "tiny" / "rgb")) {
    REQUIRE(cv::imwrite(image.path().string(), cv::Mat(120, 160, CV_8UC3, cv::Scalar(90, 90, 90))));
  }
  Write(root / "farm.json", kSmallConfig);
  const CommandResult r = RunMaskfarm("annotate " + (root / "data").string() + " --db " + (root / "labels.sqlite").string() +
                                      " --config " + (root / "farm.json").string() + " --jobs 2 --quiet");
  INFO(r.out);
  REQUIRE(r.exit_code == 1);
  REQUIRE_THAT(r.out, Catch::Contains("no evidence to label on"));
  const Database db((root / "labels.sqlite").string(), Database::Mode::kReadOnly);
  REQUIRE(db.FindSequence("tiny")->stage != SequenceStage::kLabelled);
  REQUIRE_FALSE(db.FindLabel("tiny"));
  for (const RunRecord& run : db.Runs("tiny")) REQUIRE(run.status == RunStatus::kLost);
}

TEST_CASE("a second dataset annotated into one database keeps the first one's paths", "[user-data]") {
  const fs::path root = UserDataset("two-datasets");
  fs::create_directories(root / "other");
  fs::copy(root / "data" / "seq01", root / "other" / "seq02", fs::copy_options::recursive);
  Write(root / "farm.json", kSmallConfig);
  for (const char* dataset : {"data", "other"}) {
    REQUIRE(RunMaskfarm("annotate " + (root / dataset).string() + " --db " + (root / "labels.sqlite").string() +
                        " --config " + (root / "farm.json").string() + " --jobs 2 --quiet").exit_code == 0);
  }
  REQUIRE(RunMaskfarm("export --db " + (root / "labels.sqlite").string() + " --out " + (root / "out").string()).exit_code == 0);
  for (const char* name : {"seq01", "seq02"}) {
    const auto j = nlohmann::json::parse(Read(root / "out" / (std::string(name) + ".json")));
    for (const auto& image : j["images"]) REQUIRE(fs::exists(image.get<std::string>()));
  }
  // Moved away, the export fails naming the first image that is not there.
  fs::rename(root / "data", root / "moved");
  const CommandResult moved = RunMaskfarm("export --db " + (root / "labels.sqlite").string() + " --out " + (root / "out2").string());
  REQUIRE(moved.exit_code == 1);
  REQUIRE_THAT(moved.out, Catch::Contains((root / "data" / "seq01" / "rgb").string()) && Catch::Contains("no such image"));
  REQUIRE_FALSE(fs::exists(root / "out2" / "seq02.json"));  // nothing half-written
}

TEST_CASE("links and hidden folders neither break the scan nor find a sequence twice", "[user-data]") {
  const fs::path root = UserDataset("links");
  const fs::path data = root / "data";
  fs::create_directory_symlink(data, data / "parent-link");
  fs::create_directories(data / "loop");
  fs::create_directory_symlink(data / "loop" / "b", data / "loop" / "a");
  fs::create_directory_symlink(data / "loop" / "a", data / "loop" / "b");
  fs::create_directory_symlink(data / "seq01", data / "same-as-seq01");
  fs::create_directories(data / ".hidden");
  fs::copy(data / "seq01", data / ".hidden" / "seq01", fs::copy_options::recursive);
  const DatasetScan scan = ScanDataset(data.string());
  REQUIRE(scan.sequences.size() == 1);
  REQUIRE(scan.sequences[0].name == "seq01");  // its real name, not the link's
  REQUIRE(std::any_of(scan.warnings.begin(), scan.warnings.end(),
                      [](const std::string& w) { return w.find("same-as-seq01: a second name of") != std::string::npos; }));
  const CommandResult r = Check(data);
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  REQUIRE_THAT(r.out, Catch::Contains(".hidden: hidden folder skipped") && Catch::Contains("1 of 1 sequence(s) usable"));
}

TEST_CASE("EuRoC: cam1 rows past cam0's frames are left out, and a missing cam1 image is an error", "[user-data]") {
  const fs::path root = fs::temp_directory_path() / "maskfarm_user_data" / "euroc";
  fs::remove_all(root);
  fs::create_directories(root);
  fs::copy(SmallEurocSequence(), root / "V1", fs::copy_options::recursive);
  const fs::path cam1 = root / "V1" / "mav0" / "cam1";
  std::string list = Read(cam1 / "data.csv");
  for (int i = 1; i <= 4; ++i) {
    const std::string stamp = std::to_string(3966666667LL + i * 33333333LL);
    list += stamp + "," + stamp + ".png\n";
  }
  Write(cam1 / "data.csv", list);
  const Sequence s = ReadSequence((root / "V1").string());
  REQUIRE(s.rig);
  REQUIRE(s.frames.back().right == (cam1 / "data" / "3966666667.png").string());
  REQUIRE_THAT(s.warnings.at(0), Catch::Contains("4 row(s) at no cam0 stamp left out"));
  fs::remove(cam1 / "data" / "1033333333.png");
  REQUIRE_THROWS_WITH(ReadSequence((root / "V1").string()),
                      Catch::Contains((cam1 / "data" / "1033333333.png").string() + ": missing image"));
}
