#pragma once
// One HDF5 output file, written piece by piece from the host: datasets and attributes at absolute
// paths, with the groups above them made on demand. flush() after each piece leaves a file that any
// reader opens, so a run that stops early still leaves its results readable.
#include <cstdint>
#include <string>
#include <vector>

namespace kdem {

class H5Output {
 public:
  // Creates `path`, truncating any file already there. Throws std::runtime_error naming the path and
  // HDF5's reason (e.g. "No such file or directory") when the file cannot be created.
  explicit H5Output(const std::string& path);
  ~H5Output();  // closes the file; never throws
  H5Output(const H5Output&) = delete;
  H5Output& operator=(const H5Output&) = delete;

  // Scalar attribute `name` on the group or dataset at `object_path` ("/" is the root; a missing
  // group is created). Setting an attribute that exists replaces it, so a flag can flip 0 -> 1.
  // Strings are stored as variable-length UTF-8, doubles as 64-bit floats, longs as 64-bit ints.
  void set_attribute(const std::string& object_path, const std::string& name, const std::string& value);
  void set_attribute(const std::string& object_path, const std::string& name, double value);
  void set_attribute(const std::string& object_path, const std::string& name, long value);
  // An int literal would be ambiguous between long and double; it means an integer.
  void set_attribute(const std::string& object_path, const std::string& name, int value) {
    set_attribute(object_path, name, static_cast<long>(value));
  }

  // A rows x cols row-major table at `dataset_path`; cols == 1 writes a 1-D dataset of length rows,
  // rows == 0 an empty one. Missing groups are created and an object already at the path is replaced
  // (HDF5 does not reuse the old space, so replacing is for small items, not per-step bulk data).
  // Throws std::invalid_argument when data.size() != rows * cols or cols == 0.
  void write(const std::string& dataset_path, const std::vector<double>& data, size_t rows, size_t cols = 1);
  void write(const std::string& dataset_path, const std::vector<long>& data, size_t rows, size_t cols = 1);  // 64-bit ints
  // A 1-D dataset of variable-length UTF-8 strings.
  void write(const std::string& dataset_path, const std::vector<std::string>& strings);
  // A scalar variable-length UTF-8 string, e.g. a whole TOML config.
  void write_text(const std::string& dataset_path, const std::string& text);

  // Pushes everything written so far to disk, so a reader sees a valid file while the run goes on.
  void flush();

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int64_t file_ = -1;  // HDF5 file id (hid_t); held as int64_t so this header needs no hdf5.h
};

}  // namespace kdem
