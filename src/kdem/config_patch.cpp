#include "kdem/config_patch.hpp"

#include <cmath>

#include "kdem/config_error.hpp"
#include "kdem/config_reader.hpp"
#include "kdem/toml_writer.hpp"

namespace kdem {

std::string config_with_value(const std::string& text, const std::string& source_name, const std::string& dotted_key,
                              double value) {
  const size_t dot = dotted_key.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == dotted_key.size() ||
      dotted_key.find('.', dot + 1) != std::string::npos)
    throw ConfigError("config error: sweep key '" + dotted_key +
                      "' (--vary or --with): name a key as table.key, e.g. hopper.orifice_width");
  if (!std::isfinite(value))
    throw ConfigError("config error: sweep key " + dotted_key + ": the value must be a finite number");
  const std::string table_name = dotted_key.substr(0, dot), key = dotted_key.substr(dot + 1);
  std::unique_ptr<toml::table> doc = parse_toml(text, source_name);
  toml::node* node = doc->get(table_name);
  if (node == nullptr) node = &doc->insert_or_assign(table_name, toml::table{}).first->second;
  toml::table* table = node->as_table();
  if (table == nullptr)
    throw ConfigError("config error: sweep key " + dotted_key + ": '" + table_name + "' in " + source_name +
                      " is not a table");
  // An integral value is written as an integer: integer keys need one, number keys take one.
  if (written_as_integer(value))
    table->insert_or_assign(key, static_cast<int64_t>(value));
  else
    table->insert_or_assign(key, value);
  return to_toml_string(*doc);
}

bool written_as_integer(double value) { return value == std::floor(value) && std::fabs(value) < 9.0e15; }

std::string config_without_table(const std::string& text, const std::string& source_name, const std::string& table) {
  std::unique_ptr<toml::table> doc = parse_toml(text, source_name);
  doc->erase(table);
  return to_toml_string(*doc);
}

}  // namespace kdem
