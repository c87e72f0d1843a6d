// H5Output on the HDF5 C API. Every HDF5 call is checked; a failure becomes std::runtime_error with
// the file, the object path and the innermost message of HDF5's error stack (HDF5's own printing of
// that stack to stderr is switched off while H5Output is inside the library).
#include "kdem/h5_output.hpp"

#include <hdf5.h>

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
  Id& operator=(Id&&) = delete;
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

}  // namespace

H5Output::H5Output(const std::string& path) : path_(path) {
  ErrorPrintingOff quiet;
  Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  if (!fapl.valid()) fail("cannot create HDF5 file " + path);
#if H5_VERSION_GE(1, 10, 7)
  // HDF5 1.10 holds an exclusive lock for as long as a writer has the file open, which would make
  // every mid-run reader fail with "unable to lock file"; the writer is the only one that writes.
  if (H5Pset_file_locking(fapl, false, true) < 0) fail("cannot create HDF5 file " + path);
#endif
  file_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  if (file_ < 0) fail("cannot create HDF5 file " + path);
}

H5Output::~H5Output() {
  if (file_ < 0) return;
  ErrorPrintingOff quiet;
  H5Fclose(file_);
}

void H5Output::set_attribute(const std::string& object_path, const std::string& name, const std::string& value) {
  ErrorPrintingOff quiet;
  const char* text = value.c_str();
  Id type = utf8_string_type();
  write_attribute(file_, path_, object_path, name, type, type, &text);
}

void H5Output::set_attribute(const std::string& object_path, const std::string& name, double value) {
  ErrorPrintingOff quiet;
  write_attribute(file_, path_, object_path, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
}

void H5Output::set_attribute(const std::string& object_path, const std::string& name, long value) {
  ErrorPrintingOff quiet;
  write_attribute(file_, path_, object_path, name, H5T_STD_I64LE, H5T_NATIVE_LONG, &value);
}

void H5Output::write(const std::string& dataset_path, const std::vector<double>& data, size_t rows, size_t cols) {
  ErrorPrintingOff quiet;
  write_table(file_, path_, dataset_path, data, rows, cols, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE);
}

void H5Output::write(const std::string& dataset_path, const std::vector<long>& data, size_t rows, size_t cols) {
  ErrorPrintingOff quiet;
  write_table(file_, path_, dataset_path, data, rows, cols, H5T_STD_I64LE, H5T_NATIVE_LONG);
}

void H5Output::write(const std::string& dataset_path, const std::vector<std::string>& strings) {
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
  ErrorPrintingOff quiet;
  const char* chars = text.c_str();
  Id space(H5Screate(H5S_SCALAR), H5Sclose);
  if (!space.valid()) fail(in_file(path_, "make the dataspace of", dataset_path));
  Id type = utf8_string_type();
  write_dataset(file_, path_, dataset_path, type, type, space, &chars);
}

void H5Output::flush() {
  ErrorPrintingOff quiet;
  if (H5Fflush(file_, H5F_SCOPE_GLOBAL) < 0) fail(in_file(path_, "flush", "/"));
}

}  // namespace kdem
