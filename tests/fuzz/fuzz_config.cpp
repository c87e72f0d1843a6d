// libFuzzer harness for the config loader (issue 5): any byte string is either a config or a
// ConfigError. A crash, a sanitizer report, a hang (libFuzzer's -timeout) or any other exception
// type is a bug: bad input must always come back as a message naming the key.
//
// Built and run by scripts/fuzz-config (clang++ -fsanitize=fuzzer,address,undefined); registered as
// the opt-in ctest `fuzz_config` with -DKDEM_FUZZ=ON.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include <typeinfo>

#include "kdem/config_reader.hpp"
#include "fuzz/load_config_text.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    kdem::test::load_config_text(text, "fuzz.toml");
  } catch (const kdem::ConfigError&) {
    // The expected answer to bad input.
  } catch (const std::exception& e) {
    std::fprintf(stderr, "config loader threw %s, not a ConfigError: %s\n", typeid(e).name(), e.what());
    std::abort();
  }
  return 0;
}
