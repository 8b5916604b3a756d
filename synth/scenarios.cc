#include "synth/scenarios.h"

#include "synth/texture.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace maskfarm::synth {

namespace {

// Texture densities: a poster-rich surface, a moderately textured one (enough to track on when it
// fills the view), and a plain painted one (almost no ORB corners).
constexpr double kRich = 1.0;
constexpr double kMedium = 0.45;
constexpr double kPlain = 0.08;

// FNV-1a: std::hash is not the same on every standard library, and scenes must be.
uint64_t NameHash(const std::string& name) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : name) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

double Uniform(cv::RNG& rng, double lo, double hi) { return rng.uniform(lo, hi); }

double SmoothStep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

// Camera path: a planar curve of slowly turning heading with a little vertical bob, travelled at
// a speed that is set per phase (metres per phase) and smoothed, plus a gentle look-around.
struct TravelPhase {
  double end_fraction;  // of the sequence
  double metres;
};

std::vector<Eigen::Isometry3d> CameraPath(int frames, const std::vector<TravelPhase>& phases,
                                          cv::RNG& rng) {
  std::vector<double> speed(static_cast<size_t>(frames), 0.0);
  int begin = 0;
  for (const TravelPhase& phase : phases) {
    const int end = std::min(frames, static_cast<int>(std::lround(phase.end_fraction * frames)));
    for (int f = begin; f < end; ++f) speed[static_cast<size_t>(f)] = phase.metres / (end - begin);
    begin = end;
  }
  // Moving average over 15 frames: no camera changes speed instantly.
  std::vector<double> smooth(speed.size(), 0.0);
  for (int f = 0; f < frames; ++f) {
    int n = 0;
    for (int g = std::max(0, f - 7); g <= std::min(frames - 1, f + 7); ++g, ++n) {
      smooth[static_cast<size_t>(f)] += speed[static_cast<size_t>(g)];
    }
    smooth[static_cast<size_t>(f)] /= n;
  }
  const double heading0 = Uniform(rng, -0.35, 0.35);  // from +x, in the x-z plane
  const double bend = Uniform(rng, 0.4, 0.8);
  const double curvature = rng.uniform(0, 2) ? bend : -bend;
  const double yaw_amplitude = Uniform(rng, 0.03, 0.06), pitch_amplitude = Uniform(rng, 0.02, 0.04);
  const double phase_a = Uniform(rng, 0, 2 * M_PI), phase_b = Uniform(rng, 0, 2 * M_PI);
  std::vector<Eigen::Isometry3d> poses;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double s = 0.0;
  for (int f = 0; f < frames; ++f) {
    if (f > 0) {
      const double ds = smooth[static_cast<size_t>(f)];
      const double heading = heading0 + curvature * s;
      position += ds * Eigen::Vector3d(std::cos(heading), 0.0, std::sin(heading));
      s += ds;
    }
    const double u = static_cast<double>(f) / frames;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = position + Eigen::Vector3d(0, 0.03 * std::sin(2 * M_PI * s / 0.7), 0);
    pose.linear() =
        (Eigen::AngleAxisd(yaw_amplitude * std::sin(2 * M_PI * 1.1 * u + phase_a),
                           Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(pitch_amplitude * std::sin(2 * M_PI * 0.8 * u + phase_b),
                           Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    poses.push_back(pose);
  }
  return poses;
}

// An object placed in front of the camera's first pose: `distance` along the optical axis,
// `offset` sideways/up in the camera frame.
SceneObject PlaceObject(const Scene& scene, const std::string& cls, const Eigen::Vector3d& half,
                        double distance, const Eigen::Vector2d& offset, int texture) {
  SceneObject object;
  object.class_name = cls;
  object.half_size = half;
  object.surface = {texture, 0.0025, 1.0};
  Eigen::Isometry3d in_camera = Eigen::Isometry3d::Identity();
  in_camera.translation() = Eigen::Vector3d(offset.x(), offset.y(), distance + half.z());
  object.pose.assign(static_cast<size_t>(scene.Frames()), scene.camera_pose[0] * in_camera);
  return object;
}

// From frame `first` to `last` (exclusive) the object keeps its pose relative to the camera,
// like a person walking alongside, bobbing a little and moving `recede` metres further away; it
// stands still where it is before `first` and from `last` on.
void FollowCamera(const Scene& scene, SceneObject& object, int first, int last, double recede,
                  cv::RNG& rng) {
  const Eigen::Isometry3d relative =
      scene.camera_pose[static_cast<size_t>(first)].inverse() * object.pose[static_cast<size_t>(first)];
  const double period_x = Uniform(rng, 35, 55), period_y = Uniform(rng, 22, 34);
  const double bob_x = Uniform(rng, 0.015, 0.03), bob_y = Uniform(rng, 0.01, 0.02);
  for (int f = first; f < scene.Frames(); ++f) {
    const int g = std::min(f, last - 1);
    const double k = g - first;
    Eigen::Isometry3d wobble = Eigen::Isometry3d::Identity();
    wobble.translation() = Eigen::Vector3d(bob_x * std::sin(2 * M_PI * k / period_x),
                                           bob_y * std::sin(2 * M_PI * k / period_y),
                                           recede * SmoothStep(k / 30.0));
    object.pose[static_cast<size_t>(f)] =
        scene.camera_pose[static_cast<size_t>(g)] * wobble * relative;
  }
}

int FrameAt(const Scene& scene, double fraction) {
  return std::clamp(static_cast<int>(std::lround(fraction * scene.Frames())), 1,
                    scene.Frames() - 1);
}

// Adds a texture and returns its index.
int AddTexture(Scene& scene, cv::RNG& rng, double density) {
  scene.textures.push_back(MakeTexture(rng.next(), density));
  return static_cast<int>(scene.textures.size()) - 1;
}

void TextureRoom(Scene& scene, cv::RNG& rng, double walls, double floor_ceiling) {
  for (int face = 0; face < 6; ++face) {
    const bool horizontal = face == 2 || face == 3;
    scene.room_faces[face] = {AddTexture(scene, rng, horizontal ? floor_ceiling : walls), 0.006,
                              0.85 + 0.05 * face / 2.0};
  }
}

// Half sizes of a box that covers `fraction_x` x `fraction_y` of the view at `distance`.
Eigen::Vector3d CoveringBox(const Scene& scene, double distance, double fraction_x,
                            double fraction_y, double half_depth) {
  const auto& c = scene.camera;
  return {fraction_x * distance * (c.width / 2.0) / c.fx,
          fraction_y * distance * (c.height / 2.0) / c.fy, half_depth};
}

// A rich-textured box of class `cls` in front of the first camera, covering part of the view. The
// draws are made one statement at a time: the order in which C++ evaluates function arguments is
// unspecified, and scenes must be the same with every compiler.
struct CoveringObject {
  const char* cls;
  double distance[2], cover_x[2], cover_y[2];
  double half_depth;
  double offset_x[2] = {0, 0}, offset_y[2] = {0, 0};
};

SceneObject DrawObject(Scene& scene, cv::RNG& rng, const CoveringObject& o) {
  const double d = Uniform(rng, o.distance[0], o.distance[1]);
  const double cover_x = Uniform(rng, o.cover_x[0], o.cover_x[1]);
  const double cover_y = Uniform(rng, o.cover_y[0], o.cover_y[1]);
  const double offset_x = Uniform(rng, o.offset_x[0], o.offset_x[1]);
  const double offset_y = Uniform(rng, o.offset_y[0], o.offset_y[1]);
  const int texture = AddTexture(scene, rng, kRich);
  return PlaceObject(scene, o.cls, CoveringBox(scene, d, cover_x, cover_y, o.half_depth), d,
                     {offset_x, offset_y}, texture);
}

}  // namespace

void ScenarioOptions::Check() const {
  const auto& names = ScenarioNames();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown scenario '" + name + "' (" + list + ")");
  }
  if (frames < 60) throw std::invalid_argument("a scenario needs at least 60 frames");
  if (width < 160 || height < 120 || width > 4096 || height > 4096) {
    throw std::invalid_argument("image size must be between 160x120 and 4096x4096");
  }
}

const std::vector<std::string>& ScenarioNames() {
  static const std::vector<std::string> names = {"inversion",       "static-dominant", "late-mover",
                                                 "late-mover-near", "two-class",       "static-start",
                                                 "static"};
  return names;
}

Scene BuildScenario(const ScenarioOptions& options) {
  options.Check();
  cv::RNG rng(options.seed * 0x9e3779b97f4a7c15ULL ^ NameHash(options.name));
  Scene scene;
  scene.name = options.name;
  scene.seed = options.seed;
  scene.mode = options.mode;
  const double scale = options.width / 640.0;
  scene.camera.width = options.width;
  scene.camera.height = options.height;
  scene.camera.fx = scene.camera.fy = 525.0 * scale;
  scene.camera.cx = (options.width - 1) / 2.0;
  scene.camera.cy = (options.height - 1) / 2.0;
  const int n = options.frames;

  if (options.name == "inversion") {
    // The object covers most of the view and walks with the camera in the middle of the
    // sequence: its features say the camera stands still while it travels most of its path.
    const double start = Uniform(rng, 0.25, 0.35), stop = Uniform(rng, 0.7, 0.8);
    scene.camera_pose = CameraPath(n, {{start, Uniform(rng, 0.08, 0.15)},
                                       {stop, Uniform(rng, 0.7, 1.0)},
                                       {1.0, Uniform(rng, 0.05, 0.12)}}, rng);
    TextureRoom(scene, rng, kMedium, kMedium);
    SceneObject object = DrawObject(
        scene, rng, {"dynamic", {1.2, 1.5}, {0.75, 0.85}, {0.7, 0.8}, 0.15, {-0.05, 0.05}, {0.0, 0.08}});
    FollowCamera(scene, object, FrameAt(scene, start), FrameAt(scene, stop), 0.0, rng);
    scene.objects.push_back(object);
  } else if (options.name == "static-dominant") {
    // The same kind of object, closer, and it never moves: masking it leaves a thin border of
    // moderately textured room, too few features to track.
    scene.camera_pose = CameraPath(n, {{1.0, Uniform(rng, 0.2, 0.35)}}, rng);
    TextureRoom(scene, rng, kMedium, kMedium);
    scene.objects.push_back(DrawObject(scene, rng, {"dynamic", {0.9, 1.1}, {0.9, 0.97}, {0.88, 0.95}, 0.15}));
  } else if (options.name == "late-mover") {
    // Static and close at first (masking it loses tracking), then it walks with the camera and
    // falls back a little, uncovering enough room to track on (masking it is then the only way
    // not to follow it).
    const double start = Uniform(rng, 0.4, 0.5);
    scene.camera_pose = CameraPath(n, {{start, Uniform(rng, 0.12, 0.2)},
                                       {1.0, Uniform(rng, 0.8, 1.1)}}, rng);
    TextureRoom(scene, rng, kMedium, kMedium);
    SceneObject object = DrawObject(scene, rng, {"dynamic", {0.9, 1.1}, {0.9, 0.97}, {0.88, 0.95}, 0.15});
    FollowCamera(scene, object, FrameAt(scene, start), n, Uniform(rng, 0.5, 0.7), rng);
    scene.objects.push_back(object);
  } else if (options.name == "late-mover-near") {
    // late-mover for a SLAM that maps only close points, as ORB-SLAM2 does. In front of a wall 3 m
    // away (within ThDepth), the strip of wall the object leaves in view is mapped while it stands
    // still, so masking the object once it moves keeps tracking; masked from the start, too few
    // features are left to start a map until the camera has moved on. The camera moves more than
    // in late-mover while the object stands still, so that the map has made enough keyframes by
    // the switch not to be reset there (0.25-0.35 left it one keyframe old with ORB-SLAM2's
    // two-stage tracking), and the object covers less of the view (a thinner strip leaves too
    // few features to track on).
    const double start = Uniform(rng, 0.4, 0.5);
    scene.camera_pose = CameraPath(n, {{start, Uniform(rng, 0.5, 0.6)},
                                       {1.0, Uniform(rng, 0.8, 1.1)}}, rng);
    TextureRoom(scene, rng, kMedium, kMedium);
    scene.room_max.z() = 3.0;
    SceneObject object = DrawObject(scene, rng, {"dynamic", {0.9, 1.1}, {0.8, 0.86}, {0.78, 0.84}, 0.15});
    FollowCamera(scene, object, FrameAt(scene, start), n, Uniform(rng, 0.5, 0.7), rng);
    scene.objects.push_back(object);
  } else if (options.name == "two-class") {
    // A person walks with the camera through the middle of the sequence, in front of a parked
    // car; the room is plain, so the car carries the tracking when the person is masked.
    const double start = Uniform(rng, 0.2, 0.3), stop = Uniform(rng, 0.7, 0.8);
    scene.camera_pose = CameraPath(n, {{start, Uniform(rng, 0.08, 0.15)},
                                       {stop, Uniform(rng, 0.6, 0.9)},
                                       {1.0, Uniform(rng, 0.05, 0.12)}}, rng);
    TextureRoom(scene, rng, kPlain, kPlain);
    const double person_d = Uniform(rng, 1.1, 1.3);
    const double person_half_width = Uniform(rng, 0.28, 0.34);
    const double person_x = Uniform(rng, -0.45, -0.3);
    const int person_texture = AddTexture(scene, rng, kRich);
    SceneObject person = PlaceObject(scene, "person", {person_half_width, 0.85, 0.15}, person_d,
                                     {person_x, 0.05}, person_texture);
    FollowCamera(scene, person, FrameAt(scene, start), FrameAt(scene, stop), 0.0, rng);
    const double car_d = Uniform(rng, 2.6, 3.0);
    const double car_half_width = Uniform(rng, 1.1, 1.3);
    const double car_x = Uniform(rng, 0.4, 0.6);
    const int car_texture = AddTexture(scene, rng, kRich);
    SceneObject car = PlaceObject(scene, "car", {car_half_width, 0.6, 0.9}, car_d, {car_x, 0.9}, car_texture);
    scene.objects.push_back(car);
    scene.objects.push_back(person);
  } else if (options.name == "static") {
    // Nothing moves: the reference for how well the SLAM tracks when masking does not matter.
    scene.camera_pose = CameraPath(n, {{1.0, Uniform(rng, 0.6, 0.9)}}, rng);
    TextureRoom(scene, rng, kRich, kMedium);
    scene.objects.push_back(
        DrawObject(scene, rng, {"dynamic", {1.8, 2.2}, {0.3, 0.4}, {0.3, 0.4}, 0.3, {-0.2, 0.2}}));
  } else {  // static-start
    // Monocular false start: the object moves while the SLAM initialises, then stands still.
    const double stop = Uniform(rng, 0.12, 0.18);
    scene.camera_pose = CameraPath(n, {{stop, Uniform(rng, 0.12, 0.2)},
                                       {1.0, Uniform(rng, 0.5, 0.7)}}, rng);
    TextureRoom(scene, rng, kRich, kMedium);
    SceneObject object = DrawObject(scene, rng, {"dynamic", {1.3, 1.6}, {0.6, 0.7}, {0.6, 0.7}, 0.15});
    FollowCamera(scene, object, 1, FrameAt(scene, stop), 0.0, rng);
    scene.objects.push_back(object);
  }

  for (const SceneObject& object : scene.objects) scene.classes.push_back(object.class_name);
  std::sort(scene.classes.begin(), scene.classes.end());
  scene.classes.erase(std::unique(scene.classes.begin(), scene.classes.end()), scene.classes.end());
  return scene;
}

}  // namespace maskfarm::synth
