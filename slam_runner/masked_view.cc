#include "slam_runner/masked_view.h"

#include "core/atomic_file.h"
#include "core/image_file.h"
#include "dataset/semantic_masks.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace maskfarm {

namespace fs = std::filesystem;

namespace {

std::string Stem(const std::string& path) { return fs::path(path).stem().string(); }

// Where the cache keeps frame `frame`'s file for class combination `classes`.
fs::path CachedPath(const Sequence& sequence, int frame, uint32_t classes, const MaskedViewOptions& options,
                    const std::string& suffix) {
  char combination[16];
  std::snprintf(combination, sizeof combination, "%08x", classes);
  return fs::path(options.cache_dir) / combination / (Stem(sequence.frames[static_cast<size_t>(frame)].image) + suffix);
}

// The union of the applied classes' masks, 255 inside, dilated by mask_margin; empty when none of
// them is present in the frame.
cv::Mat AppliedMask(const Sequence& sequence, int frame, uint32_t classes, const MaskedViewOptions& options) {
  cv::Mat mask;
  for (int c = 0; c < sequence.Classes(); ++c) {
    if (!(classes & (1u << c))) continue;
    const cv::Mat m = LoadClassMask(sequence, frame, c);
    if (m.empty()) continue;
    mask = mask.empty() ? (m != 0) : (mask | (m != 0));
  }
  if (mask.empty() || cv::countNonZero(mask) == 0) return cv::Mat();
  if (options.mask_margin > 0) {
    const int k = 2 * options.mask_margin + 1;
    cv::dilate(mask, mask, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(k, k)));
  }
  return mask;
}

// Writes `image` to `target` whole (concurrent workers share the cache).
void WriteCached(const fs::path& target, const cv::Mat& image) {
  fs::create_directories(target.parent_path());
  const std::string partial = PartialPath(target.string());
  if (!WriteImageFile(partial, image)) throw std::runtime_error(partial + ": cannot write masked image");
  CommitPartial(partial, target.string());
}

// A link of the view to `target`, which may be relative to our working folder. The link leads to
// its absolute path: a relative target would resolve from the link's folder, so a relative cache
// folder would leave links to nothing, and a SLAM that finds no mask runs that frame unmasked.
void Link(const std::string& target, const fs::path& link) {
  fs::create_symlink(fs::absolute(target).lexically_normal(), link);
}

}  // namespace

std::string MaskFile(const Sequence& sequence, int frame, uint32_t classes, const MaskedViewOptions& options) {
  if (classes == 0) return "";
  const fs::path target = CachedPath(sequence, frame, classes, options, ".mask.png");
  if (fs::exists(target)) return target.string();
  const cv::Mat mask = AppliedMask(sequence, frame, classes, options);
  if (mask.empty()) return "";
  WriteCached(target, mask);
  return target.string();
}

std::string MaskedImage(const Sequence& sequence, int frame, uint32_t classes,
                        const MaskedViewOptions& options) {
  const SequenceFrame& f = sequence.frames[static_cast<size_t>(frame)];
  if (classes == 0) return f.image;
  const fs::path target = CachedPath(sequence, frame, classes, options, ".png");
  if (fs::exists(target)) return target.string();
  const cv::Mat mask = AppliedMask(sequence, frame, classes, options);
  if (mask.empty()) return f.image;
  cv::Mat image = ReadImageFile(f.image, cv::IMREAD_UNCHANGED);
  if (image.empty()) throw std::runtime_error(f.image + ": missing or unreadable image");
  // A flat fill leaves corners along the mask's outline; filling with a heavy blur of the image
  // keeps the outline soft, so the detector finds nothing there either.
  cv::Mat filled;
  cv::blur(image, filled, cv::Size(61, 61));
  cv::blur(filled, filled, cv::Size(61, 61));
  filled.copyTo(image, mask);
  WriteCached(target, image);
  return target.string();
}

