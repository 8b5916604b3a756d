#pragma once

#include <vector>

namespace maskfarm {

// numpy's median: the middle value, or the mean of the two middle values; 0 for no values.
double Median(std::vector<double> values);

}  // namespace maskfarm
