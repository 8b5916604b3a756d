// orbslam2_server: ORB-SLAM2 as a maskfarm SLAM server (docs/farm.md, "The server backend").
//
// Copyright (C) 2026 the maskfarm authors. This program links ORB-SLAM2 and is free software
// under the GNU General Public License, version 3 or later (COPYING beside this file); it is
// built on its own and never linked into maskfarm, which talks to it over stdin/stdout.
//
// usage: orbslam2_server VOCABULARY SETTINGS rgbd|mono|stereo
//   SETTINGS: an ORB-SLAM2 settings YAML, or "auto": written from each run's view's
//   calibration.json with the ORB parameters of the kit's calib_to_yaml.py (1000 features,
//   scale 1.2, 8 levels, FAST 20/7, ThDepth 40, bf 40 for RGB-D, baseline x fx for stereo).
//   ORBSLAM2_SERVER_FEATURES=N: N features instead of 1000, to measure how far ORB-SLAM2's own
//   ranking of masks moves under a small change (ablations.sh writes such configs).
//
// The vocabulary is loaded and ORB-SLAM2's threads started once (at the first run with "auto");
// between runs the system is reset as a fresh one starts: map, keyframe database, local mapping,
// loop closing, and the tracker's motion model and relocalisation counter, which ORB-SLAM2's own
// Reset() keeps (and, after ORB-SLAM2's own reset within a run, the motion model, where the
// examples crash). No frame waits for its stamp. Every tracked frame's pose is saved, monocular
// too (the examples save monocular keyframes only). Masks come from the view (VIEW/masks/<rgb file>,
// nonzero = drop features there), as the kit's masked examples take them.
//
// ORBSLAM2_SERVER_TRACE=FILE: appends, per run, a line `run OUTPUT` and then per frame
// `frame keypoints inliers tracked_close untracked_close points_made keyframes_made state
// mapping_idle reference ref_matches ref_points ref_own ref_own_seen ref_own_far_seen`: the counts
// NeedNewKeyFrame decides on (points_made: those a keyframe made on this frame; mapping_idle:
// local mapping accepts keyframes, as the next frame will find it; reference: the frame's
// reference keyframe, its points seen by enough keyframes, nRefMatches, and all its points; then
// those of its points it made itself, by CreateNewKeyFrame or local mapping's CreateNewMapPoints,
// how many of them nRefMatches counts, and how many of those lie beyond ThDepth), then
// `local_keyframes local_points in_view first_stage_inliers local_search_inliers outliers`, the local
// map TrackLocalMap searched and what its matches came from (LocalMapCounts), to see where orbvo
// and ORB-SLAM2 part (bench/compare_runs.py shows where their poses do). orbvo's trace
// (proxy_fidelity --trajectories) has the same columns, local mapping always idle.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <System.h>

#include <sys/stat.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <future>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace {

