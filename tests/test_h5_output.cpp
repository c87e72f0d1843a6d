// H5Output and write_xdmf: what H5Output writes is read back with the HDF5 C API and compared
// exactly, replacing and error paths included; H5Output's own readers are checked on files it wrote
// (reopened for appending and read-only) and on files written through the C API the way other
// writers store things; the XDMF text is checked for its structure.
#include <catch2/catch.hpp>
#include <hdf5.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "kdem/h5_output.hpp"
#include "kdem/xdmf.hpp"

using namespace kdem;
namespace fs = std::filesystem;

namespace {

// A fresh folder per process (ctest may run the 1- and 2-thread registrations side by side),
// removed when the test program exits.
struct ScratchDir {
  fs::path path = fs::temp_directory_path() / ("kdem_test_h5_output_" + std::to_string(getpid()));
  ScratchDir() { fs::create_directories(path); }
  ~ScratchDir() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
};

fs::path scratch_dir() {
  static const ScratchDir dir;
  return dir.path;
}

// The reader side: a file opened read-only, with small typed getters that fail the test on any error.
class Reader {
 public:
  explicit Reader(const std::string& path) : file_(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT)) {
    REQUIRE(file_ >= 0);
  }
  ~Reader() { H5Fclose(file_); }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  bool exists(const std::string& path) const { return H5Lexists(file_, path.c_str(), H5P_DEFAULT) > 0; }

  std::vector<hsize_t> dims(const std::string& path) const {
    const hid_t d = H5Dopen2(file_, path.c_str(), H5P_DEFAULT);
    REQUIRE(d >= 0);
    const hid_t s = H5Dget_space(d);
    std::vector<hsize_t> out(H5Sget_simple_extent_ndims(s));
    H5Sget_simple_extent_dims(s, out.data(), nullptr);
    H5Sclose(s);
    H5Dclose(d);
    return out;
  }

  // The stored type's class and size, to check that doubles and longs land as 64-bit types.
  std::pair<H5T_class_t, size_t> type_of(const std::string& path) const {
    const hid_t d = H5Dopen2(file_, path.c_str(), H5P_DEFAULT);
    REQUIRE(d >= 0);
    const hid_t t = H5Dget_type(d);
    const std::pair<H5T_class_t, size_t> out{H5Tget_class(t), H5Tget_size(t)};
    H5Tclose(t);
    H5Dclose(d);
    return out;
  }

  template <class T>
  std::vector<T> numbers(const std::string& path, hid_t memory_type) const {
    const hid_t d = H5Dopen2(file_, path.c_str(), H5P_DEFAULT);
    REQUIRE(d >= 0);
    const hid_t s = H5Dget_space(d);
    std::vector<T> out(H5Sget_simple_extent_npoints(s));
    H5Sclose(s);
    if (!out.empty()) REQUIRE(H5Dread(d, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) >= 0);
    H5Dclose(d);
    return out;
  }

  // Variable-length UTF-8 strings of a dataset (scalar or 1-D).
  std::vector<std::string> strings(const std::string& path) const {
    const hid_t d = H5Dopen2(file_, path.c_str(), H5P_DEFAULT);
    REQUIRE(d >= 0);
    const hid_t stored = H5Dget_type(d);
    CHECK(H5Tget_class(stored) == H5T_STRING);
    CHECK(H5Tis_variable_str(stored) > 0);
    CHECK(H5Tget_cset(stored) == H5T_CSET_UTF8);
    H5Tclose(stored);
    const hid_t s = H5Dget_space(d);
    std::vector<char*> raw(H5Sget_simple_extent_npoints(s), nullptr);
    H5Sclose(s);
    const hid_t t = string_type();
    if (!raw.empty()) REQUIRE(H5Dread(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()) >= 0);
    std::vector<std::string> out;
    for (char* r : raw) {
      out.emplace_back(r);
      H5free_memory(r);
    }
    H5Tclose(t);
    H5Dclose(d);
    return out;
  }

  double double_attribute(const std::string& object, const std::string& name) const {
    double value = 0;
    read_attribute(object, name, H5T_NATIVE_DOUBLE, H5T_FLOAT, &value);
    return value;
  }
  long long_attribute(const std::string& object, const std::string& name) const {
    long value = 0;
    read_attribute(object, name, H5T_NATIVE_LONG, H5T_INTEGER, &value);
    return value;
  }
  std::string string_attribute(const std::string& object, const std::string& name) const {
    char* raw = nullptr;
    const hid_t t = string_type();
    read_attribute(object, name, t, H5T_STRING, &raw);
    H5Tclose(t);
    std::string value = raw ? raw : "";
    H5free_memory(raw);
    return value;
  }
  int attribute_count(const std::string& object) const {
    H5O_info_t info;
    REQUIRE(H5Oget_info_by_name(file_, object.c_str(), &info, H5P_DEFAULT) >= 0);
    return static_cast<int>(info.num_attrs);
  }

