#include "kdem/config_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <toml++/toml.h>

namespace kdem {

bool Range::contains(double v) const {
  // No setting means anything at infinity (TOML's inf): a step count, a particle count or a length
  // derived from it would overflow, so inf is outside every range, half-open ones included.
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string Range::describe() const {
  std::ostringstream s;
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi) {
    s << "in " << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
  } else if (has_lo) {
    s << (lo_open ? "> " : ">= ") << lo;
  } else if (has_hi) {
    s << (hi_open ? "< " : "<= ") << hi;
  } else {
    s << "a finite number";
  }
  return s.str();
}

namespace {

std::string render(const toml::node& n) {
  std::ostringstream s;
  if (auto v = n.as_string())
    s << '"' << v->get() << '"';
  else if (n.is_table())
    s << "a table";
  else if (n.is_array_of_tables())
    s << "an array of tables";
  else
    s << to_toml_value(n);  // not toml++'s own printer: its float formatting is undefined below 1
  return s.str();
}

const char* type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    default: return "a date/time";
  }
}

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::optional<double> as_number(const toml::node& n) {
  if (auto i = n.as_integer()) return static_cast<double>(i->get());
  if (auto f = n.as_floating_point()) return f->get();
  return std::nullopt;
}

}  // namespace

std::string nearest_key(const std::string& key, const std::vector<std::string>& known) {
  std::string best;
  size_t best_d = std::numeric_limits<size_t>::max();
  for (const auto& k : known) {
    const size_t d = edit_distance(key, k);
    if (d < best_d) best_d = d, best = k;
  }
  return best_d <= std::max<size_t>(2, key.size() / 3) ? best : std::string();
}

TableReader::TableReader(const toml::table& table, std::string path, toml::table& resolved)
    : table_(&table), path_(std::move(path)), resolved_(&resolved) {}

std::string TableReader::qualified(const std::string& key) const {
  return path_.empty() ? key : "[" + path_ + "]." + key;
}

void TableReader::fail(const std::string& key, const std::string& message) const {
  // A key that is absent (missing, or its default rejected) is often a misspelt one: name it.
  std::string hint;
  if (!table_->contains(key))
    for (const auto& [k, v] : *table_) {
      const std::string written(k.str());
      if (std::find(used_.begin(), used_.end(), written) == used_.end() && nearest_key(written, {key}) == key)
        hint = " (the table has \"" + written + "\": a misspelling of \"" + key + "\"?)";
    }
  throw ConfigError("config error: " + qualified(key) + ": " + message + hint);
}

bool TableReader::has(const std::string& key) const { return table_->contains(key); }

double TableReader::number(const std::string& key, Range range, std::optional<double> fallback) {
  used_.push_back(key);
  double value;
  if (const toml::node* n = table_->get(key)) {
    auto v = as_number(*n);
    if (!v) fail(key, render(*n) + " is " + type_name(*n) + "; expected a number " + range.describe());
    value = *v;
  } else if (fallback) {
    value = *fallback;
  } else {
    fail(key, "missing; required, a number " + range.describe());
  }
  if (!range.contains(value)) {
    std::ostringstream s;
    s << value << (table_->contains(key) ? "" : " (the default)") << " is out of range; allowed: " << range.describe();
    fail(key, s.str());
  }
  resolved_->insert_or_assign(key, value);
  return value;
}

long TableReader::integer(const std::string& key, Range range, std::optional<long> fallback) {
  used_.push_back(key);
  long value;
  if (const toml::node* n = table_->get(key)) {
    auto v = n->as_integer();
    if (!v) fail(key, render(*n) + " is " + type_name(*n) + "; expected an integer " + range.describe());
    value = static_cast<long>(v->get());
  } else if (fallback) {
    value = *fallback;
  } else {
    fail(key, "missing; required, an integer " + range.describe());
  }
  if (!range.contains(static_cast<double>(value))) {
    std::ostringstream s;
    s << value << " is out of range; allowed: " << range.describe();
    fail(key, s.str());
  }
  resolved_->insert_or_assign(key, static_cast<int64_t>(value));
  return value;
}

bool TableReader::boolean(const std::string& key, std::optional<bool> fallback) {
  used_.push_back(key);
  bool value;
  if (const toml::node* n = table_->get(key)) {
    auto v = n->as_boolean();
    if (!v) fail(key, render(*n) + " is " + type_name(*n) + "; expected true or false");
    value = v->get();
  } else if (fallback) {
    value = *fallback;
  } else {
    fail(key, "missing; required, true or false");
  }
  resolved_->insert_or_assign(key, value);
  return value;
}

