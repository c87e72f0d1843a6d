#pragma once
// The scene description (scene.toml) that comes with each set of LAMMPS golden dumps. Read in its
// own translation unit, built without Kokkos: toml++ does not compile under nvcc (CMakeLists.txt),
// while the tests that use these values do.
#include <array>
#include <memory>
#include <string>
#include <vector>

namespace kdem::test {

class GoldenScene {
 public:
  explicit GoldenScene(const std::string& path);
  ~GoldenScene();
  GoldenScene(const GoldenScene&) = delete;
  GoldenScene& operator=(const GoldenScene&) = delete;

  // Each throws std::runtime_error naming the file and key when it is missing or of another type.
  double number(const std::string& key) const;
  std::array<double, 3> vec3(const std::string& key) const;
  std::vector<long> integers(const std::string& key) const;
  std::array<bool, 3> flags3(const std::string& key) const;

 private:
  struct Table;
  std::string path_;
  std::unique_ptr<Table> table_;
};

}  // namespace kdem::test
