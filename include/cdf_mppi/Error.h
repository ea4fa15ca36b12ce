#pragma once

#include <stdexcept>
#include <string>

namespace cdf_mppi {

/// Every error the library reports about its input. The message names the
/// file, field or value at fault so that a user can fix it without a debugger.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace cdf_mppi
