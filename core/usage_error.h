#pragma once
// A request that names what is not there (--sequences nothere): the caller's mistake, not the
// data's. The command line reports it as a usage error (exit 2).

#include <stdexcept>

namespace maskfarm {

class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

}  // namespace maskfarm
