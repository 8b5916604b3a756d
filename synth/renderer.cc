#include "synth/renderer.h"

#include <opencv2/imgproc.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace maskfarm::synth {

namespace {

// Bilinear lookup in a tiling texture of power-of-two size at texel coordinates (u, v).
inline cv::Vec3f SampleTexture(const cv::Mat& texture, float u, float v) {
  const int mask = texture.cols - 1;
  const float fu = std::floor(u), fv = std::floor(v);
  const float au = u - fu, av = v - fv;
  const int u0 = static_cast<int>(fu) & mask, v0 = static_cast<int>(fv) & mask;
  const int u1 = (u0 + 1) & mask, v1 = (v0 + 1) & mask;
  const auto* row0 = texture.ptr<cv::Vec3b>(v0);
  const auto* row1 = texture.ptr<cv::Vec3b>(v1);
  cv::Vec3f out;
  for (int c = 0; c < 3; ++c) {
    const float top = row0[u0][c] + au * (row0[u1][c] - row0[u0][c]);
    const float bottom = row1[u0][c] + au * (row1[u1][c] - row1[u0][c]);
    out[c] = top + av * (bottom - top);
  }
  return out;
}

// A box seen from this view: the camera centre and the ray steps in the box's own frame, so that
// a pixel's ray in box coordinates is one addition away from its neighbour's.
struct PreparedObject {
  Eigen::Matrix3f world_to_local;
  Eigen::Vector3f origin_local;
  Eigen::Vector3f half;
  Eigen::Vector3f step_x;  // change of the local ray direction per pixel to the right
};

// Slab test: entry distance and the entry face's axis, or +inf when the ray misses the box.
inline float HitBox(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir,
                    const Eigen::Vector3f& half, int& axis) {
  float t_near = -std::numeric_limits<float>::infinity();
  float t_far = std::numeric_limits<float>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dir[a]) < 1e-12f) {
      if (std::abs(origin[a]) > half[a]) return std::numeric_limits<float>::infinity();
      continue;
    }
    const float inv = 1.0f / dir[a];
    float t1 = (-half[a] - origin[a]) * inv;
    float t2 = (half[a] - origin[a]) * inv;
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > t_near) {
      t_near = t1;
      axis = a;
    }
    t_far = std::min(t_far, t2);
    if (t_near > t_far) return std::numeric_limits<float>::infinity();
  }
  if (t_near <= 1e-6f) return std::numeric_limits<float>::infinity();
  return t_near;
}

// Texture coordinates on a face perpendicular to `axis`: the two other coordinates.
inline Eigen::Vector2f FaceCoordinates(const Eigen::Vector3f& p, int axis) {
  return axis == 0 ? Eigen::Vector2f(p.z(), p.y())
         : axis == 1 ? Eigen::Vector2f(p.x(), p.z())
                     : Eigen::Vector2f(p.x(), p.y());
}

}  // namespace

