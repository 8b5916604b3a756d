#include "sampler/mask_sampler.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <stdexcept>

namespace maskfarm {

void SamplerOptions::Check() const {
  space.Check();
  if (classes < 1) {
    throw std::invalid_argument("classes must be at least 1, got " + std::to_string(classes));
  }
}

MaskSampler::MaskSampler(const SamplerOptions& options)
    : options_((options.Check(), options)), space_(options.space) {}

namespace {

// Smallest r in [k, n] with S(n - r - 1) < d. The predicate is monotone in r (S grows with its
// argument) and run lengths are short on average, so gallop from k before bisecting.
int FindRunLength(const SampleSpace& space, int other_value, int n, int k, const BigInt& d) {
  auto fits = [&](int r) { return space.PrefixSum(other_value, n - r - 1) < d; };
  if (fits(k)) return k;
  int bad = k;  // fits(bad) is false
  int step = 1;
  int good = n;  // fits(n) holds: S(-1) = 0 < d
  while (bad + step < n) {
    if (fits(bad + step)) {
      good = bad + step;
      break;
    }
    bad += step;
    step *= 2;
  }
  while (good - bad > 1) {
    const int mid = bad + (good - bad) / 2;
    (fits(mid) ? good : bad) = mid;
  }
  return good;
}

}  // namespace

void MaskSampler::SampleColumn(Rng& rng, uint8_t* out) const {
  const int l = space_.Length();
  BigInt u = rng.UniformBelow(space_.Count());
  int value = 0;
  const BigInt starting_with_zero = space_.StartingWith(0, l);
  if (u >= starting_with_zero) {
    u -= starting_with_zero;
    value = 1;
  }
  int position = 0;
  int remaining = l;
  BigInt d;
  while (remaining > 0) {
    // u is uniform over the h_value(remaining) strings that start with `value`; the first-run
    // lengths r = k, k+1, ... own consecutive blocks of h_other(remaining - r) of them.
    const int other = 1 - value;
    const int k = space_.MinRun(value);
    d = space_.PrefixSum(other, remaining - k);
    d -= u;
    const int run = FindRunLength(space_, other, remaining, k, d);
    u = space_.PrefixSum(other, remaining - run);
    u -= d;  // the index within that block, uniform over the completions
    std::fill(out + position, out + position + run, static_cast<uint8_t>(value));
    position += run;
    remaining -= run;
    value = other;
  }
}

TemporalMask MaskSampler::Sample(const std::string& sequence, uint64_t index) const {
  TemporalMask mask(space_.Length(), options_.classes);
  for (int c = 0; c < options_.classes; ++c) {
    Rng rng(StreamKey(options_.seed, sequence, index, static_cast<uint64_t>(c)));
    SampleColumn(rng, mask.Column(c));
  }
  return mask;
}

std::vector<TemporalMask> MaskSampler::SampleRange(const std::string& sequence, uint64_t first,
                                                   uint64_t count) const {
  std::vector<TemporalMask> masks(count);
  tbb::parallel_for(uint64_t{0}, count,
                    [&](uint64_t i) { masks[i] = Sample(sequence, first + i); });
  return masks;
}

}  // namespace maskfarm