 private:
  static hid_t string_type() {
    const hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, H5T_VARIABLE);
    H5Tset_cset(t, H5T_CSET_UTF8);
    return t;
  }
  void read_attribute(const std::string& object, const std::string& name, hid_t memory_type,
                      H5T_class_t stored_class, void* value) const {
    const hid_t a = H5Aopen_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(a >= 0);
    const hid_t stored = H5Aget_type(a);
    CHECK(H5Tget_class(stored) == stored_class);
    if (stored_class != H5T_STRING) CHECK(H5Tget_size(stored) == 8);
    H5Tclose(stored);
    REQUIRE(H5Aread(a, memory_type, value) >= 0);
    H5Aclose(a);
  }
  hid_t file_;
};

std::string read_text_file(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int occurrences(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

// Enough of XML to catch a broken writer: every element is closed, in order, and there is one root.
bool tags_balanced(const std::string& xml) {
  std::vector<std::string> open;
  int roots = 0;
  for (size_t at = xml.find('<'); at != std::string::npos; at = xml.find('<', at + 1)) {
    const size_t end = xml.find('>', at);
    if (end == std::string::npos) return false;
    const std::string tag = xml.substr(at + 1, end - at - 1);
    if (tag.empty()) return false;
    if (tag[0] == '?') continue;  // <?xml ... ?>
    if (tag[0] == '/') {
      if (open.empty() || open.back() != tag.substr(1)) return false;
      open.pop_back();
      continue;
    }
    if (open.empty()) ++roots;
    const std::string name = tag.substr(0, tag.find_first_of(" \t\n/"));
    if (tag.back() != '/') open.push_back(name);
  }
  return open.empty() && roots == 1;
}

}  // namespace

TEST_CASE("H5Output writes every kind of dataset and attribute, read back exactly", "[h5]") {
  const fs::path path = scratch_dir() / "kinds.h5";
  const std::vector<double> xyz = {0.1, -2.5e-300, 3.0, 1.0 / 3.0, 7e300, -0.0};  // 2 x 3
  const std::vector<double> radius = {0.25, 0.125, 1e-17};
  const std::vector<long> ids = {0, -1, 9007199254740993L, -9223372036854775807L - 1};  // beyond double precision
  const std::vector<long> pairs = {1, 2, 3, 4, 5, 6};                                  // 3 x 2
  const std::vector<std::string> names = {"plain", "", "ünïcødé", "with \"quotes\" and\nnewline"};
  const std::string config = "[scene]\ncount = 120\nname = \"héllo\"\n";
  {
    H5Output out(path.string());
    CHECK(out.path() == path.string());
    out.write("/snapshots/0/position", xyz, 2, 3);
    out.write("/snapshots/0/radius", radius, 3);
    out.write("/snapshots/0/id", ids, 4);
    out.write("/snapshots/0/pairs", pairs, 3, 2);
    out.write("/snapshots/0/none", std::vector<double>{}, 0, 3);
    out.write("/snapshots/0/no_ids", std::vector<long>{}, 0);
    out.write("/names", names);
    out.write("/no_names", std::vector<std::string>{});
    out.write_text("/config", config);
    out.set_attribute("/", "kdem_version", std::string("0.1.0 ü"));
    out.set_attribute("/", "dt", 1e-6 / 3.0);
    out.set_attribute("/", "steps", 12345678901L);
    out.set_attribute("/snapshots/0/radius", "unit", "cm");
    out.set_attribute("/snapshots/0", "count", 3);  // int literal: stored as a 64-bit integer
  }
  Reader in(path.string());
  CHECK(in.dims("/snapshots/0/position") == std::vector<hsize_t>{2, 3});
  CHECK(in.numbers<double>("/snapshots/0/position", H5T_NATIVE_DOUBLE) == xyz);
  CHECK(in.type_of("/snapshots/0/position") == std::make_pair(H5T_FLOAT, size_t{8}));
  CHECK(in.dims("/snapshots/0/radius") == std::vector<hsize_t>{3});
  CHECK(in.numbers<double>("/snapshots/0/radius", H5T_NATIVE_DOUBLE) == radius);
  CHECK(in.dims("/snapshots/0/id") == std::vector<hsize_t>{4});
  CHECK(in.numbers<long>("/snapshots/0/id", H5T_NATIVE_LONG) == ids);
  CHECK(in.type_of("/snapshots/0/id") == std::make_pair(H5T_INTEGER, size_t{8}));
  CHECK(in.dims("/snapshots/0/pairs") == std::vector<hsize_t>{3, 2});
  CHECK(in.numbers<long>("/snapshots/0/pairs", H5T_NATIVE_LONG) == pairs);
  CHECK(in.dims("/snapshots/0/none") == std::vector<hsize_t>{0, 3});
  CHECK(in.dims("/snapshots/0/no_ids") == std::vector<hsize_t>{0});
  CHECK(in.numbers<long>("/snapshots/0/no_ids", H5T_NATIVE_LONG).empty());
  CHECK(in.dims("/names") == std::vector<hsize_t>{4});
  CHECK(in.strings("/names") == names);
  CHECK(in.strings("/no_names").empty());
  CHECK(in.dims("/config").empty());  // scalar
  CHECK(in.strings("/config") == std::vector<std::string>{config});
  CHECK(in.string_attribute("/", "kdem_version") == "0.1.0 ü");
  CHECK(in.double_attribute("/", "dt") == 1e-6 / 3.0);
  CHECK(in.long_attribute("/", "steps") == 12345678901L);
  CHECK(in.string_attribute("/snapshots/0/radius", "unit") == "cm");
  CHECK(in.long_attribute("/snapshots/0", "count") == 3);
}

TEST_CASE("H5Output replaces attributes and datasets written again and creates missing groups", "[h5]") {
  const fs::path path = scratch_dir() / "replace.h5";
  {
    H5Output out(path.string());
    out.set_attribute("/", "complete", 0L);
    out.set_attribute("/", "complete", 1L);
    out.set_attribute("/run", "status", std::string("running"));
    out.set_attribute("/run", "status", std::string("done"));
    out.set_attribute("/run", "status", 2.5);  // a new type replaces the old one too
    out.write("/a/b/c/values", std::vector<double>{1, 2, 3, 4}, 4);
    out.write("/a/b/c/values", std::vector<double>{5, 6}, 1, 2);
    out.write("/a/b/c/values", std::vector<long>{7, 8, 9}, 3);
    out.write_text("/text", "first");
    out.write_text("/text", "second");
    out.set_attribute("/deep/er/group", "made", 1L);  // attributes create their groups too
  }
  Reader in(path.string());
  CHECK(in.long_attribute("/", "complete") == 1);
  CHECK(in.attribute_count("/") == 1);
  CHECK(in.double_attribute("/run", "status") == 2.5);
  CHECK(in.attribute_count("/run") == 1);
  CHECK(in.exists("/a"));
  CHECK(in.exists("/a/b/c"));
  CHECK(in.dims("/a/b/c/values") == std::vector<hsize_t>{3});
  CHECK(in.numbers<long>("/a/b/c/values", H5T_NATIVE_LONG) == std::vector<long>{7, 8, 9});
  CHECK(in.strings("/text") == std::vector<std::string>{"second"});
  CHECK(in.long_attribute("/deep/er/group", "made") == 1);
}

TEST_CASE("H5Output rejects sizes that do not match the shape", "[h5]") {
  H5Output out((scratch_dir() / "sizes.h5").string());
  CHECK_THROWS_AS(out.write("/x", std::vector<double>{1, 2, 3}, 2, 2), std::invalid_argument);
  CHECK_THROWS_AS(out.write("/x", std::vector<double>{1, 2}, 3), std::invalid_argument);
  CHECK_THROWS_AS(out.write("/x", std::vector<long>{1, 2, 3, 4, 5}, 2, 3), std::invalid_argument);
  CHECK_THROWS_AS(out.write("/x", std::vector<long>{}, 0, 0), std::invalid_argument);
  CHECK_THROWS_WITH(out.write("/snap/radius", std::vector<double>{1}, 2), Catch::Contains("/snap/radius"));
}

TEST_CASE("H5Output failures throw runtime_error naming the path", "[h5]") {
  const std::string missing_dir = (scratch_dir() / "no_such_dir" / "out.h5").string();
  CHECK_THROWS_AS(H5Output(missing_dir), std::runtime_error);
  CHECK_THROWS_WITH(H5Output(missing_dir), Catch::Contains(missing_dir) && Catch::Contains("No such file"));

  H5Output out((scratch_dir() / "errors.h5").string());
  out.write("/data", std::vector<double>{1}, 1);
  // A dataset cannot hold children: both fail inside HDF5 and name the object.
  CHECK_THROWS_WITH(out.write("/data/child", std::vector<double>{1}, 1), Catch::Contains("/data/child"));
  CHECK_THROWS_WITH(out.set_attribute("/data/child", "x", 1L), Catch::Contains("/data/child"));
  // The file stays usable after a failure.
  out.write("/after", std::vector<double>{2}, 1);
  out.flush();
}

TEST_CASE("H5Output leaves a readable file on disk after flush while still open", "[h5]") {
  const fs::path path = scratch_dir() / "flushed.h5";
  const fs::path copy = scratch_dir() / "flushed_copy.h5";
  H5Output out(path.string());
  out.set_attribute("/", "complete", 0L);
  out.write("/snapshots/0/radius", std::vector<double>{0.5, 0.25}, 2);
  out.flush();
  // A copy of the bytes on disk stands for a run that stopped here.
  fs::copy_file(path, copy, fs::copy_options::overwrite_existing);
  Reader in(copy.string());
  CHECK(in.long_attribute("/", "complete") == 0);
  CHECK(in.numbers<double>("/snapshots/0/radius", H5T_NATIVE_DOUBLE) == std::vector<double>{0.5, 0.25});
}

TEST_CASE("write_xdmf describes each snapshot as a Polyvertex grid over the HDF5 datasets", "[h5]") {
  const fs::path xmf = scratch_dir() / "run.xmf";
  std::vector<XdmfSnapshot> snapshots(3);
  for (int i = 0; i < 3; ++i) {
    XdmfSnapshot& s = snapshots[i];
    const std::string base = "/snapshots/replica_0/0" + std::to_string(i);
    s.name = "replica_0/0" + std::to_string(i) + (i == 2 ? "_a&b" : "");
    s.time = i;
    s.count = 10 + i;
    s.position = base + "/position";
    s.scalars = {{"radius", base + "/radius"}, {"id", base + "/id", true}};
    s.vectors = {{"velocity", base + "/velocity"}};
    if (i == 1) s.connectivity = base + "/vertex";
  }
  write_xdmf(xmf.string(), "run.h5", snapshots);
  write_xdmf(xmf.string(), "run.h5", snapshots);  // rewriting replaces the file
  const std::string text = read_text_file(xmf);
  CHECK(tags_balanced(text));
  CHECK_FALSE(fs::exists(xmf.string() + ".partial"));
  CHECK(occurrences(text, "<Xdmf Version=\"3.0\"") == 1);
  CHECK(occurrences(text, "CollectionType=\"Temporal\"") == 1);
  CHECK(occurrences(text, "GridType=\"Uniform\"") == 3);
  CHECK(occurrences(text, "TopologyType=\"Polyvertex\"") == 3);
  CHECK(occurrences(text, "<Time Value=\"2\"/>") == 1);
  CHECK(text.find("NumberOfElements=\"11\"") != std::string::npos);
  CHECK(text.find("Name=\"replica_0/02_a&amp;b\"") != std::string::npos);
  CHECK(text.find("<DataItem Dimensions=\"10 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">"
                  "run.h5:/snapshots/replica_0/00/position</DataItem>") != std::string::npos);
  CHECK(text.find("<DataItem Dimensions=\"12\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">"
                  "run.h5:/snapshots/replica_0/02/id</DataItem>") != std::string::npos);
  CHECK(text.find("<DataItem Dimensions=\"11\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">"
                  "run.h5:/snapshots/replica_0/01/vertex</DataItem>") != std::string::npos);
  CHECK(occurrences(text, "AttributeType=\"Scalar\" Center=\"Node\"") == 6);
  CHECK(occurrences(text, "AttributeType=\"Vector\" Center=\"Node\"") == 3);

  write_xdmf(xmf.string(), "run.h5", {});
  CHECK(tags_balanced(read_text_file(xmf)));

  const std::string unwritable = (scratch_dir() / "no_such_dir" / "run.xmf").string();
  CHECK_THROWS_AS(write_xdmf(unwritable, "run.h5", snapshots), std::runtime_error);
  CHECK_THROWS_WITH(write_xdmf(unwritable, "run.h5", snapshots), Catch::Contains(unwritable));
}

// ---- reopening and reading ----

namespace {

// The writer used by the reading tests: every kind H5Output writes, at known paths.
struct RunFile {
  std::vector<double> xyz = {0.1, -2.5e-300, 3.0, 1.0 / 3.0, 7e300, -0.0};  // 2 x 3
  std::vector<double> radius = {0.25, 0.125, 1e-17};
  std::vector<long> ids = {0, -1, 9007199254740993L, -9223372036854775807L - 1};  // beyond double precision
  std::vector<long> pairs = {1, 2, 3, 4, 5, -6};                                   // 3 x 2
  std::vector<std::string> names = {"plain", "", "ünïcødé", "with \"quotes\" and\nnewline"};
  std::string config = "[scene]\ncount = 120\nname = \"héllo\"\n";

  void write(const std::string& path) const {
    H5Output out(path);
    out.write("/snapshots/0/position", xyz, 2, 3);
    out.write("/snapshots/0/radius", radius, 3);
    out.write("/snapshots/0/id", ids, 4);
    out.write("/snapshots/0/pairs", pairs, 3, 2);
    out.write("/snapshots/0/none", std::vector<double>{}, 0, 3);
    out.write("/snapshots/0/no_ids", std::vector<long>{}, 0);
    out.write("/names", names);
    out.write("/no_names", std::vector<std::string>{});
    out.write_text("/config", config);
    out.write_text("/empty_text", "");
    out.set_attribute("/", "kdem_version", std::string("0.1.0 ü"));
    out.set_attribute("/", "dt", 1e-6 / 3.0);
    out.set_attribute("/", "steps", 12345678901L);
    out.set_attribute("/", "complete", 0);
    out.set_attribute("/snapshots/0/radius", "unit", "cm");
    out.set_attribute("/snapshots/0", "count", 3);
    out.set_attribute("/empty_group", "made", 1);
  }

  // Everything write() put there, read back exactly through H5Output's readers.
  void check(const H5Output& in) const {
    size_t rows = 99, cols = 99;
    CHECK(in.read_doubles("/snapshots/0/position", &rows, &cols) == xyz);
    CHECK((rows == 2 && cols == 3));
    CHECK(in.read_doubles("/snapshots/0/radius", &rows, &cols) == radius);
    CHECK((rows == 3 && cols == 1));
    CHECK(in.read_doubles("/snapshots/0/radius") == radius);  // shape outputs are optional
    CHECK(in.read_longs("/snapshots/0/id", &rows, &cols) == ids);
    CHECK((rows == 4 && cols == 1));
    CHECK(in.read_longs("/snapshots/0/pairs", &rows, &cols) == pairs);
    CHECK((rows == 3 && cols == 2));
    CHECK(in.read_doubles("/snapshots/0/pairs", &rows, nullptr) == std::vector<double>{1, 2, 3, 4, 5, -6});
    CHECK(rows == 3);
    CHECK(in.read_doubles("/snapshots/0/none", &rows, &cols).empty());
    CHECK((rows == 0 && cols == 3));
    CHECK(in.read_longs("/snapshots/0/no_ids", &rows, &cols).empty());
    CHECK((rows == 0 && cols == 1));
    CHECK(in.read_strings("/names") == names);
    CHECK(in.read_strings("/no_names").empty());
    CHECK(in.read_text("/config") == config);
    CHECK(in.read_text("/empty_text").empty());
    CHECK(in.read_strings("/config") == std::vector<std::string>{config});  // a scalar is a list of one
    CHECK(in.attribute_string("/", "kdem_version") == "0.1.0 ü");
    CHECK(in.attribute_double("/", "dt") == 1e-6 / 3.0);
    CHECK(in.attribute_long("/", "steps") == 12345678901L);
    CHECK(in.attribute_double("/", "steps") == 12345678901.0);  // integers convert
    CHECK(in.attribute_string("/snapshots/0/radius", "unit") == "cm");
    CHECK(in.attribute_long("/snapshots/0", "count") == 3);
    CHECK(in.has_attribute("/", "dt"));
    CHECK(in.has_attribute("/snapshots/0/radius", "unit"));
    CHECK_FALSE(in.has_attribute("/", "unit"));
    CHECK(in.children("/snapshots/0") ==
          std::vector<std::string>{"id", "no_ids", "none", "pairs", "position", "radius"});
    CHECK(in.children("/empty_group").empty());
  }
};

// A file of what other writers (h5py, numpy) store and H5Output does not: other integer and float
// sizes, fixed-length and ASCII strings, 1-element array attributes, a 3-D dataset, a soft link.
void write_foreign(const std::string& path) {
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  REQUIRE(file >= 0);
  auto dataset = [&](const char* name, hid_t file_type, hid_t memory_type, std::vector<hsize_t> dims,
                     const void* data) {
    const hid_t space = dims.empty() ? H5Screate(H5S_SCALAR) : H5Screate_simple(int(dims.size()), dims.data(), nullptr);
    const hid_t d = H5Dcreate2(file, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(d >= 0);
    REQUIRE(H5Dwrite(d, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0);
    H5Dclose(d);
    H5Sclose(space);
  };
  auto attribute = [&](const char* name, hid_t file_type, hid_t memory_type, std::vector<hsize_t> dims,
                       const void* data) {
    const hid_t space = dims.empty() ? H5Screate(H5S_SCALAR) : H5Screate_simple(int(dims.size()), dims.data(), nullptr);
    const hid_t a = H5Acreate2(file, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(a >= 0);
    REQUIRE(H5Awrite(a, memory_type, data) >= 0);
    H5Aclose(a);
    H5Sclose(space);
  };
  const int32_t i32[4] = {-7, 0, 2147483647, 5};
  dataset("/i32", H5T_STD_I32BE, H5T_NATIVE_INT32, {2, 2}, i32);
  const float f32[3] = {0.5f, -1.25f, 3.0f};
  dataset("/f32", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {3}, f32);
  const double scalar = 2.75;
  dataset("/scalar", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, &scalar);
  const double cube[8] = {};
  dataset("/cube", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {2, 2, 2}, cube);

  const hid_t fixed = H5Tcopy(H5T_C_S1);
  H5Tset_size(fixed, 6);
  H5Tset_strpad(fixed, H5T_STR_NULLPAD);
  dataset("/fixed", fixed, fixed, {3}, "ab\0\0\0\0abcdefxyz\0\0\0");
  const hid_t spaced = H5Tcopy(H5T_C_S1);
  H5Tset_size(spaced, 5);
  H5Tset_strpad(spaced, H5T_STR_SPACEPAD);
  dataset("/spaced", spaced, spaced, {2}, "hi   a b  ");
  attribute("fixed", fixed, fixed, {}, "label\0");
  const hid_t ascii = H5Tcopy(H5T_C_S1);
  H5Tset_size(ascii, H5T_VARIABLE);  // character set left ASCII
  const char* ascii_text = "ascii text";
  dataset("/ascii", ascii, ascii, {}, &ascii_text);
  attribute("ascii", ascii, ascii, {}, &ascii_text);
  const short count = -12;
  attribute("i16", H5T_STD_I16LE, H5T_NATIVE_SHORT, {}, &count);
  const double one[1] = {0.125};
  attribute("array_of_one", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {1}, one);
  const double two[2] = {1, 2};
  attribute("array_of_two", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {2}, two);
  H5Tclose(fixed);
  H5Tclose(spaced);
  H5Tclose(ascii);
  REQUIRE(H5Lcreate_soft("/nowhere", file, "/dangling", H5P_DEFAULT, H5P_DEFAULT) >= 0);
  REQUIRE(H5Lcreate_soft("/f32", file, "/alias", H5P_DEFAULT, H5P_DEFAULT) >= 0);
  H5Fclose(file);
}

}  // namespace

TEST_CASE("H5Output reopened for appending reads back every kind exactly and adds to the file", "[h5]") {
  const fs::path path = scratch_dir() / "reopen.h5";
  const RunFile run;
  run.write(path.string());
  {
    H5Output out(path.string(), H5Mode::append);
    CHECK(out.mode() == H5Mode::append);
    CHECK(out.path() == path.string());
    run.check(out);
    out.write("/analysis/mean", std::vector<double>{1.5, -2.5}, 1, 2);
    out.write("/analysis/labels", std::vector<std::string>{"mean x", "mean z"});
    out.set_attribute("/analysis", "from_step", 7);
    out.set_attribute("/", "complete", 1);  // replaced in place
    CHECK(out.children("/") ==
          std::vector<std::string>{"analysis", "config", "empty_group", "empty_text", "names", "no_names", "snapshots"});
    out.flush();
    // What was just written reads back before the file is closed.
    CHECK(out.read_doubles("/analysis/mean") == std::vector<double>{1.5, -2.5});
    CHECK(out.attribute_long("/", "complete") == 1);
  }
  {
    H5Output in(path.string(), H5Mode::read);
    CHECK(in.mode() == H5Mode::read);
    run.check(in);
    size_t rows = 0, cols = 0;
    CHECK(in.read_doubles("/analysis/mean", &rows, &cols) == std::vector<double>{1.5, -2.5});
    CHECK((rows == 1 && cols == 2));
    CHECK(in.read_strings("/analysis/labels") == std::vector<std::string>{"mean x", "mean z"});
    CHECK(in.attribute_long("/analysis", "from_step") == 7);
    CHECK(in.attribute_long("/", "complete") == 1);
    CHECK(in.children("/analysis") == std::vector<std::string>{"labels", "mean"});
  }
  // Closed first: HDF5 refuses to open a file twice in one process with different locking settings.
  // The C API sees the file as a plain HDF5 file with the run's and the analysis' datasets.
  Reader raw(path.string());
  CHECK(raw.numbers<double>("/snapshots/0/position", H5T_NATIVE_DOUBLE) == run.xyz);
  CHECK(raw.numbers<double>("/analysis/mean", H5T_NATIVE_DOUBLE) == std::vector<double>{1.5, -2.5});
  CHECK(raw.attribute_count("/") == 4);  // kdem_version, dt, steps, complete
}

TEST_CASE("H5Output read-only and append opens refuse what they cannot do, naming the path", "[h5]") {
  const std::string missing = (scratch_dir() / "no_such_run.h5").string();
  CHECK_THROWS_AS(H5Output(missing, H5Mode::append), std::runtime_error);
  CHECK_THROWS_WITH(H5Output(missing, H5Mode::append), Catch::Contains(missing) && Catch::Contains("No such file"));
  CHECK_THROWS_WITH(H5Output(missing, H5Mode::read), Catch::Contains(missing) && Catch::Contains("No such file"));
  CHECK_FALSE(fs::exists(missing));  // append does not create

  const fs::path text = scratch_dir() / "not_hdf5.h5";
  std::ofstream(text) << "just text, not HDF5\n";
  CHECK_THROWS_AS(H5Output(text.string(), H5Mode::append), std::runtime_error);
  CHECK_THROWS_WITH(H5Output(text.string(), H5Mode::append),
                    Catch::Contains(text.string()) && Catch::Contains("not an HDF5 file"));
  CHECK_THROWS_WITH(H5Output(text.string(), H5Mode::read),
                    Catch::Contains(text.string()) && Catch::Contains("not an HDF5 file"));
  CHECK(read_text_file(text) == "just text, not HDF5\n");  // left untouched

  const fs::path path = scratch_dir() / "read_only.h5";
  RunFile().write(path.string());
  H5Output in(path.string(), H5Mode::read);
  const std::string p = path.string();
  CHECK_THROWS_AS(in.write("/x", std::vector<double>{1}, 1), std::runtime_error);
  CHECK_THROWS_WITH(in.write("/x", std::vector<double>{1}, 1), Catch::Contains(p) && Catch::Contains("read-only"));
  CHECK_THROWS_WITH(in.write("/x", std::vector<long>{1}, 1), Catch::Contains(p) && Catch::Contains("/x"));
  CHECK_THROWS_WITH(in.write("/x", std::vector<std::string>{"a"}), Catch::Contains(p));
  CHECK_THROWS_WITH(in.write_text("/x", "a"), Catch::Contains(p));
  CHECK_THROWS_WITH(in.set_attribute("/", "a", 1), Catch::Contains(p) && Catch::Contains("read-only"));
  CHECK_THROWS_WITH(in.set_attribute("/", "a", 1.5), Catch::Contains(p));
  CHECK_THROWS_WITH(in.set_attribute("/new/group", "a", "s"), Catch::Contains(p));
  in.flush();  // nothing to push; not an error
  CHECK_FALSE(in.exists("/x"));
  CHECK_FALSE(in.exists("/new"));
  CHECK(in.attribute_long("/", "complete") == 0);
}

TEST_CASE("H5Output readers name the file and the object when it is missing or of the wrong kind", "[h5]") {
  const fs::path path = scratch_dir() / "read_errors.h5";
  RunFile().write(path.string());
  write_foreign((scratch_dir() / "foreign_errors.h5").string());
  const H5Output in(path.string(), H5Mode::read);
  const std::string p = path.string();

  // Missing objects, missing groups above them, and a dataset in the middle of the path.
  CHECK_THROWS_AS(in.read_doubles("/snapshots/9/radius"), std::runtime_error);
  CHECK_THROWS_WITH(in.read_doubles("/snapshots/9/radius"), Catch::Contains(p) && Catch::Contains("/snapshots/9/radius") && Catch::Contains("does not exist"));
  CHECK_THROWS_WITH(in.read_longs("/nope"), Catch::Contains(p) && Catch::Contains("/nope"));
  CHECK_THROWS_WITH(in.read_strings("/names/child"), Catch::Contains(p) && Catch::Contains("/names/child"));
  CHECK_THROWS_WITH(in.read_text("/no/config"), Catch::Contains(p) && Catch::Contains("/no/config"));
  CHECK_THROWS_WITH(in.children("/snapshots/1"), Catch::Contains(p) && Catch::Contains("/snapshots/1"));
  CHECK_THROWS_WITH(in.attribute_double("/nope", "dt"), Catch::Contains(p) && Catch::Contains("/nope") && Catch::Contains("dt"));
  CHECK_THROWS_WITH(in.attribute_double("/", "no_such"), Catch::Contains(p) && Catch::Contains("no_such"));
  CHECK_THROWS_WITH(in.attribute_long("/snapshots/0", "nope"), Catch::Contains(p) && Catch::Contains("/snapshots/0") && Catch::Contains("nope"));
  CHECK_THROWS_WITH(in.attribute_string("/snapshots/0/radius", "units"), Catch::Contains(p) && Catch::Contains("/snapshots/0/radius") && Catch::Contains("units"));
  CHECK_THROWS_WITH(in.read_doubles(""), Catch::Contains(p));

  // Groups where datasets are wanted and the reverse.
  CHECK_THROWS_WITH(in.read_doubles("/snapshots/0"), Catch::Contains(p) && Catch::Contains("/snapshots/0") && Catch::Contains("is a group"));
  CHECK_THROWS_WITH(in.read_strings("/snapshots"), Catch::Contains(p) && Catch::Contains("/snapshots"));
  CHECK_THROWS_WITH(in.children("/names"), Catch::Contains(p) && Catch::Contains("/names") && Catch::Contains("is a dataset"));

  // Wrong type classes: no silent truncation of floats to integers, no numbers from strings.
  CHECK_THROWS_AS(in.read_doubles("/names"), std::runtime_error);
  CHECK_THROWS_WITH(in.read_doubles("/names"), Catch::Contains(p) && Catch::Contains("/names") && Catch::Contains("strings"));
  CHECK_THROWS_WITH(in.read_longs("/snapshots/0/radius"), Catch::Contains(p) && Catch::Contains("/snapshots/0/radius") && Catch::Contains("floating-point"));
  CHECK_THROWS_WITH(in.read_strings("/snapshots/0/id"), Catch::Contains(p) && Catch::Contains("/snapshots/0/id") && Catch::Contains("integers"));
  CHECK_THROWS_WITH(in.read_text("/snapshots/0/id"), Catch::Contains(p) && Catch::Contains("/snapshots/0/id"));
  CHECK_THROWS_WITH(in.read_text("/names"), Catch::Contains(p) && Catch::Contains("/names"));  // a list, not one text
  CHECK_THROWS_WITH(in.attribute_long("/", "dt"), Catch::Contains(p) && Catch::Contains("dt") && Catch::Contains("floating-point"));
  CHECK_THROWS_WITH(in.attribute_double("/", "kdem_version"), Catch::Contains(p) && Catch::Contains("kdem_version") && Catch::Contains("strings"));
  CHECK_THROWS_WITH(in.attribute_string("/", "steps"), Catch::Contains(p) && Catch::Contains("steps") && Catch::Contains("integers"));

  // The file stays usable after every failure.
  CHECK(in.attribute_long("/", "steps") == 12345678901L);

  const std::string f = (scratch_dir() / "foreign_errors.h5").string();
  const H5Output foreign(f, H5Mode::read);
  CHECK_THROWS_WITH(foreign.read_doubles("/cube"), Catch::Contains(f) && Catch::Contains("/cube") && Catch::Contains("3 dimensions"));
  CHECK_THROWS_WITH(foreign.attribute_double("/", "array_of_two"), Catch::Contains(f) && Catch::Contains("array_of_two"));
  CHECK_THROWS_WITH(foreign.read_doubles("/dangling"), Catch::Contains(f) && Catch::Contains("/dangling"));
}

TEST_CASE("H5Output::exists and has_attribute answer false for anything missing and never throw", "[h5]") {
  const fs::path path = scratch_dir() / "exists.h5";
  RunFile().write(path.string());
  write_foreign((scratch_dir() / "foreign_exists.h5").string());
  const H5Output in(path.string(), H5Mode::read);
  CHECK(in.exists("/"));
  CHECK(in.exists("/snapshots"));
  CHECK(in.exists("/snapshots/0"));
  CHECK(in.exists("/snapshots/0/radius"));
  CHECK(in.exists("/snapshots/0/radius/"));  // a trailing slash names the same object
  CHECK(in.exists("/empty_group"));
  CHECK_FALSE(in.exists("/snapshots/1"));
  CHECK_FALSE(in.exists("/no/such/group/radius"));  // missing intermediate groups
  CHECK_FALSE(in.exists("/snapshots/9/radius"));
  CHECK_FALSE(in.exists("/names/child"));  // a dataset is not a group
  CHECK_FALSE(in.exists(""));
  CHECK_NOTHROW(in.exists("//\\..:*?"));

  CHECK(in.has_attribute("/", "steps"));
  CHECK(in.has_attribute("/snapshots/0", "count"));
  CHECK_FALSE(in.has_attribute("/snapshots/0", "steps"));
  CHECK_FALSE(in.has_attribute("/no/such/group", "steps"));
  CHECK_FALSE(in.has_attribute("/names/child", "steps"));
  CHECK_FALSE(in.has_attribute("/", ""));

  const H5Output foreign((scratch_dir() / "foreign_exists.h5").string(), H5Mode::read);
  CHECK_FALSE(foreign.exists("/dangling"));  // a soft link to nothing
  CHECK_FALSE(foreign.has_attribute("/dangling", "x"));
  CHECK(foreign.exists("/alias"));
  CHECK(foreign.children("/") ==
        std::vector<std::string>{"alias", "ascii", "cube", "dangling", "f32", "fixed", "i32", "scalar", "spaced"});
}

TEST_CASE("H5Output reads what other HDF5 writers store, converting within a type class", "[h5]") {
  const std::string path = (scratch_dir() / "foreign.h5").string();
  write_foreign(path);
  const H5Output in(path, H5Mode::read);
  size_t rows = 0, cols = 0;
  CHECK(in.read_longs("/i32", &rows, &cols) == std::vector<long>{-7, 0, 2147483647, 5});  // big-endian 32-bit
  CHECK((rows == 2 && cols == 2));
  CHECK(in.read_doubles("/i32") == std::vector<double>{-7, 0, 2147483647, 5});
  CHECK(in.read_doubles("/f32", &rows, &cols) == std::vector<double>{0.5, -1.25, 3.0});
  CHECK((rows == 3 && cols == 1));
  CHECK(in.read_doubles("/alias") == std::vector<double>{0.5, -1.25, 3.0});  // soft links are followed
  CHECK(in.read_doubles("/scalar", &rows, &cols) == std::vector<double>{2.75});
  CHECK((rows == 1 && cols == 1));
  CHECK(in.read_strings("/fixed") == std::vector<std::string>{"ab", "abcdef", "xyz"});
  CHECK(in.read_strings("/spaced") == std::vector<std::string>{"hi", "a b"});
  CHECK(in.read_text("/ascii") == "ascii text");
  CHECK(in.attribute_string("/", "fixed") == "label");
  CHECK(in.attribute_string("/", "ascii") == "ascii text");
  CHECK(in.attribute_long("/", "i16") == -12);
  CHECK(in.attribute_double("/", "i16") == -12.0);
  CHECK(in.attribute_double("/", "array_of_one") == 0.125);
}

TEST_CASE("H5Output moves: the new owner holds the file, the old one none", "[h5]") {
  const fs::path a = scratch_dir() / "move_a.h5";
  const fs::path b = scratch_dir() / "move_b.h5";
  const ssize_t open_before = H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_FILE);
  H5Output first(a.string());
  first.write("/x", std::vector<double>{1, 2}, 2);
  H5Output moved(std::move(first));
  CHECK(moved.path() == a.string());
  CHECK(moved.read_doubles("/x") == std::vector<double>{1, 2});
  moved.write("/y", std::vector<long>{3}, 1);
  CHECK_FALSE(first.exists("/x"));  // NOLINT(bugprone-use-after-move): what a moved-from one answers
  CHECK_FALSE(first.has_attribute("/", "x"));
  CHECK_THROWS_AS(first.read_doubles("/x"), std::runtime_error);
  CHECK_THROWS_AS(first.write("/z", std::vector<double>{1}, 1), std::runtime_error);
  CHECK_THROWS_AS(first.flush(), std::runtime_error);
  CHECK(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_FILE) == open_before + 1);

  H5Output other(b.string());
  other.write("/b", std::vector<double>{4}, 1);
  CHECK(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_FILE) == open_before + 2);
  other = std::move(moved);  // closes b
  CHECK(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_FILE) == open_before + 1);
  CHECK(other.path() == a.string());
  CHECK(other.read_longs("/y") == std::vector<long>{3});
  other = H5Output(b.string(), H5Mode::read);  // closes a; b was flushed when it closed
  CHECK(other.mode() == H5Mode::read);
  CHECK(other.read_doubles("/b") == std::vector<double>{4});
  CHECK(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_FILE) == open_before + 1);
}
