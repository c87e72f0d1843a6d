#pragma once
// One HDF5 output file, written piece by piece from the host: datasets and attributes at absolute
// paths, with the groups above them made on demand. flush() after each piece leaves a file that any
// reader opens, so a run that stops early still leaves its results readable. The same class reopens
// a finished run file (append or read-only) so that post-processing can read what the run wrote
// and add its own results beside it.
#include <cstdint>
#include <string>
#include <vector>

namespace kdem {

// create: a new file, truncating any file already there. append: an existing HDF5 file, opened
// read-write. read: an existing HDF5 file, opened read-only; every writer then throws.
enum class H5Mode { create, append, read };

class H5Output {
 public:
  // Same as H5Output(path, H5Mode::create).
  explicit H5Output(const std::string& path);
  // Opens `path` in `mode`. Throws std::runtime_error naming the path and HDF5's reason (e.g.
  // "No such file or directory", or "file signature not found" for a file that is not HDF5).
  H5Output(const std::string& path, H5Mode mode);
  ~H5Output();  // closes the file; never throws
  // One owner per open file: a copy would close it twice. A moved-from H5Output holds no file; any
  // call on it throws std::runtime_error, except exists() and has_attribute(), which answer false.
  H5Output(const H5Output&) = delete;
  H5Output& operator=(const H5Output&) = delete;
  H5Output(H5Output&& other) noexcept;
  H5Output& operator=(H5Output&& other) noexcept;  // closes the file this one held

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
  // A read-only file has nothing to push: flush() does nothing there.
  void flush();

  // Readers. Each throws std::runtime_error naming the file and the object path when the object is
  // missing, is not of the kind asked for (a group where a dataset is wanted), or holds values of
  // the wrong type class; HDF5 converts between sizes and byte orders within a class.

  // Whether a group or dataset is at `object_path` ("/" always is). A missing group above it, a
  // dataset in the middle of the path or a dangling link all answer false; never throws.
  bool exists(const std::string& object_path) const;
  // A numeric dataset, row-major. *rows x *cols is its shape: n x 1 for a 1-D dataset, 1 x 1 for a
  // scalar one; ranks above 2 throw. Integer datasets are converted to double (exact up to 2^53).
  std::vector<double> read_doubles(const std::string& dataset_path, size_t* rows = nullptr,
                                   size_t* cols = nullptr) const;
  // An integer dataset, as read_doubles; floating-point datasets throw rather than being truncated.
  std::vector<long> read_longs(const std::string& dataset_path, size_t* rows = nullptr,
                               size_t* cols = nullptr) const;
  // A 1-D (or scalar: one element) dataset of strings, variable- or fixed-length.
  std::vector<std::string> read_strings(const std::string& dataset_path) const;
  // A scalar string dataset, as write_text writes it.
  std::string read_text(const std::string& dataset_path) const;
  // Attribute `name` of the group or dataset at `object_path`; it must hold exactly one value.
  // attribute_double converts integers; attribute_long refuses floating-point values.
  double attribute_double(const std::string& object_path, const std::string& name) const;
  long attribute_long(const std::string& object_path, const std::string& name) const;
  std::string attribute_string(const std::string& object_path, const std::string& name) const;
  // Whether the object at `object_path` exists and has attribute `name`; never throws.
  bool has_attribute(const std::string& object_path, const std::string& name) const;
  // Names of the links (groups, datasets, ...) in the group at `group_path`, sorted by byte value.
  std::vector<std::string> children(const std::string& group_path) const;

  const std::string& path() const { return path_; }
  H5Mode mode() const { return mode_; }

 private:
  // Throw std::runtime_error naming the path when there is no open file / no writable file.
  void require_open(const std::string& action, const std::string& object_path) const;
  void require_writable(const std::string& action, const std::string& object_path) const;

  std::string path_;
  H5Mode mode_ = H5Mode::create;
  int64_t file_ = -1;  // HDF5 file id (hid_t); held as int64_t so this header needs no hdf5.h
};

}  // namespace kdem
