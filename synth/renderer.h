#pragma once

#include "synth/scene.h"

#include <opencv2/core.hpp>

namespace maskfarm::synth {

struct RenderedView {
  cv::Mat image;  // CV_8UC3, with sensor noise and blur
  cv::Mat depth;  // CV_32F, metres along the optical axis (z), exact
  cv::Mat label;  // CV_8U: 0 = room, i + 1 = Scene::objects[i]
};

// Ray-casts one view of `frame`. `right_eye` renders the stereo right camera. Rows are rendered
// in parallel (TBB); the result does not depend on the thread count.
RenderedView RenderView(const Scene& scene, int frame, bool right_eye = false);

}  // namespace maskfarm::synth
