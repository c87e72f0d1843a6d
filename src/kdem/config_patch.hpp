#pragma once
// One value of a TOML config replaced (or added): how a parameter sweep makes each case's config
// from the base config, so that a case is an ordinary config a user can run on its own.
#include <string>

namespace kdem {

// `text` (parsed as `source_name`) with `dotted_key` ("table.key", e.g. "hopper.orifice_width")
// set to `value`; the table is created when missing. An integral value is written as an integer
// (which integer and number keys alike accept). Throws ConfigError for TOML syntax errors and for a key that is not "table.key" or whose
// table is not a table; whether the key exists and the value is allowed is the config reader's to
// say, with its usual messages, when the result is parsed.
std::string config_with_value(const std::string& text, const std::string& source_name, const std::string& dotted_key,
                              double value);

// Whether config_with_value writes `value` as an integer: integral and exactly representable as one.
bool written_as_integer(double value);

// `text` without its table `table` (none: unchanged), as TOML text in the resolved form
// (to_toml_string): two runs whose configs agree but for [analysis] are the same simulation.
std::string config_without_table(const std::string& text, const std::string& source_name, const std::string& table);

}  // namespace kdem
