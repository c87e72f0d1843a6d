#include "golden_scene.hpp"

#include <stdexcept>
#include <toml++/toml.h>

namespace kdem::test {

struct GoldenScene::Table {
  toml::table t;
};

GoldenScene::GoldenScene(const std::string& path) : path_(path), table_(std::make_unique<Table>()) {
  try {
    table_->t = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw std::runtime_error(path + ": " + std::string(e.description()));
  }
}

GoldenScene::~GoldenScene() = default;

namespace {

[[noreturn]] void missing(const std::string& path, const std::string& key, const char* what) {
  throw std::runtime_error(path + ": key '" + key + "' is missing or not " + what);
}

template <class T>
T element(const toml::array& a, size_t k, const std::string& path, const std::string& key, const char* what) {
  if (k >= a.size()) missing(path, key, what);
  const auto v = a[k].value<T>();
  if (!v) missing(path, key, what);
  return *v;
}

}  // namespace

double GoldenScene::number(const std::string& key) const {
  const auto v = table_->t[key].value<double>();
  if (!v) missing(path_, key, "a number");
  return *v;
}

std::array<double, 3> GoldenScene::vec3(const std::string& key) const {
  const toml::array* a = table_->t[key].as_array();
  if (!a || a->size() != 3) missing(path_, key, "an array of 3 numbers");
  std::array<double, 3> out{};
  for (size_t k = 0; k < 3; ++k) out[k] = element<double>(*a, k, path_, key, "an array of 3 numbers");
  return out;
}

std::vector<long> GoldenScene::integers(const std::string& key) const {
  const toml::array* a = table_->t[key].as_array();
  if (!a) missing(path_, key, "an array of integers");
  std::vector<long> out;
  for (size_t k = 0; k < a->size(); ++k) out.push_back(element<long>(*a, k, path_, key, "an array of integers"));
  return out;
}

std::array<bool, 3> GoldenScene::flags3(const std::string& key) const {
  const toml::array* a = table_->t[key].as_array();
  if (!a || a->size() != 3) missing(path_, key, "an array of 3 booleans");
  std::array<bool, 3> out{};
  for (size_t k = 0; k < 3; ++k) out[k] = element<bool>(*a, k, path_, key, "an array of 3 booleans");
  return out;
}

}  // namespace kdem::test
