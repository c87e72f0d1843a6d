#pragma once
// Validated reading of TOML tables: every getter names the key, the value and the allowed range in
// its error, records the value it settled on (defaults included) into a "resolved" table, and
// finish() rejects keys nobody asked for, suggesting the nearest known key.
#include <array>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "kdem/config_error.hpp"
#include "kdem/toml_writer.hpp"

namespace kdem {

struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
  bool contains(double v) const;
  std::string describe() const;
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static Range closed(double a, double b) { return {a, b, false, false}; }
  static Range half_open(double a, double b) { return {a, b, false, true}; }
  static Range any() { return {}; }
};

class TableReader {
 public:
  // `path` names the table in messages ("contact", "walls[2]"); `resolved` receives the values used.
  TableReader(const toml::table& table, std::string path, toml::table& resolved);

  double number(const std::string& key, Range range, std::optional<double> fallback = std::nullopt);
  long integer(const std::string& key, Range range, std::optional<long> fallback = std::nullopt);
  bool boolean(const std::string& key, std::optional<bool> fallback = std::nullopt);
  std::string string(const std::string& key, const std::vector<std::string>& allowed,
                     std::optional<std::string> fallback = std::nullopt);
  std::array<double, 3> vec3(const std::string& key, std::optional<std::array<double, 3>> fallback = std::nullopt);
  std::array<bool, 3> bool3(const std::string& key, std::optional<std::array<bool, 3>> fallback = std::nullopt);
  std::vector<double> numbers(const std::string& key, Range range, std::vector<double> fallback);
  bool has(const std::string& key) const;

  // A sub-table; a missing optional one reads as empty (so its defaults apply).
  TableReader table(const std::string& key, bool required = false);
  // An array of tables ([[walls]]); missing reads as empty.
  std::vector<TableReader> tables(const std::string& key);

  // Unknown keys are errors (with a did-you-mean). Call after all reads of this table.
  void finish() const;
  const std::string& path() const { return path_; }
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

 private:
  std::string qualified(const std::string& key) const;
  const toml::table* table_;
  std::string path_;
  toml::table* resolved_;
  std::vector<std::string> used_;
  std::vector<std::shared_ptr<toml::table>> owned_empty_;
};

// Parses TOML text; syntax errors become ConfigError with the source position.
std::unique_ptr<toml::table> parse_toml(const std::string& text, const std::string& source_name);
std::string nearest_key(const std::string& key, const std::vector<std::string>& known);

}  // namespace kdem