// ORB-SLAM2 keeps what a reset between runs needs private. An explicit instantiation may name a
// private member (the standard allows it there), which gives a pointer to it without editing
// ORB-SLAM2 or redefining access keywords.
template <typename Tag, typename Tag::type member>
struct Expose {
  friend typename Tag::type Get(Tag) { return member; }
};
struct TrackerOf { using type = ORB_SLAM2::Tracking* ORB_SLAM2::System::*; friend type Get(TrackerOf); };
struct LocalMapperOf { using type = ORB_SLAM2::LocalMapping* ORB_SLAM2::System::*; friend type Get(LocalMapperOf); };
struct LoopCloserOf { using type = ORB_SLAM2::LoopClosing* ORB_SLAM2::System::*; friend type Get(LoopCloserOf); };
struct VelocityOf { using type = cv::Mat ORB_SLAM2::Tracking::*; friend type Get(VelocityOf); };
struct LastRelocOf { using type = unsigned int ORB_SLAM2::Tracking::*; friend type Get(LastRelocOf); };
struct LastFrameOf { using type = ORB_SLAM2::Frame ORB_SLAM2::Tracking::*; friend type Get(LastFrameOf); };
struct NewKeyFramesOf { using type = bool (ORB_SLAM2::LocalMapping::*)(); friend type Get(NewKeyFramesOf); };
struct ResetRequestedOf { using type = bool ORB_SLAM2::System::*; friend type Get(ResetRequestedOf); };
struct SensorOf { using type = ORB_SLAM2::System::eSensor ORB_SLAM2::System::*; friend type Get(SensorOf); };
struct TrackerMapOf { using type = ORB_SLAM2::Map* ORB_SLAM2::Tracking::*; friend type Get(TrackerMapOf); };
struct LocalPointsOf {
  using type = std::vector<ORB_SLAM2::MapPoint*> ORB_SLAM2::Tracking::*;
  friend type Get(LocalPointsOf);
};
struct LocalKeyFramesOf {
  using type = std::vector<ORB_SLAM2::KeyFrame*> ORB_SLAM2::Tracking::*;
  friend type Get(LocalKeyFramesOf);
};
template struct Expose<TrackerOf, &ORB_SLAM2::System::mpTracker>;
template struct Expose<LocalMapperOf, &ORB_SLAM2::System::mpLocalMapper>;
template struct Expose<LoopCloserOf, &ORB_SLAM2::System::mpLoopCloser>;
template struct Expose<VelocityOf, &ORB_SLAM2::Tracking::mVelocity>;
template struct Expose<LastRelocOf, &ORB_SLAM2::Tracking::mnLastRelocFrameId>;
template struct Expose<LastFrameOf, &ORB_SLAM2::Tracking::mLastFrame>;
template struct Expose<NewKeyFramesOf, &ORB_SLAM2::LocalMapping::CheckNewKeyFrames>;
template struct Expose<ResetRequestedOf, &ORB_SLAM2::System::mbReset>;
template struct Expose<SensorOf, &ORB_SLAM2::System::mSensor>;
template struct Expose<TrackerMapOf, &ORB_SLAM2::Tracking::mpMap>;
template struct Expose<LocalPointsOf, &ORB_SLAM2::Tracking::mvpLocalMapPoints>;
template struct Expose<LocalKeyFramesOf, &ORB_SLAM2::Tracking::mvpLocalKeyFrames>;

struct Frame {
  double stamp = 0;
  std::string image, depth, right, mask;
};

struct Run {
  unsigned long long seed = 0;
  std::string view, list, output;
};

std::vector<std::string> Split(const std::string& line, char separator) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  for (std::string field; std::getline(in, field, separator);) fields.push_back(field);
  return fields;
}

bool Exists(const std::string& path) { return std::ifstream(path).good(); }

// Whether the folder holds an entry of that name, a link that leads nowhere included.
bool Listed(const std::string& path) {
  struct stat entry;
  return lstat(path.c_str(), &entry) == 0;
}

std::string FileName(const std::string& path) { return path.substr(path.find_last_of('/') + 1); }

// The view's frames: the list maskfarm gives (the TUM association file for RGB-D, rgb.txt
// otherwise), right.txt for stereo, and the masks folder when the view has one.
std::vector<Frame> ReadFrames(const Run& run, ORB_SLAM2::System::eSensor sensor) {
  std::ifstream in(run.list);
  if (!in) throw std::runtime_error(run.list + ": cannot open the frame list");
  std::vector<Frame> frames;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream tokens(line);
    Frame f;
    std::string depth_stamp;
    tokens >> f.stamp >> f.image;
    if (sensor == ORB_SLAM2::System::RGBD) tokens >> depth_stamp >> f.depth;
    if (f.image.empty() || (sensor == ORB_SLAM2::System::RGBD && f.depth.empty())) {
      throw std::runtime_error(run.list + ": a line without its files: " + line);
    }
    f.image = run.view + "/" + f.image;
    if (!f.depth.empty()) f.depth = run.view + "/" + f.depth;
    const std::string mask = run.view + "/masks/" + FileName(f.image);
    if (Listed(mask)) {  // a mask that is there but cannot be read must not run as no mask
      if (!Exists(mask)) throw std::runtime_error(mask + ": unreadable mask (a broken link?)");
      f.mask = mask;
    }
    frames.push_back(f);
  }
  if (sensor == ORB_SLAM2::System::STEREO) {
    std::ifstream right(run.view + "/right.txt");
    size_t i = 0;
    for (std::string line; std::getline(right, line);) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream tokens(line);
      double stamp;
      std::string file;
      tokens >> stamp >> file;
      if (i < frames.size()) frames[i].right = run.view + "/" + file;
      ++i;
    }
    if (i != frames.size()) throw std::runtime_error(run.view + "/right.txt: not one right image per frame");
  }
  if (frames.empty()) throw std::runtime_error(run.list + ": no frame");
  return frames;
}

