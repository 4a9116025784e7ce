#include "io/xdmf.hpp"

#include <filesystem>
#include <sstream>

#include "io/durable_file.hpp"

namespace fs = std::filesystem;

namespace sinter {

void write_snapshot_xdmf(const std::string& h5_path, std::size_t n, double time) {
  const std::string base = fs::path(h5_path).filename().string();
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    << "  <Grid Name=\"particles\" GridType=\"Uniform\">\n   <Time Value=\"" << time << "\"/>\n"
    << "   <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\"/>\n"
    << "   <Geometry GeometryType=\"XYZ\">\n    <DataItem Dimensions=\"" << n
    << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << base << ":/particles/position</DataItem>\n"
    << "   </Geometry>\n";
  auto attr = [&](const char* name, const char* ds, const char* type, int prec) {
    x << "   <Attribute Name=\"" << name << "\" AttributeType=\"Scalar\" Center=\"Node\">\n    <DataItem Dimensions=\""
      << n << "\" NumberType=\"" << type << "\" Precision=\"" << prec << "\" Format=\"HDF\">" << base << ":" << ds
      << "</DataItem>\n   </Attribute>\n";
  };
  attr("radius", "/particles/radius", "Float", 8);
  attr("material", "/particles/material", "Int", 4);
  attr("id", "/particles/id", "Int", 8);
  attr("layer", "/particles/layer", "Int", 4);
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  fs::path xp(h5_path);
  xp.replace_extension(".xdmf");
  write_text_atomic(xp.string(), x.str());
}

void write_collection_xdmf(const std::string& path, const std::vector<std::string>& names,
                           const std::vector<std::size_t>& n, const std::vector<double>& times) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n <Domain>\n"
    << "  <Grid Name=\"snapshots\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < names.size(); ++k) {
    std::string b = names[k];
    x << "   <Grid Name=\"" << b << "\" GridType=\"Uniform\">\n    <Time Value=\"" << times[k] << "\"/>\n"
      << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n[k] << "\"/>\n"
      << "    <Geometry GeometryType=\"XYZ\"><DataItem Dimensions=\"" << n[k]
      << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << b << ":/particles/position</DataItem></Geometry>\n"
      << "    <Attribute Name=\"radius\" Center=\"Node\"><DataItem Dimensions=\"" << n[k]
      << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << b << ":/particles/radius</DataItem></Attribute>\n"
      << "    <Attribute Name=\"material\" Center=\"Node\"><DataItem Dimensions=\"" << n[k]
      << "\" NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">" << b << ":/particles/material</DataItem></Attribute>\n"
      << "   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  write_text_atomic(path, x.str());
}

}  // namespace sinter
