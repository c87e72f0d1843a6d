#pragma once
// TOML text from a toml++ table, written by us rather than by toml++'s formatter: every float in
// shortest round-trip form (the resolved config in an output must reproduce the run exactly) and
// without the formatter's width estimate, which converts log10 of values below 1 to an unsigned
// integer (undefined behaviour, found by the config fuzzer in toml++ 3.3).
#include <string>

#include <toml++/toml.h>

namespace kdem {

// Keys in table order (toml++ tables are sorted), plain values first, then [sub.tables] and
// [[arrays.of.tables]]. Parsing the result gives back an equal table.
std::string to_toml_string(const toml::table& t);
// One value as TOML text (inline arrays and tables), for messages that quote what the user wrote.
std::string to_toml_value(const toml::node& n);

}  // namespace kdem