SequenceView WriteSequenceView(const Sequence& sequence, const TemporalMask& mask,
                               SensorMode mode, const std::string& directory,
                               const MaskedViewOptions& options) {
  const fs::path dir(directory);
  fs::create_directories(dir);
  SequenceView view;
  view.directory = dir.string();
  view.clock = {sequence.frames.empty() ? 0.0 : sequence.frames.front().stamp, options.time_scale};
  // Compressed stamps get more digits: the SLAM's are mapped back `scale` times coarser.
  const char* stamp_format = options.time_scale == 1 ? "%.6f" : "%.9f";
  const Calibration& c = sequence.calibration;
  // Per frame: the image the SLAM sees and, with mask_files, its mask ("" for none).
  std::vector<std::string> images, masks;
  if (options.mask_files) {
    view.masks = (dir / "masks").string();
    fs::create_directories(view.masks);
  }
  for (int f = 0; f < sequence.Frames(); ++f) {
    const uint32_t applied = mask.ClassBits(f);
    images.push_back(options.mask_files ? sequence.frames[static_cast<size_t>(f)].image
                                        : MaskedImage(sequence, f, applied, options));
    masks.push_back(options.mask_files ? MaskFile(sequence, f, applied, options) : "");
  }
  char stamp[32];
  if (sequence.layout == SequenceLayout::kKitti) {
    // KITTI's tools read image_0/NNNNNN.png: a folder of symlinks.
    fs::create_directories(dir / "image_0");
    fs::create_directories(dir / "image_1");
    std::string times;
    for (int f = 0; f < sequence.Frames(); ++f) {
      char name[16];
      std::snprintf(name, sizeof name, "%06d.png", f);
      Link(images[static_cast<size_t>(f)], dir / "image_0" / name);
      const std::string& mask_file = masks[static_cast<size_t>(f)];
      if (!mask_file.empty()) Link(mask_file, dir / "masks" / name);
      if (!sequence.frames[static_cast<size_t>(f)].right.empty()) {
        Link(sequence.frames[static_cast<size_t>(f)].right, dir / "image_1" / name);
      }
      std::snprintf(stamp, sizeof stamp, options.time_scale == 1 ? "%.6e\n" : "%.9e\n",
                    view.clock.View(sequence.frames[static_cast<size_t>(f)].stamp));
      times += stamp;
    }
    WriteFileAtomically(dir / "times.txt", times);
    fs::copy_file(fs::path(sequence.root) / "calib.txt", dir / "calib.txt");
    view.list = (dir / "times.txt").string();
    return view;
  }
  // TUM-style lists, plus the association file of ORB-SLAM2's rgbd_tum. They name links inside
  // the view (rgb/000000.png, ...), never the dataset's own paths: TUM's tools and ORB-SLAM2's
  // examples join folder + "/" + name and split lines at white space, which a path may hold.
  auto link = [&](const std::string& folder, int f, const std::string& target) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d", f);
    const std::string relative = folder + "/" + name + fs::path(target).extension().string();
    fs::create_directories(dir / folder);
    Link(target, dir / relative);
    return relative;
  };
  std::string rgb = "# timestamp filename\n", depth = rgb, right = rgb, association;
  for (int f = 0; f < sequence.Frames(); ++f) {
    const SequenceFrame& frame = sequence.frames[static_cast<size_t>(f)];
    std::snprintf(stamp, sizeof stamp, stamp_format, view.clock.View(frame.stamp));
    const std::string image = link("rgb", f, images[static_cast<size_t>(f)]);
    if (!masks[static_cast<size_t>(f)].empty()) {  // named as the view's image, as the kit's masked examples look
      Link(masks[static_cast<size_t>(f)], dir / "masks" / fs::path(image).filename());
    }
    rgb += std::string(stamp) + " " + image + "\n";
    if (!frame.depth.empty() && mode == SensorMode::kRgbd) {
      const std::string depth_image = link("depth", f, frame.depth);
      depth += std::string(stamp) + " " + depth_image + "\n";
      association += std::string(stamp) + " " + image + " " + stamp + " " + depth_image + "\n";
    }
    if (!frame.right.empty() && mode == SensorMode::kStereo) {
      right += std::string(stamp) + " " + link("right", f, frame.right) + "\n";
    }
  }
  WriteFileAtomically(dir / "rgb.txt", rgb);
  if (mode == SensorMode::kRgbd) {
    WriteFileAtomically(dir / "depth.txt", depth);
    WriteFileAtomically(dir / "associations.txt", association);
  }
  if (mode == SensorMode::kStereo) WriteFileAtomically(dir / "right.txt", right);
  nlohmann::json calibration = {{"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy},
                                {"width", c.width}, {"height", c.height},
                                {"depth_factor", c.depth_factor}, {"baseline", c.baseline},
                                {"distortion", c.distortion},
                                {"mode", SensorModeName(mode)}};
  WriteFileAtomically(dir / "calibration.json", calibration.dump(2) + "\n");
  view.list = (dir / (mode == SensorMode::kRgbd ? "associations.txt" : "rgb.txt")).string();
  return view;
}

}  // namespace maskfarm