// ORB-SLAM2 settings from a maskfarm calibration.json (the few keys it needs; the file is
// maskfarm's own, written by the view: flat, numbers and one string).
std::string SettingsFromCalibration(const std::string& calibration, ORB_SLAM2::System::eSensor sensor) {
  std::ifstream in(calibration);
  if (!in) throw std::runtime_error(calibration + ": cannot open");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto number = [&](const std::string& key, double fallback) {
    const size_t at = text.find("\"" + key + "\"");
    if (at == std::string::npos) return fallback;
    return std::stod(text.substr(text.find(':', at) + 1));
  };
  const double fx = number("fx", 0), baseline = number("baseline", 0);
  if (!(fx > 0)) throw std::runtime_error(calibration + ": no fx");
  int features = 1000;
  if (const char* n = std::getenv("ORBSLAM2_SERVER_FEATURES")) {
    features = std::atoi(n);
    if (features <= 0) throw std::runtime_error(std::string("ORBSLAM2_SERVER_FEATURES: not a count: ") + n);
  }
  std::ostringstream yaml;
  yaml << "%YAML:1.0\n"
       << "Camera.fx: " << fx << "\nCamera.fy: " << number("fy", 0) << "\nCamera.cx: " << number("cx", 0)
       << "\nCamera.cy: " << number("cy", 0) << "\nCamera.k1: 0.0\nCamera.k2: 0.0\nCamera.p1: 0.0\nCamera.p2: 0.0"
       << "\nCamera.width: " << number("width", 0) << "\nCamera.height: " << number("height", 0)
       << "\nCamera.fps: " << number("fps", 30)
       << "\nCamera.bf: " << (sensor == ORB_SLAM2::System::STEREO ? baseline * fx : 40.0)
       << "\nCamera.RGB: 0\nThDepth: 40.0\nDepthMapFactor: " << number("depth_factor", 5000)
       << "\nORBextractor.nFeatures: " << features << "\nORBextractor.scaleFactor: 1.2\nORBextractor.nLevels: 8"
       << "\nORBextractor.iniThFAST: 20\nORBextractor.minThFAST: 7\n";
  return yaml.str();
}

class Server {
 public:
  Server(std::string vocabulary, std::string settings, ORB_SLAM2::System::eSensor sensor)
      : vocabulary_(std::move(vocabulary)), settings_(std::move(settings)), sensor_(sensor) {
    if (settings_ != "auto") slam_ = std::make_unique<ORB_SLAM2::System>(vocabulary_, settings_, sensor_, false);
  }
  ~Server() {
    if (slam_) slam_->Shutdown();
  }

