// H5Output on the HDF5 C API. Every HDF5 call is checked; a failure becomes std::runtime_error with
// the file, the object path and the innermost message of HDF5's error stack (HDF5's own printing of
// that stack to stderr is switched off while H5Output is inside the library).
#include "kdem/h5_output.hpp"

#include <hdf5.h>

#include <algorithm>
#include <stdexcept>
#include <type_traits>
#include <utility>

namespace kdem {
namespace {

static_assert(std::is_same<hid_t, int64_t>::value, "h5_output.hpp keeps the file id as int64_t");

// Owns an HDF5 id and closes it on scope exit, so a thrown error leaves no object open (an open
// object would keep H5Fclose from closing the file).
class Id {
 public:
  Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Id(Id&& other) noexcept : id_(std::exchange(other.id_, -1)), close_(other.close_) {}
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  // Closes the id held, then takes the other's: lets a helper hand back a second id it opened.
  Id& operator=(Id&& other) noexcept {
    if (this != &other) {
      if (id_ >= 0) close_(id_);
      id_ = std::exchange(other.id_, -1);
      close_ = other.close_;
    }
    return *this;
  }
  ~Id() {
    if (id_ >= 0) close_(id_);
  }
  operator hid_t() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

// Saves the caller's automatic error printing, turns it off, and restores it on scope exit, so
// other HDF5 users in the process keep their setting.
class ErrorPrintingOff {
 public:
  ErrorPrintingOff() {
    H5Eget_auto2(H5E_DEFAULT, &print_, &print_data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~ErrorPrintingOff() { H5Eset_auto2(H5E_DEFAULT, print_, print_data_); }
  ErrorPrintingOff(const ErrorPrintingOff&) = delete;
  ErrorPrintingOff& operator=(const ErrorPrintingOff&) = delete;

 private:
  H5E_auto2_t print_ = nullptr;
  void* print_data_ = nullptr;
};

// The innermost entry says what actually went wrong (e.g. the errno text of a failed open); the
// outer ones only repeat "unable to create file" up the call chain.
herr_t keep_innermost(unsigned depth, const H5E_error2_t* error, void* reason) {
  if (depth == 0 && error->desc) *static_cast<std::string*>(reason) = error->desc;
  return 0;
}

std::string hdf5_reason() {
  std::string reason;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, keep_innermost, &reason);
  return reason.empty() ? "unknown HDF5 error" : reason;
}

// Must run right after the failed call: the next HDF5 API call clears the error stack.
[[noreturn]] void fail(const std::string& what) { throw std::runtime_error(what + ": " + hdf5_reason()); }

std::string in_file(const std::string& file_path, const std::string& action, const std::string& object_path) {
  return "HDF5 file " + file_path + ": cannot " + action + " " + object_path;
}

// A variable-length UTF-8 string type: h5py reads these back as str, not bytes.
Id utf8_string_type() {
  Id type(H5Tcopy(H5T_C_S1), H5Tclose);
  if (!type.valid() || H5Tset_size(type, H5T_VARIABLE) < 0 || H5Tset_cset(type, H5T_CSET_UTF8) < 0)
    fail("cannot make the HDF5 string type");
  return type;
}

// Link creation that makes the missing groups above the new object.
Id with_intermediate_groups() {
  Id lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  if (!lcpl.valid() || H5Pset_create_intermediate_group(lcpl, 1) < 0)
    fail("cannot make the HDF5 link creation property list");
  return lcpl;
}

// H5Lexists fails, rather than answering false, when a group above the link is missing, so each
// prefix of the path is tested in turn. "/" always exists.
bool link_exists(hid_t file, const std::string& path) {
  std::string prefix;
  size_t begin = 0;
  while (begin < path.size()) {
    size_t end = path.find('/', begin);
    if (end == std::string::npos) end = path.size();
    if (end > begin) {
      prefix += "/" + path.substr(begin, end - begin);
      if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    }
    begin = end + 1;
  }
  return true;
}

Id open_or_create_object(hid_t file, const std::string& file_path, const std::string& object_path) {
  if (!link_exists(file, object_path)) {
    Id lcpl = with_intermediate_groups();  // named: closing it before fail() would clear the error stack
    Id group(H5Gcreate2(file, object_path.c_str(), lcpl, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!group.valid()) fail(in_file(file_path, "create group", object_path));
  }
  Id object(H5Oopen(file, object_path.c_str(), H5P_DEFAULT), H5Oclose);
  if (!object.valid()) fail(in_file(file_path, "open", object_path));
  return object;
}

void write_attribute(hid_t file, const std::string& file_path, const std::string& object_path,
                     const std::string& name, hid_t file_type, hid_t memory_type, const void* value) {
  const std::string where = object_path + " attribute " + name;
  Id object = open_or_create_object(file, file_path, object_path);
  const htri_t exists = H5Aexists(object, name.c_str());
  if (exists < 0 || (exists > 0 && H5Adelete(object, name.c_str()) < 0))
    fail(in_file(file_path, "replace", where));
  Id space(H5Screate(H5S_SCALAR), H5Sclose);
  if (!space.valid()) fail(in_file(file_path, "make the dataspace of", where));
  Id attribute(H5Acreate2(object, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attribute.valid()) fail(in_file(file_path, "create", where));
  if (H5Awrite(attribute, memory_type, value) < 0) fail(in_file(file_path, "write", where));
}

// Replaces whatever is at dataset_path with a new contiguous dataset of the given space and fills it.
void write_dataset(hid_t file, const std::string& file_path, const std::string& dataset_path, hid_t file_type,
                   hid_t memory_type, hid_t space, const void* data) {
  if (link_exists(file, dataset_path) && H5Ldelete(file, dataset_path.c_str(), H5P_DEFAULT) < 0)
    fail(in_file(file_path, "replace", dataset_path));
  Id lcpl = with_intermediate_groups();  // named: closing it before fail() would clear the error stack
  Id dataset(H5Dcreate2(file, dataset_path.c_str(), file_type, space, lcpl, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
  if (!dataset.valid()) fail(in_file(file_path, "create dataset", dataset_path));
  // An empty dataset has nothing to write, and HDF5 may reject the null pointer of an empty vector.
  if (H5Sget_simple_extent_npoints(space) > 0 &&
      H5Dwrite(dataset, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    fail(in_file(file_path, "write dataset", dataset_path));
}

template <class T>
void write_table(hid_t file, const std::string& file_path, const std::string& dataset_path,
                 const std::vector<T>& data, size_t rows, size_t cols, hid_t file_type, hid_t memory_type) {
  if (cols == 0 || data.size() != rows * cols)
    throw std::invalid_argument("HDF5 file " + file_path + ": dataset " + dataset_path + " given " +
                                std::to_string(data.size()) + " values for " + std::to_string(rows) + " x " +
                                std::to_string(cols));
  const hsize_t dims[2] = {rows, cols};
  Id space(H5Screate_simple(cols == 1 ? 1 : 2, dims, nullptr), H5Sclose);
  if (!space.valid()) fail(in_file(file_path, "make the dataspace of", dataset_path));
  write_dataset(file, file_path, dataset_path, file_type, memory_type, space, data.data());
}


// ---- reading ----

// For failures found by H5Output itself rather than inside HDF5 (a missing object, a wrong class).
[[noreturn]] void refuse(const std::string& message, const std::string& reason) {
  throw std::runtime_error(message + ": " + reason);
}

// True when `path` names an object that opens: every link on the way exists and the last one
// resolves (a dangling soft link does not). Never throws for a malformed or empty path.
bool object_exists(hid_t file, const std::string& path) {
  if (file < 0 || path.empty()) return false;
  if (!link_exists(file, path)) return false;
  return path.find_first_not_of('/') == std::string::npos || H5Oexists_by_name(file, path.c_str(), H5P_DEFAULT) > 0;
}

// Opens the object at `object_path`, which must be of `kind` (H5I_GROUP or H5I_DATASET; H5I_BADID
// takes any kind). `message` says what the caller was doing, for the error.
Id open_existing(hid_t file, const std::string& message, const std::string& object_path, H5I_type_t kind) {
  if (!object_exists(file, object_path)) refuse(message, object_path + " does not exist");
  Id object(H5Oopen(file, object_path.c_str(), H5P_DEFAULT), H5Oclose);
  if (!object.valid()) fail(message);
  const H5I_type_t found = H5Iget_type(object);
  if (kind != H5I_BADID && found != kind) {
    const char* found_name = found == H5I_GROUP ? "a group" : found == H5I_DATASET ? "a dataset" : "a named datatype";
    refuse(message, object_path + " is " + found_name + ", not " + (kind == H5I_GROUP ? "a group" : "a dataset"));
  }
  return object;
}

std::string class_name(H5T_class_t type_class) {
  switch (type_class) {
    case H5T_INTEGER: return "integers";
    case H5T_FLOAT: return "floating-point numbers";
    case H5T_STRING: return "strings";
    case H5T_COMPOUND: return "compound values";
    case H5T_ENUM: return "enum values";
    case H5T_ARRAY: return "array values";
    default: return "values of HDF5 type class " + std::to_string(static_cast<int>(type_class));
  }
}

// The stored type's class must be one of `allowed` (a value the caller can convert from).
void require_class(hid_t type, const std::string& message, std::initializer_list<H5T_class_t> allowed) {
  const H5T_class_t found = H5Tget_class(type);
  if (found == H5T_NO_CLASS) fail(message);
  if (std::find(allowed.begin(), allowed.end(), found) == allowed.end()) refuse(message, "it holds " + class_name(found));
}

// Shape of a dataset or attribute space, folded to rows x cols (scalar: 1 x 1, 1-D: n x 1).
struct Shape {
  int rank = 0;
  size_t rows = 0, cols = 1;
  size_t count() const { return rows * cols; }
};

Shape shape_of(hid_t space, const std::string& message) {
  if (space < 0) fail(message);
  Shape shape;
  const H5S_class_t space_class = H5Sget_simple_extent_type(space);
  if (space_class == H5S_NO_CLASS) fail(message);
  if (space_class == H5S_NULL) return shape;  // no values at all, e.g. an empty attribute
  if (space_class == H5S_SCALAR) {
    shape.rows = 1;
    return shape;
  }
  shape.rank = H5Sget_simple_extent_ndims(space);
  if (shape.rank < 0) fail(message);
  if (shape.rank > 2) refuse(message, "it has " + std::to_string(shape.rank) + " dimensions, at most 2 are read");
  hsize_t dims[2] = {0, 1};
  if (H5Sget_simple_extent_dims(space, dims, nullptr) < 0) fail(message);
  shape.rows = dims[0];
  shape.cols = shape.rank == 2 ? dims[1] : 1;
  return shape;
}

template <class T>
std::vector<T> read_numbers(hid_t file, const std::string& file_path, const std::string& dataset_path,
                            const char* as, std::initializer_list<H5T_class_t> allowed, hid_t memory_type,
                            size_t* rows, size_t* cols) {
  const std::string message = in_file(file_path, std::string("read ") + as + " from", dataset_path);
  Id dataset = open_existing(file, message, dataset_path, H5I_DATASET);
  Id type(H5Dget_type(dataset), H5Tclose);
  if (!type.valid()) fail(message);
  require_class(type, message, allowed);
  Id space(H5Dget_space(dataset), H5Sclose);
  const Shape shape = shape_of(space, message);
  std::vector<T> values(shape.count());
  // HDF5 may reject the null pointer of an empty vector, and there is nothing to read anyway.
  if (!values.empty() && H5Dread(dataset, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    fail(message);
  if (rows) *rows = shape.rows;
  if (cols) *cols = shape.cols;
  return values;
}

// Frees the strings HDF5 allocated for a variable-length read, whatever happens after the read.
struct VariableStrings {
  std::vector<char*> raw;
  explicit VariableStrings(size_t n) : raw(n, nullptr) {}
  ~VariableStrings() {
    for (char* r : raw)
      if (r) H5free_memory(r);
  }
  VariableStrings(const VariableStrings&) = delete;
  VariableStrings& operator=(const VariableStrings&) = delete;
};

// `count` strings of the stored string type `stored`, which `read(memory_type, buffer)` fills
// (H5Dread or H5Aread). The memory type is a copy of the stored one: HDF5 does not convert between
// ASCII and UTF-8, so the character set must match what is on disk, and either is returned as bytes.
template <class Read>
std::vector<std::string> read_string_values(hid_t stored, size_t count, const std::string& message, Read read) {
  Id memory(H5Tcopy(stored), H5Tclose);
  if (!memory.valid()) fail(message);
  const htri_t variable = H5Tis_variable_str(stored);
  if (variable < 0) fail(message);
  std::vector<std::string> values;
  if (count == 0) return values;
  values.reserve(count);
  if (variable > 0) {
    VariableStrings strings(count);
    if (read(memory, strings.raw.data()) < 0) fail(message);
    for (const char* r : strings.raw) values.emplace_back(r ? r : "");
    return values;
  }
  // Fixed length: each string fills `size` bytes, ended early by a NUL or padded with spaces.
  const size_t size = H5Tget_size(stored);
  const H5T_str_t pad = H5Tget_strpad(stored);
  if (size == 0 || pad == H5T_STR_ERROR) fail(message);
  std::vector<char> buffer(count * size);
  if (read(memory, buffer.data()) < 0) fail(message);
  for (size_t i = 0; i < count; ++i) {
    const char* begin = buffer.data() + i * size;
    size_t length = std::find(begin, begin + size, '\0') - begin;
    if (pad == H5T_STR_SPACEPAD)
      while (length > 0 && begin[length - 1] == ' ') --length;
    values.emplace_back(begin, length);
  }
  return values;
}

// The strings of a dataset, and its rank (0 for a scalar).
std::vector<std::string> read_dataset_strings(hid_t file, const std::string& message,
                                              const std::string& dataset_path, int* rank) {
  Id dataset = open_existing(file, message, dataset_path, H5I_DATASET);
  Id type(H5Dget_type(dataset), H5Tclose);
  if (!type.valid()) fail(message);
  require_class(type, message, {H5T_STRING});
  Id space(H5Dget_space(dataset), H5Sclose);
  const Shape shape = shape_of(space, message);
  if (shape.rank > 1) refuse(message, "it is a 2-D table, not a list of strings");
  *rank = shape.rank;
  const hid_t id = dataset;
  return read_string_values(type, shape.count(), message, [id](hid_t memory, void* buffer) {
    return H5Dread(id, memory, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer);
  });
}

// Opens attribute `name` of the object at `object_path`, checks its type class, and makes sure it
// holds exactly one value (scalar, or an array of one as some writers store it).
Id open_single_attribute(hid_t file, const std::string& message, const std::string& object_path,
                         const std::string& name, std::initializer_list<H5T_class_t> allowed, Id* type) {
  Id object = open_existing(file, message, object_path, H5I_BADID);
  const htri_t exists = H5Aexists(object, name.c_str());
  if (exists < 0) fail(message);
  if (exists == 0) refuse(message, object_path + " has no attribute " + name);
  Id attribute(H5Aopen(object, name.c_str(), H5P_DEFAULT), H5Aclose);
  if (!attribute.valid()) fail(message);
  Id stored(H5Aget_type(attribute), H5Tclose);
  if (!stored.valid()) fail(message);
  require_class(stored, message, allowed);
  Id space(H5Aget_space(attribute), H5Sclose);
  const Shape shape = shape_of(space, message);
  if (shape.count() != 1) refuse(message, "it holds " + std::to_string(shape.count()) + " values, not one");
  *type = std::move(stored);
  return attribute;
}

template <class T>
T read_number_attribute(hid_t file, const std::string& file_path, const std::string& object_path,
                        const std::string& name, const char* as, std::initializer_list<H5T_class_t> allowed,
                        hid_t memory_type) {
  const std::string message = in_file(file_path, std::string("read ") + as + " from", object_path + " attribute " + name);
  Id type(-1, H5Tclose);
  Id attribute = open_single_attribute(file, message, object_path, name, allowed, &type);
  T value{};
  if (H5Aread(attribute, memory_type, &value) < 0) fail(message);
  return value;
}

herr_t collect_name(hid_t, const char* name, const H5L_info_t*, void* names) {
  static_cast<std::vector<std::string>*>(names)->emplace_back(name);
  return 0;
}

}  // namespace

H5Output::H5Output(const std::string& path) : H5Output(path, H5Mode::create) {}

H5Output::H5Output(const std::string& path, H5Mode mode) : path_(path), mode_(mode) {
  ErrorPrintingOff quiet;
  const std::string message = mode == H5Mode::create   ? "cannot create HDF5 file " + path
                              : mode == H5Mode::append ? "cannot open HDF5 file " + path + " for appending"
                                                       : "cannot open HDF5 file " + path + " read-only";
  Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  if (!fapl.valid()) fail(message);
#if H5_VERSION_GE(1, 10, 7)
  // HDF5 1.10 holds an exclusive lock for as long as a writer has the file open, which would make
  // every mid-run reader fail with "unable to lock file"; the writer is the only one that writes.
  // Readers skip the lock too, so a post-processing reader never blocks a writer starting later.
  if (H5Pset_file_locking(fapl, false, true) < 0) fail(message);
#endif
  if (mode == H5Mode::create)
    file_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  else
    file_ = H5Fopen(path.c_str(), mode == H5Mode::append ? H5F_ACC_RDWR : H5F_ACC_RDONLY, fapl);
  if (file_ >= 0) return;
  std::string reason = hdf5_reason();
  // HDF5 says only "file signature not found" for a file that is there but is not HDF5.
  if (mode != H5Mode::create && H5Fis_hdf5(path.c_str()) == 0) reason = "not an HDF5 file (" + reason + ")";
  throw std::runtime_error(message + ": " + reason);
}

H5Output::~H5Output() {
  if (file_ < 0) return;
  ErrorPrintingOff quiet;
  H5Fclose(file_);
}

H5Output::H5Output(H5Output&& other) noexcept
    : path_(std::move(other.path_)), mode_(other.mode_), file_(std::exchange(other.file_, -1)) {}

H5Output& H5Output::operator=(H5Output&& other) noexcept {
  if (this != &other) {
    if (file_ >= 0) {
      ErrorPrintingOff quiet;
      H5Fclose(file_);
    }
    path_ = std::move(other.path_);
    mode_ = other.mode_;
    file_ = std::exchange(other.file_, -1);
  }
  return *this;
}

void H5Output::require_open(const std::string& action, const std::string& object_path) const {
  if (file_ < 0) throw std::runtime_error(in_file(path_, action, object_path) + ": no file is open (moved from)");
}

void H5Output::require_writable(const std::string& action, const std::string& object_path) const {
  require_open(action, object_path);
  if (mode_ == H5Mode::read) throw std::runtime_error(in_file(path_, action, object_path) + ": the file is open read-only");
}

void H5Output::set_attribute(const std::string& object_path, const std::string& name, const std::string& value) {
  require_writable("write", object_path + " attribute " + name);
  ErrorPrintingOff quiet;
  const char* text = value.c_str();
  Id type = utf8_string_type();
  write_attribute(file_, path_, object_path, name, type, type, &text);
}

void H5Output::set_attribute(const std::string& object_path, const std::string& name, double value) {
  require_writable("write", object_path + " attribute " + name);
  ErrorPrintingOff quiet;
  write_attribute(file_, path_, object_path, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
}

void H5Output::set_attribute(const std::string& object_path, const std::string& name, long value) {
  require_writable("write", object_path + " attribute " + name);
  ErrorPrintingOff quiet;
  write_attribute(file_, path_, object_path, name, H5T_STD_I64LE, H5T_NATIVE_LONG, &value);
}

void H5Output::write(const std::string& dataset_path, const std::vector<double>& data, size_t rows, size_t cols) {
  require_writable("write dataset", dataset_path);
  ErrorPrintingOff quiet;
  write_table(file_, path_, dataset_path, data, rows, cols, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE);
}

void H5Output::write(const std::string& dataset_path, const std::vector<long>& data, size_t rows, size_t cols) {
  require_writable("write dataset", dataset_path);
  ErrorPrintingOff quiet;
  write_table(file_, path_, dataset_path, data, rows, cols, H5T_STD_I64LE, H5T_NATIVE_LONG);
}

void H5Output::write(const std::string& dataset_path, const std::vector<std::string>& strings) {
  require_writable("write dataset", dataset_path);
  ErrorPrintingOff quiet;
  std::vector<const char*> texts;
  texts.reserve(strings.size());
  for (const std::string& s : strings) texts.push_back(s.c_str());
  const hsize_t dims[1] = {strings.size()};
  Id space(H5Screate_simple(1, dims, nullptr), H5Sclose);
  if (!space.valid()) fail(in_file(path_, "make the dataspace of", dataset_path));
  Id type = utf8_string_type();
  write_dataset(file_, path_, dataset_path, type, type, space, texts.data());
}

void H5Output::write_text(const std::string& dataset_path, const std::string& text) {
  require_writable("write dataset", dataset_path);
  ErrorPrintingOff quiet;
  const char* chars = text.c_str();
  Id space(H5Screate(H5S_SCALAR), H5Sclose);
  if (!space.valid()) fail(in_file(path_, "make the dataspace of", dataset_path));
  Id type = utf8_string_type();
  write_dataset(file_, path_, dataset_path, type, type, space, &chars);
}

void H5Output::flush() {
  require_open("flush", "/");
  if (mode_ == H5Mode::read) return;
  ErrorPrintingOff quiet;
  if (H5Fflush(file_, H5F_SCOPE_GLOBAL) < 0) fail(in_file(path_, "flush", "/"));
}

bool H5Output::exists(const std::string& object_path) const {
  ErrorPrintingOff quiet;
  return object_exists(file_, object_path);
}

std::vector<double> H5Output::read_doubles(const std::string& dataset_path, size_t* rows, size_t* cols) const {
  require_open("read doubles from", dataset_path);
  ErrorPrintingOff quiet;
  return read_numbers<double>(file_, path_, dataset_path, "doubles", {H5T_FLOAT, H5T_INTEGER}, H5T_NATIVE_DOUBLE,
                              rows, cols);
}

std::vector<long> H5Output::read_longs(const std::string& dataset_path, size_t* rows, size_t* cols) const {
  require_open("read integers from", dataset_path);
  ErrorPrintingOff quiet;
  return read_numbers<long>(file_, path_, dataset_path, "integers", {H5T_INTEGER}, H5T_NATIVE_LONG, rows, cols);
}

std::vector<std::string> H5Output::read_strings(const std::string& dataset_path) const {
  require_open("read strings from", dataset_path);
  ErrorPrintingOff quiet;
  int rank = 0;
  return read_dataset_strings(file_, in_file(path_, "read strings from", dataset_path), dataset_path, &rank);
}

std::string H5Output::read_text(const std::string& dataset_path) const {
  const std::string message = in_file(path_, "read text from", dataset_path);
  require_open("read text from", dataset_path);
  ErrorPrintingOff quiet;
  int rank = 0;
  std::vector<std::string> values = read_dataset_strings(file_, message, dataset_path, &rank);
  if (rank != 0 || values.size() != 1) refuse(message, "it is a list of strings, not a single text");
  return std::move(values.front());
}

double H5Output::attribute_double(const std::string& object_path, const std::string& name) const {
  require_open("read", object_path + " attribute " + name);
  ErrorPrintingOff quiet;
  return read_number_attribute<double>(file_, path_, object_path, name, "a double", {H5T_FLOAT, H5T_INTEGER},
                                       H5T_NATIVE_DOUBLE);
}

long H5Output::attribute_long(const std::string& object_path, const std::string& name) const {
  require_open("read", object_path + " attribute " + name);
  ErrorPrintingOff quiet;
  return read_number_attribute<long>(file_, path_, object_path, name, "an integer", {H5T_INTEGER}, H5T_NATIVE_LONG);
}

std::string H5Output::attribute_string(const std::string& object_path, const std::string& name) const {
  const std::string message = in_file(path_, "read a string from", object_path + " attribute " + name);
  require_open("read", object_path + " attribute " + name);
  ErrorPrintingOff quiet;
  Id type(-1, H5Tclose);
  Id attribute = open_single_attribute(file_, message, object_path, name, {H5T_STRING}, &type);
  const hid_t id = attribute;
  return read_string_values(type, 1, message, [id](hid_t memory, void* buffer) {
           return H5Aread(id, memory, buffer);
         }).front();
}

bool H5Output::has_attribute(const std::string& object_path, const std::string& name) const {
  ErrorPrintingOff quiet;
  if (name.empty() || !object_exists(file_, object_path)) return false;
  return H5Aexists_by_name(file_, object_path.c_str(), name.c_str(), H5P_DEFAULT) > 0;
}

std::vector<std::string> H5Output::children(const std::string& group_path) const {
  const std::string message = in_file(path_, "list the children of", group_path);
  require_open("list the children of", group_path);
  ErrorPrintingOff quiet;
  Id group = open_existing(file_, message, group_path, H5I_GROUP);
  std::vector<std::string> names;
  // Name order within HDF5 is its own; sorting here makes the order independent of how it indexes.
  if (H5Literate(group, H5_INDEX_NAME, H5_ITER_NATIVE, nullptr, collect_name, &names) < 0) fail(message);
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace kdem
