#pragma once
// Procedural textures: what gives the synthetic scenes their ORB features.

#include <opencv2/core.hpp>

#include <cstdint>

namespace maskfarm::synth {

// A square colour texture (CV_8UC3, `size` texels a side, tiling). `density` in [0, 1] sets how
// many corners it has: 0 is a smooth, nearly featureless wash (a plain painted wall: ORB finds
// almost nothing), 1 a dense collage of rectangles, discs and stripes (a poster wall).
cv::Mat MakeTexture(uint64_t seed, double density, int size = 1024);

}  // namespace maskfarm::synth