std::string TableReader::string(const std::string& key, const std::vector<std::string>& allowed,
                                std::optional<std::string> fallback) {
  used_.push_back(key);
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + ("\"" + a + "\"");
  std::string value;
  if (const toml::node* n = table_->get(key)) {
    auto v = n->as_string();
    if (!v) fail(key, render(*n) + " is " + type_name(*n) + "; expected a string");
    value = v->get();
  } else if (fallback) {
    value = *fallback;
  } else {
    fail(key, "missing; required, a string");
  }
  if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), value) == allowed.end())
    fail(key, "\"" + value + "\" is not allowed; allowed: " + list);
  resolved_->insert_or_assign(key, value);
  return value;
}

std::array<double, 3> TableReader::vec3(const std::string& key, std::optional<std::array<double, 3>> fallback) {
  used_.push_back(key);
  std::array<double, 3> value{};
  if (const toml::node* n = table_->get(key)) {
    const toml::array* arr = n->as_array();
    if (!arr || arr->size() != 3) fail(key, render(*n) + " is not an array of 3 numbers [x, y, z]");
    for (size_t a = 0; a < 3; ++a) {
      auto v = as_number(*arr->get(a));
      if (!v || !std::isfinite(*v)) fail(key, render(*n) + " is not an array of 3 finite numbers [x, y, z]");
      value[a] = *v;
    }
  } else if (fallback) {
    value = *fallback;
  } else {
    fail(key, "missing; required, an array of 3 numbers [x, y, z]");
  }
  toml::array out;
  for (double v : value) out.push_back(v);
  resolved_->insert_or_assign(key, std::move(out));
  return value;
}

std::array<bool, 3> TableReader::bool3(const std::string& key, std::optional<std::array<bool, 3>> fallback) {
  used_.push_back(key);
  std::array<bool, 3> value{};
  if (const toml::node* n = table_->get(key)) {
    const toml::array* arr = n->as_array();
    if (!arr || arr->size() != 3) fail(key, render(*n) + " is not an array of 3 booleans");
    for (size_t a = 0; a < 3; ++a) {
      auto v = arr->get(a)->as_boolean();
      if (!v) fail(key, render(*n) + " is not an array of 3 booleans");
      value[a] = v->get();
    }
  } else if (fallback) {
    value = *fallback;
  } else {
    fail(key, "missing; required, an array of 3 booleans");
  }
  toml::array out;
  for (bool v : value) out.push_back(v);
  resolved_->insert_or_assign(key, std::move(out));
  return value;
}

std::vector<double> TableReader::numbers(const std::string& key, Range range, std::vector<double> fallback) {
  used_.push_back(key);
  std::vector<double> value = fallback;
  if (const toml::node* n = table_->get(key)) {
    const toml::array* arr = n->as_array();
    if (!arr) fail(key, render(*n) + " is not an array of numbers");
    value.clear();
    for (size_t a = 0; a < arr->size(); ++a) {
      auto v = as_number(*arr->get(a));
      if (!v || !range.contains(*v)) fail(key, "element " + std::to_string(a) + " must be a number " + range.describe());
      value.push_back(*v);
    }
  }
  toml::array out;
  for (double v : value) out.push_back(v);
  resolved_->insert_or_assign(key, std::move(out));
  return value;
}

TableReader TableReader::table(const std::string& key, bool required) {
  used_.push_back(key);
  const toml::node* n = table_->get(key);
  const std::string sub = path_.empty() ? key : path_ + "." + key;
  auto& res = *resolved_->insert_or_assign(key, toml::table{}).first->second.as_table();
  if (!n) {
    if (required) fail(key, "missing; required table [" + sub + "]");
    owned_empty_.push_back(std::make_shared<toml::table>());
    return TableReader(*owned_empty_.back(), sub, res);
  }
  if (!n->is_table()) fail(key, render(*n) + " is " + type_name(*n) + "; expected a table [" + sub + "]");
  return TableReader(*n->as_table(), sub, res);
}

