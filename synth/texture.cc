#include "synth/texture.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace maskfarm::synth {

// Every draw is its own statement: C++ leaves the order of function arguments unspecified, and a
// texture must be the same whatever the compiler.
cv::Mat MakeTexture(uint64_t seed, double density, int size) {
  cv::RNG rng(seed * 0x9e3779b97f4a7c15ULL + 1);
  const int blue = rng.uniform(90, 170);
  const int green = rng.uniform(90, 170);
  const int red = rng.uniform(90, 170);
  const cv::Scalar base(blue, green, red);
  cv::Mat texture(size, size, CV_8UC3, base);
  // A low-frequency wash, so that even a featureless surface is not a perfectly flat colour.
  cv::Mat wash(8, 8, CV_8UC3);
  rng.fill(wash, cv::RNG::UNIFORM, cv::Scalar::all(-12), cv::Scalar::all(12));
  cv::Mat wash_big;
  cv::resize(wash, wash_big, texture.size(), 0, 0, cv::INTER_CUBIC);
  texture += wash_big;

  const int shapes = static_cast<int>(std::round(density * density * 900.0));
  for (int i = 0; i < shapes; ++i) {
    const int cx = rng.uniform(0, size);
    const int cy = rng.uniform(0, size);
    const cv::Point centre(cx, cy);
    const int extent = rng.uniform(6, 60);
    const int shade = rng.uniform(0, 2) ? rng.uniform(0, 90) : rng.uniform(165, 256);
    const int b = std::clamp(shade + rng.uniform(-30, 30), 0, 255);
    const int g = std::clamp(shade + rng.uniform(-30, 30), 0, 255);
    const int r = std::clamp(shade + rng.uniform(-30, 30), 0, 255);
    const cv::Scalar colour(b, g, r);
    switch (rng.uniform(0, 3)) {
      case 0: {
        const int height = rng.uniform(6, 60);
        cv::rectangle(texture, centre, centre + cv::Point(extent, height), colour, cv::FILLED,
                      cv::LINE_AA);
        break;
      }
      case 1:
        cv::circle(texture, centre, extent / 2, colour, cv::FILLED, cv::LINE_AA);
        break;
      default: {
        const double angle = rng.uniform(0.0, CV_PI);
        const cv::Point d(static_cast<int>(extent * std::cos(angle)),
                          static_cast<int>(extent * std::sin(angle)));
        const int thickness = rng.uniform(2, 6);
        cv::line(texture, centre - d, centre + d, colour, thickness, cv::LINE_AA);
      }
    }
  }
  // Anti-aliasing: the renderer magnifies texels, and hard single-texel edges would flicker.
  cv::GaussianBlur(texture, texture, cv::Size(0, 0), 0.8);
  return texture;
}

}  // namespace maskfarm::synth