RenderedView RenderView(const Scene& scene, int frame, bool right_eye) {
  const PinholeCamera& cam = scene.camera;
  Eigen::Isometry3d camera_to_world = scene.camera_pose[static_cast<size_t>(frame)];
  if (right_eye) {
    camera_to_world = camera_to_world * (cam.right_in_left ? *cam.right_in_left
                                                           : Eigen::Isometry3d(Eigen::Translation3d(cam.baseline, 0, 0)));
  }
  const Eigen::Matrix3f rotation = camera_to_world.linear().cast<float>();
  const Eigen::Vector3f origin = camera_to_world.translation().cast<float>();
  // z = 1 in the camera frame, so the hit distance t along dir is the depth itself.
  const Eigen::Vector3f step_x = rotation.col(0) / static_cast<float>(cam.fx);

  std::vector<PreparedObject> objects;
  for (const SceneObject& object : scene.objects) {
    const Eigen::Isometry3d& pose = object.pose[static_cast<size_t>(frame)];
    PreparedObject prepared;
    prepared.world_to_local = pose.linear().transpose().cast<float>();
    prepared.origin_local = prepared.world_to_local * (origin - pose.translation().cast<float>());
    prepared.half = object.half_size.cast<float>();
    prepared.step_x = prepared.world_to_local * step_x;
    objects.push_back(prepared);
  }
  const Eigen::Vector3f room_min = scene.room_min.cast<float>(), room_max = scene.room_max.cast<float>();

  RenderedView view;
  view.image.create(cam.height, cam.width, CV_8UC3);
  view.depth.create(cam.height, cam.width, CV_32F);
  view.label.create(cam.height, cam.width, CV_8U);
  // Scratch buffers are reused across frames: allocating 7 MB of fresh pages per frame costs more
  // in page faults than the ray casting.
  // (Named through references: inside the parallel loop a thread_local would be the worker's own.)
  thread_local cv::Mat shaded_buffer, noise_buffer;
  cv::Mat& shaded = shaded_buffer;
  cv::Mat& noise = noise_buffer;
  shaded.create(cam.height, cam.width, CV_32FC3);
  noise.create(cam.height, cam.width, CV_32FC3);

  tbb::parallel_for(tbb::blocked_range<int>(0, cam.height), [&](const tbb::blocked_range<int>& rows) {
    std::vector<Eigen::Vector3f> dir_local(objects.size());
    for (int y = rows.begin(); y != rows.end(); ++y) {
      auto* colour = shaded.ptr<cv::Vec3f>(y);
      auto* depth = view.depth.ptr<float>(y);
      auto* label = view.label.ptr<uint8_t>(y);
      Eigen::Vector3f dir = rotation * Eigen::Vector3f(static_cast<float>(-cam.cx / cam.fx),
                                                       static_cast<float>((y - cam.cy) / cam.fy), 1.0f);
      for (size_t i = 0; i < objects.size(); ++i) dir_local[i] = objects[i].world_to_local * dir;
      for (int x = 0; x < cam.width; ++x, dir += step_x) {
        // The room: where the ray leaves the box.
        float t = std::numeric_limits<float>::infinity();
        int face = 0;
        for (int a = 0; a < 3; ++a) {
          if (std::abs(dir[a]) < 1e-12f) continue;
          const bool positive = dir[a] > 0;
          const float ta = ((positive ? room_max[a] : room_min[a]) - origin[a]) / dir[a];
          if (ta < t) {
            t = ta;
            face = 2 * a + (positive ? 1 : 0);
          }
        }
        int hit_object = -1, hit_axis = 0;
        for (size_t i = 0; i < objects.size(); ++i) {
          int axis = 0;
          const float ti = HitBox(objects[i].origin_local, dir_local[i], objects[i].half, axis);
          if (ti < t) {
            t = ti;
            hit_object = static_cast<int>(i);
            hit_axis = axis;
          }
          dir_local[i] += objects[i].step_x;
        }
        cv::Vec3f c;
        if (hit_object < 0) {
          const TexturedSurface& s = scene.room_faces[face];
          const Eigen::Vector2f uv = FaceCoordinates(origin + t * dir, face / 2) / static_cast<float>(s.texel);
          c = SampleTexture(scene.textures[static_cast<size_t>(s.texture)], uv.x(), uv.y()) *
              static_cast<float>(s.shade);
        } else {
          const SceneObject& object = scene.objects[static_cast<size_t>(hit_object)];
          const PreparedObject& p = objects[static_cast<size_t>(hit_object)];
          // dir_local was already advanced past this pixel.
          const Eigen::Vector3f local = p.origin_local + t * (dir_local[static_cast<size_t>(hit_object)] - p.step_x);
          const Eigen::Vector2f uv = FaceCoordinates(local, hit_axis) / static_cast<float>(object.surface.texel);
          // Faces of a box differ in brightness, as under a directional light.
          const float shade = static_cast<float>(object.surface.shade * (0.8 + 0.1 * hit_axis));
          c = SampleTexture(scene.textures[static_cast<size_t>(object.surface.texture)], uv.x(), uv.y()) * shade;
        }
        colour[x] = c;
        depth[x] = t;
        label[x] = static_cast<uint8_t>(hit_object + 1);
      }
    }
  });

  // Sensor: slight optical blur, then noise seeded per frame and eye.
  cv::GaussianBlur(shaded, shaded, cv::Size(3, 3), 0.6);
  cv::RNG rng(scene.seed * 1000003ULL + static_cast<uint64_t>(frame) * 2 + (right_eye ? 1 : 0));
  rng.fill(noise, cv::RNG::NORMAL, 0.0, scene.noise_sigma);
  shaded += noise;
  shaded.convertTo(view.image, CV_8UC3);
  return view;
}

}  // namespace maskfarm::synth