std::vector<TableReader> TableReader::tables(const std::string& key) {
  used_.push_back(key);
  std::vector<TableReader> out;
  const toml::node* n = table_->get(key);
  if (!n) return out;
  const toml::array* arr = n->as_array();
  if (!arr || !arr->is_array_of_tables()) fail(key, "expected an array of tables ([[" + key + "]] blocks)");
  auto& res = *resolved_->insert_or_assign(key, toml::array{}).first->second.as_array();
  for (size_t k = 0; k < arr->size(); ++k) {
    res.push_back(toml::table{});
    out.emplace_back(*arr->get(k)->as_table(), key + "[" + std::to_string(k) + "]", *res.back().as_table());
  }
  return out;
}

void TableReader::finish() const {
  for (const auto& [k, v] : *table_) {
    const std::string key(k.str());
    if (std::find(used_.begin(), used_.end(), key) != used_.end()) continue;
    const std::string guess = nearest_key(key, used_);
    fail(key, "unknown key" + (guess.empty() ? std::string() : "; did you mean \"" + guess + "\"?") +
                  " (known here: " + [&] {
                    std::string s;
                    for (const auto& u : used_) s += (s.empty() ? "" : ", ") + u;
                    return s;
                  }() + ")");
  }
}

namespace {

// toml++ 3.3 (the Debian package) classifies non-ASCII characters with a whitespace test that reaches
// __builtin_unreachable for most code points below U+049A (°, µ, §, é, ...) and some higher ones:
// undefined behaviour, found by the config fuzzer, even inside comments of malformed files. So toml++
// is only ever given ASCII: comment text is dropped here (the '#' and the line stay, so positions in
// later messages are unchanged), a leading UTF-8 byte-order mark is dropped, and any other non-ASCII
// byte is a ConfigError with its position. kdem's keys and values are all ASCII; units and symbols
// belong in comments, where anything goes.
std::string ascii_for_toml(const std::string& text, const std::string& source_name) {
  enum class State { normal, comment, basic, literal, multi_basic, multi_literal } state = State::normal;
  std::string out;
  out.reserve(text.size());
  size_t i = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  int line = 1, column = 1;
  auto starts = [&](size_t at, const char* token) { return text.compare(at, std::strlen(token), token) == 0; };
  const char* triple_double = "\"\"\"";
  const char* triple_single = "'''";
  auto take = [&](size_t count) {
    out.append(text, i, count);
    i += count;
    column += static_cast<int>(count);
  };
  while (i < text.size()) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      if (state == State::comment || state == State::basic || state == State::literal) state = State::normal;
      out += '\n';
      ++i;
      ++line;
      column = 1;
      continue;
    }
    if (state == State::comment) {  // dropped
      ++i;
      ++column;
      continue;
    }
    if (c >= 0x80) {
      std::ostringstream s;
      s << "config error: " << source_name << ":" << line << ":" << column
        << ": a non-ASCII character outside a comment (byte 0x" << std::hex << static_cast<int>(c)
        << "); keys and values are ASCII: write units and symbols in a comment";
      throw ConfigError(s.str());
    }
    switch (state) {
      case State::normal:
        if (c == '#') state = State::comment;
        else if (starts(i, triple_double)) state = State::multi_basic, take(2);
        else if (starts(i, triple_single)) state = State::multi_literal, take(2);
        else if (c == '"') state = State::basic;
        else if (c == '\'') state = State::literal;
        break;
      case State::basic:
      case State::multi_basic:
        if (c == '\\' && i + 1 < text.size() && text[i + 1] != '\n' && static_cast<unsigned char>(text[i + 1]) < 0x80) {
          take(1);  // the escaped character is taken below
        } else if (state == State::basic && c == '"') {
          state = State::normal;
        } else if (state == State::multi_basic && starts(i, triple_double)) {
          state = State::normal, take(2);
        }
        break;
      case State::literal:
        if (c == '\'') state = State::normal;
        break;
      case State::multi_literal:
        if (starts(i, triple_single)) state = State::normal, take(2);
        break;
      case State::comment:
        break;
    }
    take(1);
  }
  return out;
}

}  // namespace

std::unique_ptr<toml::table> parse_toml(const std::string& text, const std::string& source_name) {
  const std::string ascii = ascii_for_toml(text, source_name);
  try {
    return std::make_unique<toml::table>(toml::parse(ascii, source_name));
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << "config error: " << source_name << ":" << e.source().begin.line << ":" << e.source().begin.column
      << ": TOML syntax: " << e.description();
    throw ConfigError(s.str());
  }
}

}  // namespace kdem
