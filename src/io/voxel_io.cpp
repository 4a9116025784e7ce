#include "io/voxel_io.hpp"

#include <filesystem>
#include <sstream>

#include "core/error.hpp"
#include "io/h5.hpp"
#include "io/snapshot.hpp"

namespace fs = std::filesystem;

namespace sinter {

struct VoxelImageWriter::H5State {
  hid_t file = -1, labels = -1, phi = -1;
  ~H5State() {
    if (phi >= 0) H5Dclose(phi);
    if (labels >= 0) H5Dclose(labels);
    if (file >= 0) H5Fclose(file);
  }
};

namespace {

std::string tmp_of(const std::string& p) { return p + ".tmp"; }

void write_layer(hid_t ds, hid_t type, int iz, int ny, int nx, const void* data, const std::string& path) {
  H5Id fspace(H5Dget_space(ds), H5Sclose);
  hsize_t start[3] = {hsize_t(iz), 0, 0}, count[3] = {1, hsize_t(ny), hsize_t(nx)};
  H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, nullptr, count, nullptr);
  H5Id mspace(H5Screate_simple(3, count, nullptr), H5Sclose);
  SINTER_VERIFY(H5Dwrite(ds, type, mspace, fspace, H5P_DEFAULT, data) >= 0, IoError,
                "cannot write voxel layer " << iz << " to " << path << " (disk full?)");
}

}  // namespace