  void Do(const Run& run) {
    const auto start = std::chrono::steady_clock::now();
    Prepare(run);
    const std::vector<Frame> frames = ReadFrames(run, sensor_);
    DUtils::Random::SeedRand(static_cast<int>(run.seed % 2147483647ULL));
    double tracking = 0;
    std::string at = "the start";
    if (const char* trace = std::getenv("ORBSLAM2_SERVER_TRACE")) {
      if (!trace_.is_open()) trace_.open(trace, std::ios::app);
      trace_ << "run " << run.output << '\n';
    }
    try {
      tracking = TrackAll(frames, at);
      at = "the end";
      WaitForMapping();
      SaveTrajectory(run.output);
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string(e.what()) + " (at " + at + ")");  // and the server ends: main
    }
    // Whole runs in the trace, should ORB-SLAM2 crash in a later one.
    if (trace_.is_open()) trace_.flush();
    Reset();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cerr << "orbslam2_server: run of " << frames.size() << " frames: tracking " << tracking << " s, wall " << wall
              << " s\n";
  }

 private:
  // With "auto", the system starts on the first run, from its view's calibration; a view of
  // another calibration (another sequence) starts it again.
  void Prepare(const Run& run) {
    if (settings_ != "auto") return;
    const std::string yaml = SettingsFromCalibration(run.view + "/calibration.json", sensor_);
    if (slam_ && yaml == yaml_) return;
    if (slam_) slam_->Shutdown();
    yaml_ = yaml;
    const std::string path = run.output + ".settings.yaml";
    std::ofstream(path) << yaml_;
    slam_ = std::make_unique<ORB_SLAM2::System>(vocabulary_, path, sensor_, false);
  }

  struct Images {
    cv::Mat image, depth, right, mask;
  };

  Images Load(const Frame& f) const {
    Images in;
    in.image = cv::imread(f.image, cv::IMREAD_UNCHANGED);
    if (in.image.empty()) throw std::runtime_error(f.image + ": unreadable image");
    if (!f.mask.empty()) {
      in.mask = cv::imread(f.mask, cv::IMREAD_GRAYSCALE);
      if (in.mask.empty()) throw std::runtime_error(f.mask + ": unreadable mask");
    }
    if (sensor_ == ORB_SLAM2::System::RGBD) {
      in.depth = cv::imread(f.depth, cv::IMREAD_UNCHANGED);
      if (in.depth.empty()) throw std::runtime_error(f.depth + ": unreadable depth image");
    } else if (sensor_ == ORB_SLAM2::System::STEREO) {
      in.right = cv::imread(f.right, cv::IMREAD_UNCHANGED);
      if (in.right.empty()) throw std::runtime_error(f.right + ": unreadable right image");
    }
    return in;
  }

  // Tracks every frame; the next frame's images are decoded while this one is tracked (decoding
  // three PNGs costs a quarter of a frame's tracking). Returns the seconds spent in ORB-SLAM2.
  double TrackAll(const std::vector<Frame>& frames, std::string& at) {
    double tracking = 0;
    auto load = [&](size_t i) { return std::async(std::launch::async, [this, &frames, i] { return Load(frames[i]); }); };
    std::future<Images> next = load(0);
    for (size_t i = 0; i < frames.size(); ++i) {
      at = frames[i].image;
      const Images in = next.get();
      if (i + 1 < frames.size()) next = load(i + 1);
      const auto start = std::chrono::steady_clock::now();
      Track(in, frames[i].stamp);
      tracking += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (trace_.is_open()) TraceFrame(i);
      if ((*slam_).*Get(ResetRequestedOf())) ForgetMotionModel();
    }
    return tracking;
  }

  // What the tracker made of the frame it just tracked (Tracking::NeedNewKeyFrame's counts).
  void TraceFrame(size_t i) {
    const ORB_SLAM2::Tracking* tracker = (*slam_).*Get(TrackerOf());
    const ORB_SLAM2::Frame& f = tracker->mCurrentFrame;
    int inliers = 0, tracked_close = 0, untracked_close = 0, made = 0;
    for (int k = 0; k < f.N; ++k) {
      // A keyframe's new points are in its frame's too: they are counted apart, as made.
      if (f.mvpMapPoints[k] && static_cast<unsigned long>(f.mvpMapPoints[k]->mnFirstFrame) == f.mnId) {
        ++made;
        continue;
      }
      const bool tracked = f.mvpMapPoints[k] && !f.mvbOutlier[k];
      inliers += tracked ? 1 : 0;
      if (f.mvDepth[k] > 0 && f.mvDepth[k] < f.mThDepth) (tracked ? tracked_close : untracked_close)++;
    }
    trace_ << i << ' ' << f.N << ' ' << inliers << ' ' << tracked_close << ' ' << untracked_close << ' ' << made << ' '
           << ORB_SLAM2::KeyFrame::nNextId << ' ' << tracker->mState << ' '
           << (((*slam_).*Get(LocalMapperOf()))->AcceptKeyFrames() ? 1 : 0) << ' ' << ReferenceCounts(*tracker) << ' '
           << LocalMapCounts(*tracker) << '\n';
  }

  // The frame's local map as TrackLocalMap searched it: its keyframes, its points that are not bad,
  // those of them SearchLocalPoints found in the frustum (isInFrustum: image, scale range and
  // viewing angle; the first stage's matches are not searched again), and of the frame's inliers
  // with observations, those the first stage matched, those the local search added, and the matches
  // PoseOptimization flagged outliers.
  static std::string LocalMapCounts(const ORB_SLAM2::Tracking& tracker) {
    const ORB_SLAM2::Frame& f = tracker.mCurrentFrame;
    if (tracker.mState != ORB_SLAM2::Tracking::OK) return "0 0 0 0 0 0";
    int points = 0, in_view = 0, first = 0, local = 0, outliers = 0;
    for (ORB_SLAM2::MapPoint* point : tracker.*Get(LocalPointsOf())) {
      if (!point || point->isBad()) continue;
      ++points;
      if (point->mnLastFrameSeen != f.mnId && point->mbTrackInView) ++in_view;
    }
    for (int k = 0; k < f.N; ++k) {
      // Track() drops the outliers' points from the frame at its end and leaves their flags.
      ORB_SLAM2::MapPoint* point = f.mvpMapPoints[k];
      if (f.mvbOutlier[k]) ++outliers;
      if (!point || f.mvbOutlier[k] || point->Observations() < 1) continue;
      if (static_cast<unsigned long>(point->mnFirstFrame) == f.mnId) continue;  // made by a keyframe here
      (point->mnLastFrameSeen == f.mnId ? first : local)++;
    }
    return std::to_string((tracker.*Get(LocalKeyFramesOf())).size()) + ' ' + std::to_string(points) + ' ' +
           std::to_string(in_view) + ' ' + std::to_string(first) + ' ' + std::to_string(local) + ' ' +
           std::to_string(outliers);
  }

  // The frame's reference keyframe (UpdateLocalKeyFrames: the one that observes the most of its
  // points) and its points as NeedNewKeyFrame counts them, TrackedMapPoints(nMinObs) (nRefMatches),
  // and all of them; then the same two counts of the points it made itself (mnFirstKFid), and how
  // many of those it counts lie beyond ThDepth in it (local mapping's triangulated far points: a
  // keyframe's own close points have only its observation until another keyframe sees them). Only
  // a tracked frame has one: Frame leaves it uninitialised until then.
  static std::string ReferenceCounts(const ORB_SLAM2::Tracking& tracker) {
    ORB_SLAM2::KeyFrame* reference = tracker.mCurrentFrame.mpReferenceKF;
    if (tracker.mState != ORB_SLAM2::Tracking::OK || !reference) return "-1 0 0 0 0 0";
    const int min_observations = (tracker.*Get(TrackerMapOf()))->KeyFramesInMap() > 2 ? 3 : 2;
    const cv::Mat rotation = reference->GetRotation(), translation = reference->GetTranslation();
    const float th_depth = tracker.mCurrentFrame.mThDepth;
    // TrackedMapPoints itself reads each point twice, and local mapping may clear it in between
    // (KeyFrame::ReplaceMapPointMatch takes no lock): from here, just after a keyframe went to
    // local mapping, that crashed 2 runs in 27. A copy is read once per point.
    int seen = 0, points = 0, own = 0, own_seen = 0, own_far_seen = 0;
    for (ORB_SLAM2::MapPoint* point : reference->GetMapPointMatches()) {
      if (!point || point->isBad()) continue;
      ++points;
      const bool counted = point->Observations() >= min_observations;
      seen += counted ? 1 : 0;
      if (static_cast<unsigned long>(point->mnFirstKFid) != reference->mnId) continue;
      ++own;
      if (!counted) continue;
      ++own_seen;
      const cv::Mat in_reference = rotation * point->GetWorldPos() + translation;
      own_far_seen += in_reference.at<float>(2) > th_depth ? 1 : 0;
    }
    return std::to_string(reference->mnId) + ' ' + std::to_string(seen) + ' ' + std::to_string(points) + ' ' +
           std::to_string(own) + ' ' + std::to_string(own_seen) + ' ' + std::to_string(own_far_seen);
  }

  void Track(const Images& in, double stamp) {
    if (sensor_ == ORB_SLAM2::System::RGBD) {
      in.mask.empty() ? slam_->TrackRGBD(in.image, in.depth, stamp) : slam_->TrackRGBD(in.image, in.depth, in.mask, stamp);
    } else if (sensor_ == ORB_SLAM2::System::STEREO) {
      slam_->TrackStereo(in.image, in.right, stamp);  // the kit's stereo takes no masks: use filled views
    } else {
      in.mask.empty() ? slam_->TrackMonocular(in.image, stamp) : slam_->TrackMonocular(in.image, in.mask, stamp);
    }
  }

  // The examples save after Shutdown, once local mapping has taken every keyframe and loop
  // closing is done; the same wait, with the threads kept.
  void WaitForMapping() {
    ORB_SLAM2::LocalMapping* mapping = (*slam_).*Get(LocalMapperOf());
    ORB_SLAM2::LoopClosing* closing = (*slam_).*Get(LoopCloserOf());
    const auto has_new = Get(NewKeyFramesOf());
    while (!mapping->AcceptKeyFrames() || (mapping->*has_new)() || closing->isRunningGBA()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }

  // Every tracked frame's pose, as SaveTrajectoryTUM writes it: from the frame's reference
  // keyframe as bundle adjustment left it. ORB-SLAM2 refuses that for monocular only because a
  // monocular trajectory has no metric scale; maskfarm aligns it with Sim(3). The examples'
  // SaveKeyFrameTrajectoryTUM writes keyframes alone, and the tracking rate would count them.
  void SaveTrajectory(const std::string& output) {
    if (sensor_ != ORB_SLAM2::System::MONOCULAR) {
      slam_->SaveTrajectoryTUM(output);
      return;
    }
    ORB_SLAM2::System::eSensor& sensor = (*slam_).*Get(SensorOf());
    sensor = ORB_SLAM2::System::RGBD;  // read by the guard; no frame is tracked until it is back
    slam_->SaveTrajectoryTUM(output);
    sensor = ORB_SLAM2::System::MONOCULAR;
  }

  // ORB-SLAM2 resets itself when tracking is lost soon after initialisation ("Track lost soon
  // after initialisation, reseting..."; the reset happens at the next frame) but keeps its motion
  // model. The frame after the new map then tracks with the motion model from a last frame that
  // has no reference keyframe, and Tracking::UpdateLastFrame dereferences it: the examples crash
  // there (SIGSEGV in KeyFrame::GetPose, seen with the kit's rgbd_tum on two-class's masks). With
  // the motion model gone, the new map is tracked as the first one is, from its reference keyframe.
  void ForgetMotionModel() {
    ORB_SLAM2::Tracking* tracker = (*slam_).*Get(TrackerOf());
    tracker->*Get(VelocityOf()) = cv::Mat();
  }

  // As a new process starts: ORB-SLAM2's Reset (map, database, local mapping, loop closing, frame
  // ids, the trajectory lists), and what it keeps: the motion model, the last frame and the frame
  // of the last relocalisation (which would keep the next run from using the motion model).
  void Reset() {
    ORB_SLAM2::Tracking* tracker = (*slam_).*Get(TrackerOf());
    tracker->Reset();
    tracker->*Get(VelocityOf()) = cv::Mat();
    tracker->*Get(LastRelocOf()) = 0;
    tracker->*Get(LastFrameOf()) = ORB_SLAM2::Frame();
  }

  std::string vocabulary_, settings_, yaml_;
  ORB_SLAM2::System::eSensor sensor_;
  std::unique_ptr<ORB_SLAM2::System> slam_;
  std::ofstream trace_;
};

