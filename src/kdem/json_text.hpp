#pragma once
// JSON values written by hand (summary.json, sweep.json): numbers with 10 significant digits and
// null for NaN or infinity, strings quoted and escaped.
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

namespace kdem {

inline std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream s;
  s << std::setprecision(10) << v;
  return s.str();
}

inline std::string json_string(const std::string& text) {
  std::string out = "\"";
  for (char ch : text) {
    if (ch == '"' || ch == '\\') out += '\\', out += ch;
    else if (ch == '\n') out += "\\n";
    else out += ch;
  }
  return out + "\"";
}

}  // namespace kdem
