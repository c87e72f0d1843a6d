#include "kdem/toml_writer.hpp"

#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace kdem {

namespace {

bool is_bare_key(const std::string& k) {
  if (k.empty()) return false;
  for (char c : k)
    if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-'))
      return false;
  return true;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out + "\"";
}

std::string key_text(const std::string& k) { return is_bare_key(k) ? k : quoted(k); }

// Shortest text that reads back as the same double, always recognisable as a float.
std::string float_text(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  int digits = 1;
  for (; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  std::string s(buf);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  // TOML wants a digit on both sides of '.', and an exponent without a leading '+' is fine as is.
  return s;
}

std::string value_text(const toml::node& n);

std::string array_text(const toml::array& a) {
  std::string s = "[";
  for (size_t k = 0; k < a.size(); ++k) s += (k ? ", " : "") + value_text(a[k]);
  return s + "]";
}

std::string inline_table_text(const toml::table& t) {
  std::string s = "{";
  bool first = true;
  for (const auto& [k, v] : t) {
    s += (first ? " " : ", ") + key_text(std::string(k.str())) + " = " + value_text(v);
    first = false;
  }
  return s + (first ? "}" : " }");
}

std::string value_text(const toml::node& n) {
  if (const auto* v = n.as_string()) return quoted(v->get());
  if (const auto* v = n.as_integer()) return std::to_string(v->get());
  if (const auto* v = n.as_floating_point()) return float_text(v->get());
  if (const auto* v = n.as_boolean()) return v->get() ? "true" : "false";
  if (const auto* v = n.as_array()) return array_text(*v);
  if (const auto* v = n.as_table()) return inline_table_text(*v);
  std::ostringstream s;  // dates and times: toml++'s own text for them is well defined
  if (const auto* v = n.as_date()) s << *v;
  else if (const auto* v = n.as_time()) s << *v;
  else if (const auto* v = n.as_date_time()) s << *v;
  return s.str();
}

bool is_array_of_tables(const toml::node& n) {
  const auto* a = n.as_array();
  if (!a || a->empty()) return false;
  for (const auto& e : *a)
    if (!e.is_table()) return false;
  return true;
}

void write_table(std::string& out, const toml::table& t, const std::string& path) {
  for (const auto& [k, v] : t)
    if (!v.is_table() && !is_array_of_tables(v)) out += key_text(std::string(k.str())) + " = " + value_text(v) + "\n";
  for (const auto& [k, v] : t) {
    const std::string sub = (path.empty() ? "" : path + ".") + key_text(std::string(k.str()));
    if (const auto* st = v.as_table()) {
      out += "\n[" + sub + "]\n";
      write_table(out, *st, sub);
    } else if (is_array_of_tables(v)) {
      for (const auto& e : *v.as_array()) {
        out += "\n[[" + sub + "]]\n";
        write_table(out, *e.as_table(), sub);
      }
    }
  }
}

}  // namespace

std::string to_toml_value(const toml::node& n) { return value_text(n); }

std::string to_toml_string(const toml::table& t) {
  std::string out;
  write_table(out, t, "");
  return out;
}

}  // namespace kdem
