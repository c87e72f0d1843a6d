#pragma once
// What `kdem run` does with a config's text, minus the run: find the scene kind, then parse and
// validate that scene's config. Bad input throws ConfigError; anything else escaping is a bug.
#include <string>

#include "kdem/hopper_config.hpp"
#include "kdem/scene_config.hpp"

namespace kdem::test {

inline void load_config_text(const std::string& text, const std::string& name) {
  if (config_scene_kind(text, name) == "hopper")
    (void)parse_hopper_config(text, name);
  else
    (void)parse_scene_config(text, name);
}

}  // namespace kdem::test
