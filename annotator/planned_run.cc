#include "annotator/planned_run.h"

#include "sampler/random.h"

#include <cstdio>

namespace maskfarm {

std::string MaskItem(const TemporalMask& mask) {
  const std::string bits(mask.bits.begin(), mask.bits.end());
  char text[18];
  std::snprintf(text, sizeof text, "m%016llx", static_cast<unsigned long long>(StableHash(bits)));
  return text;
}

}  // namespace maskfarm
