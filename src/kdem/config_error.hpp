#pragma once
// The exception for bad input (a config key out of range, a missing file, a run that cannot be
// resumed): the app maps it to exit status 2. Its own header so that code which only throws it
// does not pull in the TOML reader (toml++ does not compile under nvcc, see CMakeLists.txt).
#include <stdexcept>

namespace kdem {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace kdem
