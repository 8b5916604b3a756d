#include "synth/renderer.h"

#include <opencv2/imgproc.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace maskfarm::synth {

namespace {

// Bilinear lookup in a tiling texture at texel coordinates (u, v).
cv::Vec3f SampleTexture(const cv::Mat& texture, double u, double v) {
  const int size = texture.cols;
  const double fu = std::floor(u), fv = std::floor(v);
  const float au = static_cast<float>(u - fu), av = static_cast<float>(v - fv);
  auto wrap = [size](long i) { return static_cast<int>(((i % size) + size) % size); };
  const int u0 = wrap(static_cast<long>(fu)), v0 = wrap(static_cast<long>(fv));
  const int u1 = (u0 + 1) % size, v1 = (v0 + 1) % size;
  const auto& p00 = texture.at<cv::Vec3b>(v0, u0);
  const auto& p01 = texture.at<cv::Vec3b>(v0, u1);
  const auto& p10 = texture.at<cv::Vec3b>(v1, u0);
  const auto& p11 = texture.at<cv::Vec3b>(v1, u1);
  cv::Vec3f out;
  for (int c = 0; c < 3; ++c) {
    const float top = p00[c] + au * (p01[c] - p00[c]);
    const float bottom = p10[c] + au * (p11[c] - p10[c]);
    out[c] = top + av * (bottom - top);
  }
  return out;
}

// A box in the ray's frame of reference, prepared once per view.
struct PreparedObject {
  Eigen::Matrix3d world_to_local;
  Eigen::Vector3d origin_local;  // the camera centre in object coordinates
  Eigen::Vector3d half;
};

// Slab test: entry distance and the entry face's axis, or +inf when the ray misses the box.
double HitBox(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, const Eigen::Vector3d& half,
              int& axis) {
  double t_near = -std::numeric_limits<double>::infinity();
  double t_far = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dir[a]) < 1e-12) {
      if (std::abs(origin[a]) > half[a]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double t1 = (-half[a] - origin[a]) / dir[a];
    double t2 = (half[a] - origin[a]) / dir[a];
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > t_near) {
      t_near = t1;
      axis = a;
    }
    t_far = std::min(t_far, t2);
  }
  if (t_near > t_far || t_near <= 1e-6) return std::numeric_limits<double>::infinity();
  return t_near;
}

// Texture coordinates on a face perpendicular to `axis`: the two other coordinates.
Eigen::Vector2d FaceCoordinates(const Eigen::Vector3d& p, int axis) {
  return axis == 0 ? Eigen::Vector2d(p.z(), p.y())
         : axis == 1 ? Eigen::Vector2d(p.x(), p.z())
                     : Eigen::Vector2d(p.x(), p.y());
}

}  // namespace

RenderedView RenderView(const Scene& scene, int frame, bool right_eye) {
  const PinholeCamera& cam = scene.camera;
  Eigen::Isometry3d camera_to_world = scene.camera_pose[static_cast<size_t>(frame)];
  if (right_eye) camera_to_world = camera_to_world * Eigen::Translation3d(cam.baseline, 0, 0);
  const Eigen::Matrix3d rotation = camera_to_world.linear();
  const Eigen::Vector3d origin = camera_to_world.translation();

  std::vector<PreparedObject> objects;
  for (const SceneObject& object : scene.objects) {
    const Eigen::Isometry3d& pose = object.pose[static_cast<size_t>(frame)];
    PreparedObject prepared;
    prepared.world_to_local = pose.linear().transpose();
    prepared.origin_local = prepared.world_to_local * (origin - pose.translation());
    prepared.half = object.half_size;
    objects.push_back(prepared);
  }

  RenderedView view;
  view.image.create(cam.height, cam.width, CV_8UC3);
  view.depth.create(cam.height, cam.width, CV_32F);
  view.label.create(cam.height, cam.width, CV_8U);
  cv::Mat shaded(cam.height, cam.width, CV_32FC3);

  tbb::parallel_for(tbb::blocked_range<int>(0, cam.height), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y != rows.end(); ++y) {
      auto* colour = shaded.ptr<cv::Vec3f>(y);
      auto* depth = view.depth.ptr<float>(y);
      auto* label = view.label.ptr<uint8_t>(y);
      for (int x = 0; x < cam.width; ++x) {
        // z = 1 in the camera frame, so the hit distance t is the depth itself.
        const Eigen::Vector3d ray_camera((x - cam.cx) / cam.fx, (y - cam.cy) / cam.fy, 1.0);
        const Eigen::Vector3d dir = rotation * ray_camera;
        // The room: where the ray leaves the box.
        double t = std::numeric_limits<double>::infinity();
        int face = 0;
        for (int a = 0; a < 3; ++a) {
          if (std::abs(dir[a]) < 1e-12) continue;
          const bool positive = dir[a] > 0;
          const double bound = positive ? scene.room_max[a] : scene.room_min[a];
          const double ta = (bound - origin[a]) / dir[a];
          if (ta < t) {
            t = ta;
            face = 2 * a + (positive ? 1 : 0);
          }
        }
        int hit_object = -1, hit_axis = 0;
        for (size_t i = 0; i < objects.size(); ++i) {
          int axis = 0;
          const Eigen::Vector3d dir_local = objects[i].world_to_local * dir;
          const double ti = HitBox(objects[i].origin_local, dir_local, objects[i].half, axis);
          if (ti < t) {
            t = ti;
            hit_object = static_cast<int>(i);
            hit_axis = axis;
          }
        }
        const Eigen::Vector3d hit = origin + t * dir;
        cv::Vec3f c;
        if (hit_object < 0) {
          const TexturedSurface& s = scene.room_faces[face];
          const Eigen::Vector2d uv = FaceCoordinates(hit, face / 2) / s.texel;
          c = SampleTexture(scene.textures[static_cast<size_t>(s.texture)], uv.x(), uv.y()) *
              static_cast<float>(s.shade);
        } else {
          const SceneObject& object = scene.objects[static_cast<size_t>(hit_object)];
          const PreparedObject& p = objects[static_cast<size_t>(hit_object)];
          const Eigen::Vector3d local = p.origin_local + t * (p.world_to_local * dir);
          const Eigen::Vector2d uv = FaceCoordinates(local, hit_axis) / object.surface.texel;
          // Faces of a box differ in brightness, as under a directional light.
          const float shade = static_cast<float>(object.surface.shade * (0.8 + 0.1 * hit_axis));
          c = SampleTexture(scene.textures[static_cast<size_t>(object.surface.texture)], uv.x(),
                            uv.y()) * shade;
        }
        colour[x] = c;
        depth[x] = static_cast<float>(t);
        label[x] = static_cast<uint8_t>(hit_object + 1);
      }
    }
  });

  // Sensor: slight optical blur, then noise seeded per frame and eye.
  cv::GaussianBlur(shaded, shaded, cv::Size(3, 3), 0.6);
  cv::Mat noise(shaded.size(), CV_32FC3);
  cv::RNG rng(scene.seed * 1000003ULL + static_cast<uint64_t>(frame) * 2 + (right_eye ? 1 : 0));
  rng.fill(noise, cv::RNG::NORMAL, 0.0, scene.noise_sigma);
  shaded += noise;
  shaded.convertTo(view.image, CV_8UC3);
  return view;
}

}  // namespace maskfarm::synth
