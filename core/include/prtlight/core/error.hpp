#pragma once
#include <stdexcept>
#include <string>

namespace prtlight {

// The one error type for a user's bad input or a recoverable failure (missing file, bad order, NaN
// direction). Its message is meant to be shown to the user as it is.
class Error : public std::runtime_error {
public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

} // namespace prtlight
