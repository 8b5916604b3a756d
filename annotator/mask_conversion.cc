#include "annotator/mask_conversion.h"

namespace maskfarm {

MaskMatrix ToMaskMatrix(const TemporalMask& mask) {
  MaskMatrix m(mask.frames, mask.classes);
  for (int c = 0; c < mask.classes; ++c)
    for (int f = 0; f < mask.frames; ++f) m(f, c) = mask.At(f, c);
  return m;
}

TemporalMask ToTemporalMask(const MaskMatrix& matrix) {
  TemporalMask mask(static_cast<int>(matrix.rows()), static_cast<int>(matrix.cols()));
  for (int c = 0; c < mask.classes; ++c)
    for (int f = 0; f < mask.frames; ++f) mask.Set(f, c, matrix(f, c));
  return mask;
}

MaskSchedule ToSchedule(const TemporalMask& mask) {
  MaskSchedule schedule = MaskSchedule::None(mask.frames);
  for (int f = 0; f < mask.frames; ++f)
    for (int c = 0; c < mask.classes; ++c)
      if (mask.At(f, c)) schedule.applied[static_cast<size_t>(f)] |= 1u << c;
  return schedule;
}

}  // namespace maskfarm