Run ParseRun(const std::string& line) {
  const std::vector<std::string> f = Split(line, '\t');
  if (f.size() != 5 || f[0] != "maskfarm run") throw std::runtime_error("not a run line: " + line);
  return Run{std::stoull(f[1]), f[2], f[3], f[4]};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: orbslam2_server VOCABULARY SETTINGS|auto rgbd|mono|stereo\n";
    return 2;
  }
  const std::string mode = argv[3];
  const auto sensor = mode == "rgbd" ? ORB_SLAM2::System::RGBD
                      : mode == "mono" ? ORB_SLAM2::System::MONOCULAR
                      : mode == "stereo" ? ORB_SLAM2::System::STEREO
                                         : throw std::invalid_argument("mode must be rgbd, mono or stereo: " + mode);
  Server server(argv[1], argv[2], sensor);
  // ORB-SLAM2 writes to stdout too; maskfarm reads only the lines that start with "maskfarm ".
  std::cout << "maskfarm ready" << std::endl;
  for (std::string line; std::getline(std::cin, line);) {
    try {
      server.Do(ParseRun(line));
      std::cout << "maskfarm done" << std::endl;
    } catch (const std::exception& e) {
      // The run fails; and the server ends, since what failed may have left ORB-SLAM2 broken
      // (its reset after "Track lost soon after initialisation" can leave pointers to deleted
      // keyframes behind, which is how a run ends here with a mutex "Invalid argument"): the
      // next run gets a new server, as a new process would be.
      std::cout << "maskfarm failed " << e.what() << std::endl;
      std::_Exit(1);  // no Shutdown(): it could wait for threads of a broken system forever
    }
  }
  return 0;
}