VoxelImageWriter::VoxelImageWriter(const std::string& stem, const VoxelGrid& g, const MaterialTable& mats,
                                   VoxelFormats formats, bool level_set)
    : stem_(stem), g_(g), mats_(mats), formats_(formats), level_set_(level_set) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  // HDF5 1.10.8 that runs out of disk during a write keeps a half-closed file and crashes at exit;
  // an image too large for the disk is refused before it starts (its size is known).
  const double voxels = double(g.nx) * double(g.ny) * double(g.nz);
  const double bytes = (formats_.hdf5 ? voxels * (1.0 + (level_set_ ? 4.0 : 0.0)) : 0.0) +
                       (formats_.raw ? voxels : 0.0) + 1e6;
  require_free_space(fs::path(stem_).parent_path().string(), bytes, "the voxel image " + stem_);
  if (formats_.hdf5) {
    const std::string path = tmp_of(stem_ + ".h5");
    h5_ = std::make_unique<H5State>();
    h5_->file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    SINTER_VERIFY(h5_->file >= 0, IoError, "cannot create " << path);
    hsize_t dims[3] = {hsize_t(g.nz), hsize_t(g.ny), hsize_t(g.nx)};
    H5Id space(H5Screate_simple(3, dims, nullptr), H5Sclose);
    h5_->labels = H5Dcreate2(h5_->file, "labels", H5T_NATIVE_UINT8, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    SINTER_VERIFY(h5_->labels >= 0, IoError, "cannot create dataset labels in " << path);
    if (level_set_) {
      h5_->phi = H5Dcreate2(h5_->file, "phi", H5T_NATIVE_FLOAT, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      SINTER_VERIFY(h5_->phi >= 0, IoError, "cannot create dataset phi in " << path);
    }
  }
  if (formats_.raw) {
    const std::string path = tmp_of(stem_ + ".raw");
    raw_ = std::fopen(path.c_str(), "wb");
    SINTER_VERIFY(raw_, IoError, "cannot create " << path);
  }
}

VoxelImageWriter::~VoxelImageWriter() {
  if (raw_) std::fclose(raw_);
  h5_.reset();
  if (!finished_) {  // an interrupted export leaves no partial files behind
    std::error_code ec;
    fs::remove(tmp_of(stem_ + ".h5"), ec);
    fs::remove(tmp_of(stem_ + ".raw"), ec);
  }
}

void VoxelImageWriter::layer(int iz, const std::uint8_t* labels, const float* phi) {
  if (h5_) {
    write_layer(h5_->labels, H5T_NATIVE_UINT8, iz, g_.ny, g_.nx, labels, stem_ + ".h5");
    if (level_set_ && phi) write_layer(h5_->phi, H5T_NATIVE_FLOAT, iz, g_.ny, g_.nx, phi, stem_ + ".h5");
  }
  if (raw_) {
    const std::size_t n = std::size_t(g_.nx) * g_.ny;
    SINTER_VERIFY(std::fwrite(labels, 1, n, raw_) == n, IoError, "cannot write " << stem_ << ".raw (disk full?)");
  }
}

void VoxelImageWriter::finish(const VoxelImageSummary& sum) {
  std::ostringstream names;
  names << "0=pore";
  for (std::size_t m = 0; m < mats_.size(); ++m) names << ";" << m + 1 << "=" << mats_.items[m].name;
  if (h5_) {
    attr_string(h5_->file, "format", "sinter-voxel-image");
    attr_long(h5_->file, "version", 1);
    attr_string(h5_->file, "labels_meaning", names.str());
    attr_string(h5_->file, "axes", "labels[z][y][x], x fastest; voxel (iz, iy, ix) centred at origin + (i + 0.5) voxel");
    attr_double(h5_->file, "voxel_size_m", g_.voxel);
    attr_double(h5_->file, "origin_x_m", g_.origin.x());
    attr_double(h5_->file, "origin_y_m", g_.origin.y());
    attr_double(h5_->file, "origin_z_m", g_.origin.z());
    attr_double(h5_->file, "porosity", sum.porosity);
    attr_double(h5_->file, "surface_faces_per_m", sum.surface_faces);
    if (level_set_) attr_double(h5_->file, "surface_levelset_per_m", sum.surface_levelset);
    h5_.reset();
    const std::string h5 = stem_ + ".h5";
    std::error_code ec;
    fs::rename(tmp_of(h5), h5, ec);
    SINTER_VERIFY(!ec, IoError, "cannot rename " << tmp_of(h5) << ": " << ec.message());
    // XDMF: a uniform grid of cells (the voxels), in micrometres so ParaView's rulers read µm.
    std::ostringstream x;
    const double um = 1e6;
    x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n  <Grid Name=\"voxels\" GridType=\"Uniform\">\n"
      << "   <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"" << g_.nz + 1 << " " << g_.ny + 1 << " " << g_.nx + 1
      << "\"/>\n   <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n    <DataItem Dimensions=\"3\" Format=\"XML\">"
      << g_.origin.z() * um << " " << g_.origin.y() * um << " " << g_.origin.x() * um
      << "</DataItem>\n    <DataItem Dimensions=\"3\" Format=\"XML\">" << g_.voxel * um << " " << g_.voxel * um << " "
      << g_.voxel * um << "</DataItem>\n   </Geometry>\n"
      << "   <Attribute Name=\"labels\" Center=\"Cell\">\n    <DataItem Dimensions=\"" << g_.nz << " " << g_.ny << " "
      << g_.nx << "\" NumberType=\"UChar\" Precision=\"1\" Format=\"HDF\">" << fs::path(h5).filename().string()
      << ":/labels</DataItem>\n   </Attribute>\n";
    if (level_set_)
      x << "   <Attribute Name=\"phi\" Center=\"Cell\">\n    <DataItem Dimensions=\"" << g_.nz << " " << g_.ny << " "
        << g_.nx << "\" NumberType=\"Float\" Precision=\"4\" Format=\"HDF\">" << fs::path(h5).filename().string()
        << ":/phi</DataItem>\n   </Attribute>\n";
    x << "  </Grid>\n </Domain>\n</Xdmf>\n";
    write_text_atomic(stem_ + ".xdmf", x.str());
  }
  if (raw_) {
    SINTER_VERIFY(std::fclose(raw_) == 0, IoError, "cannot close " << stem_ << ".raw (disk full?)");
    raw_ = nullptr;
    const std::string raw = stem_ + ".raw";
    std::error_code ec;
    fs::rename(tmp_of(raw), raw, ec);
    SINTER_VERIFY(!ec, IoError, "cannot rename " << tmp_of(raw) << ": " << ec.message());
    std::ostringstream m;
    m << "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
      << "DimSize = " << g_.nx << " " << g_.ny << " " << g_.nz << "\n"
      << "ElementSpacing = " << g_.voxel * 1e6 << " " << g_.voxel * 1e6 << " " << g_.voxel * 1e6 << "\n"
      // MetaImage offsets locate the centre of the first voxel.
      << "Offset = " << (g_.origin.x() + 0.5 * g_.voxel) * 1e6 << " " << (g_.origin.y() + 0.5 * g_.voxel) * 1e6 << " "
      << (g_.origin.z() + 0.5 * g_.voxel) * 1e6 << "\n"
      << "ElementType = MET_UCHAR\n"
      << "ElementDataFile = " << fs::path(raw).filename().string() << "\n";
    write_text_atomic(stem_ + ".mhd", m.str());
  }
  finished_ = true;
}

std::vector<std::string> VoxelImageWriter::files() const {
  std::vector<std::string> v;
  if (formats_.hdf5) {
    v.push_back(stem_ + ".h5");
    v.push_back(stem_ + ".xdmf");
  }
  if (formats_.raw) {
    v.push_back(stem_ + ".raw");
    v.push_back(stem_ + ".mhd");
  }
  return v;
}

}  // namespace sinter
