#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "cdf_mppi/Error.h"

namespace cdf_mppi {

/// One knob of a parameter struct P, declared once: its name (as OMPL's
/// ParamSet, the benchmark logs and error messages show it), where it lives
/// in P, the values it may take, and the range a parameter sweep should try.
/// Validation (validateParameters) and CdfMppiPlanner's ParamSet are both
/// made from a table of these, so a knob is never written twice.
template <class P>
struct ParameterSpec {
  using Field = std::variant<int& (*)(P&), double& (*)(P&), bool& (*)(P&), std::uint64_t& (*)(P&)>;

  const char* name;
  Field field;
  double lowest = 0.0;                                  ///< least valid value
  bool lowestExcluded = false;                          ///< `lowest` itself is invalid
  double highest = std::numeric_limits<double>::max();  ///< greatest valid value
  const char* suggestion = "";  ///< OMPL's range suggestion: "low:step:high", "0,1"

  /// The knob's value in p, as a double (for range checks and messages).
  double valueIn(const P& p) const {
    // The accessors hand out references for writing; reading through them
    // leaves p unchanged.
    P& readable = const_cast<P&>(p);
    return std::visit([&](auto get) { return static_cast<double>(get(readable)); }, field);
  }
  bool admits(double value) const {
    return std::isfinite(value) && (lowestExcluded ? value > lowest : value >= lowest) &&
           value <= highest;
  }
};

template <class P>
using ParameterTable = std::vector<ParameterSpec<P>>;

/// Throws Error "<who> parameter '<name>' = <value> is invalid: ..." for the
/// first knob of p outside its range.
template <class P>
void validateParameters(const ParameterTable<P>& table, const P& p, const std::string& who) {
  for (const ParameterSpec<P>& spec : table) {
    const double value = spec.valueIn(p);
    if (spec.admits(value)) continue;
    std::ostringstream message;
    message << who << " parameter '" << spec.name << "' = " << value
            << " is invalid: it must be finite and " << (spec.lowestExcluded ? "> " : ">= ")
            << spec.lowest;
    if (spec.highest < std::numeric_limits<double>::max()) message << " and <= " << spec.highest;
    throw Error(message.str());
  }
}

}  // namespace cdf_mppi
