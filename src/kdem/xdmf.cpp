// write_xdmf: the XML text of a Temporal collection of Polyvertex grids over HDF5 datasets.
#include "kdem/xdmf.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace kdem {
namespace {

// Names and dataset paths come from callers and may hold any character; these five would break the XML.
std::string xml_escaped(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

// Full precision, so times that differ in the last digits stay distinct and increasing.
std::string exact(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

void data_item(std::ostream& out, const std::string& indent, const std::string& dimensions, bool integer,
               const std::string& h5_name, const std::string& dataset) {
  out << indent << "<DataItem Dimensions=\"" << dimensions << "\" NumberType=\"" << (integer ? "Int" : "Float")
      << "\" Precision=\"8\" Format=\"HDF\">" << xml_escaped(h5_name + ":" + dataset) << "</DataItem>\n";
}

void grid(std::ostream& out, const std::string& h5_name, const XdmfSnapshot& s) {
  const std::string n = std::to_string(s.count);
  out << "      <Grid Name=\"" << xml_escaped(s.name) << "\" GridType=\"Uniform\">\n";
  out << "        <Time Value=\"" << exact(s.time) << "\"/>\n";
  out << "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\" NodesPerElement=\"1\"";
  if (s.connectivity.empty()) {
    out << "/>\n";
  } else {
    out << ">\n";
    data_item(out, "          ", n, true, h5_name, s.connectivity);
    out << "        </Topology>\n";
  }
  out << "        <Geometry GeometryType=\"XYZ\">\n";
  data_item(out, "          ", n + " 3", false, h5_name, s.position);
  out << "        </Geometry>\n";
  const struct {
    const std::vector<XdmfField>& fields;
    const char* type;
    std::string dimensions;
  } kinds[] = {{s.scalars, "Scalar", n}, {s.vectors, "Vector", n + " 3"}};
  for (const auto& kind : kinds)
    for (const XdmfField& f : kind.fields) {
      out << "        <Attribute Name=\"" << xml_escaped(f.name) << "\" AttributeType=\"" << kind.type
          << "\" Center=\"Node\">\n";
      data_item(out, "          ", kind.dimensions, f.integer, h5_name, f.dataset);
      out << "        </Attribute>\n";
    }
  out << "      </Grid>\n";
}

}  // namespace

void write_xdmf(const std::string& xmf_path, const std::string& h5_name, const std::vector<XdmfSnapshot>& snapshots) {
  std::ostringstream xml;
  xml << "<?xml version=\"1.0\" ?>\n";
  xml << "<Xdmf Version=\"3.0\">\n";
  xml << "  <Domain>\n";
  xml << "    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const XdmfSnapshot& s : snapshots) grid(xml, h5_name, s);
  xml << "    </Grid>\n";
  xml << "  </Domain>\n";
  xml << "</Xdmf>\n";

  const std::string partial = xmf_path + ".partial";
  {
    std::ofstream file(partial, std::ios::binary | std::ios::trunc);
    if (!file) throw std::runtime_error("cannot write XDMF file " + xmf_path + ": " + std::strerror(errno));
    file << xml.str();
    file.close();
    if (!file) throw std::runtime_error("cannot write XDMF file " + xmf_path + ": " + std::strerror(errno));
  }
  std::error_code error;
  std::filesystem::rename(partial, xmf_path, error);
  if (error) {
    std::error_code ignored;
    std::filesystem::remove(partial, ignored);
    throw std::runtime_error("cannot write XDMF file " + xmf_path + ": " + error.message());
  }
}

}  // namespace kdem
