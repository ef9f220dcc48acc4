#include "garment_prediction/core/util/h5_io.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include <H5Cpp.h>

#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/file_limits.h"

namespace gp {

namespace {
std::string dimsString(const std::vector<size_t>& dims) {
  std::ostringstream s;
  s << "(";
  for (size_t i = 0; i < dims.size(); ++i) s << (i ? ", " : "") << (dims[i] == 0 ? std::string("*") : std::to_string(dims[i]));
  s << ")";
  return s.str();
}
}  // namespace

struct H5Reader::Impl {
  H5::H5File file;
};

H5Reader::H5Reader(const std::string& path) : path_(path) {
  H5::Exception::dontPrint();
  checkedFileSize(path, std::numeric_limits<size_t>::max(), "HDF5 file");
  // Superblock version 2 or 3 (HDF5 1.8 format or later): checksummed metadata, so a corrupted file is refused by
  // the library's checks instead of being parsed (version 0 and 1 metadata crashed the library under fuzzing).
  {
    std::ifstream in(path, std::ios::binary);
    char head[9] = {};
    in.read(head, sizeof head);
    if (in && std::string(head, 8) == "\x89HDF\r\n\x1a\n" && static_cast<unsigned char>(head[8]) < 2) {
      throw FileError(path + ": HDF5 file in the pre-1.8 format (superblock version " +
                      std::to_string(static_cast<unsigned char>(head[8])) + ", no metadata checksums); rewrite it with "
                      "'h5repack -L " + path + " NEW' (package hdf5-tools)");
    }
  }
  try {
    if (!H5::H5File::isHdf5(path)) throw FileError(path + ": not an HDF5 file");
    impl_ = std::make_unique<Impl>();
    impl_->file.openFile(path, H5F_ACC_RDONLY);
  } catch (const H5::Exception&) {
    throw FileError(path + ": cannot open as HDF5 (missing or unreadable)");
  }
}

H5Reader::~H5Reader() = default;

bool H5Reader::has(const std::string& name) const {
  try {
    return impl_->file.nameExists(name);
  } catch (const H5::Exception&) {
    return false;
  }
}

H5Array H5Reader::read(const std::string& name, const std::vector<size_t>& expected_dims) const {
  if (!has(name)) throw FileError(path_ + ": dataset '" + name + "' is missing");
  try {
    H5::DataSet ds = impl_->file.openDataSet(name);
    const H5T_class_t cls = ds.getTypeClass();
    if (cls != H5T_FLOAT && cls != H5T_INTEGER) throw FileError(path_ + ": dataset '" + name + "' is not numeric");
    H5::DataSpace space = ds.getSpace();
    const int rank = space.getSimpleExtentNdims();
    std::vector<hsize_t> hd(rank);
    space.getSimpleExtentDims(hd.data());
    H5Array out;
    out.dims.assign(hd.begin(), hd.end());
    bool ok = expected_dims.empty() || expected_dims.size() == out.dims.size();
    for (size_t i = 0; ok && i < expected_dims.size(); ++i) ok = expected_dims[i] == 0 || expected_dims[i] == out.dims[i];
    if (!ok) {
      throw FileError(path_ + ": dataset '" + name + "' has shape " + dimsString(out.dims) + ", expected " +
                      dimsString(expected_dims));
    }
    // A few bytes of header can claim any shape (unwritten chunks read as zeros): the elements must fit the stated
    // bound and the bytes stored for them, allowing compression up to deflate's own limit.
    size_t n = 1;
    bool overflow = false;
    for (size_t d : out.dims) {
      overflow = overflow || (d != 0 && n > kMaxDatasetElements / d);
      n *= d;
    }
    if (overflow || n > kMaxDatasetElements) {
      throw FileError(path_ + ": dataset '" + name + "' claims shape " + dimsString(out.dims) + ", more than the " +
                      std::to_string(kMaxDatasetElements) + " elements a dataset may have");
    }
    const size_t stored = ds.getStorageSize();
    const H5::DSetCreatPropList props = ds.getCreatePlist();
    const bool compressed = props.getLayout() == H5D_CHUNKED && props.getNfilters() > 0;
    const size_t element = ds.getDataType().getSize();
    const bool fits = compressed ? n <= std::max<size_t>(stored, 1) * kMaxElementsPerCompressedByte
                                 : n * element <= stored || props.getLayout() == H5D_COMPACT;
    if (n > 0 && !fits) {
      throw FileError(path_ + ": dataset '" + name + "' claims shape " + dimsString(out.dims) + " but the file stores " +
                      std::to_string(stored) + " bytes for it");
    }
    out.values.resize(n);
    if (n > 0) ds.read(out.values.data(), H5::PredType::NATIVE_DOUBLE);
    return out;
  } catch (const H5::Exception& e) {
    throw FileError(path_ + ": cannot read dataset '" + name + "': " + e.getDetailMsg());
  }
}

std::string H5Reader::attribute(const std::string& name) const {
  try {
    H5::Group root = impl_->file.openGroup("/");
    if (!root.attrExists(name)) return {};
    H5::Attribute attr = root.openAttribute(name);
    if (attr.getStorageSize() > kMiB) throw FileError(path_ + ": attribute '" + name + "' is larger than 1 MiB");
    std::string value;
    attr.read(attr.getStrType(), value);
    return value;
  } catch (const H5::Exception& e) {
    throw FileError(path_ + ": cannot read attribute '" + name + "': " + e.getDetailMsg());
  }
}

struct H5Writer::Impl {
  H5::H5File file;
};

H5Writer::H5Writer(const std::string& path)
    : path_(path), tmp_path_(path + ".tmp-" + std::to_string(::getpid())) {
  H5::Exception::dontPrint();
  try {
    impl_ = std::make_unique<Impl>();
    // The 1.8 file format and later checksum the superblock and every object header: readers refuse the older
    // formats (see H5Reader), because the library parses unchecked metadata unsafely (use-after-free found by
    // scripts/fuzz in H5Aexists on a corrupted v1 object header).
    H5::FileAccPropList access;
    access.setLibverBounds(H5F_LIBVER_V18, H5F_LIBVER_LATEST);
    impl_->file = H5::H5File(tmp_path_, H5F_ACC_TRUNC, H5::FileCreatPropList::DEFAULT, access);
  } catch (const H5::Exception& e) {
    throw FileError(path + ": cannot create (" + e.getDetailMsg() + ")");
  }
}

H5Writer::~H5Writer() {
  if (committed_) return;
  try {
    impl_->file.close();
  } catch (const H5::Exception&) {
  }
  std::remove(tmp_path_.c_str());
}

namespace {
template <typename T>
void writeDataset(H5::H5File& file, const std::string& path, const std::string& name, const T* data,
                  const std::vector<size_t>& dims, const H5::PredType& mem, const H5::PredType& disk) {
  try {
    std::vector<hsize_t> hd(dims.begin(), dims.end());
    H5::DataSpace space(static_cast<int>(hd.size()), hd.data());
    H5::DSetCreatPropList props;
    size_t n = 1;
    for (size_t d : dims) n *= d;
    if (n >= 4096 && !dims.empty() && dims[0] > 0) {
      std::vector<hsize_t> chunk = hd;
      chunk[0] = std::max<hsize_t>(1, std::min<hsize_t>(hd[0], 4096 * hd[0] / n));
      props.setChunk(static_cast<int>(chunk.size()), chunk.data());
      props.setDeflate(4);
    }
    H5::DataSet ds = file.createDataSet(name, disk, space, props);
    if (n > 0) ds.write(data, mem);
  } catch (const H5::Exception& e) {
    throw FileError(path + ": cannot write dataset '" + name + "': " + e.getDetailMsg());
  }
}
}  // namespace

void H5Writer::writeDoubles(const std::string& name, const double* data, const std::vector<size_t>& dims) {
  writeDataset(impl_->file, path_, name, data, dims, H5::PredType::NATIVE_DOUBLE, H5::PredType::IEEE_F64LE);
}

void H5Writer::writeFloats(const std::string& name, const float* data, const std::vector<size_t>& dims) {
  writeDataset(impl_->file, path_, name, data, dims, H5::PredType::NATIVE_FLOAT, H5::PredType::IEEE_F32LE);
}

void H5Writer::writeInts(const std::string& name, const int* data, const std::vector<size_t>& dims) {
  writeDataset(impl_->file, path_, name, data, dims, H5::PredType::NATIVE_INT, H5::PredType::STD_I32LE);
}

void H5Writer::setAttribute(const std::string& name, double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  setAttribute(name, std::string(text));
}

void H5Writer::setAttribute(const std::string& name, const std::string& value) {
  try {
    H5::Group root = impl_->file.openGroup("/");
    H5::StrType type(H5::PredType::C_S1, value.size() + 1);
    H5::Attribute attr = root.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
    attr.write(type, value);
  } catch (const H5::Exception& e) {
    throw FileError(path_ + ": cannot write attribute '" + name + "': " + e.getDetailMsg());
  }
}

void H5Writer::commit() {
  try {
    impl_->file.close();
  } catch (const H5::Exception& e) {
    throw FileError(path_ + ": cannot close (" + e.getDetailMsg() + ")");
  }
  if (std::rename(tmp_path_.c_str(), path_.c_str()) != 0) {
    std::remove(tmp_path_.c_str());
    throw FileError(path_ + ": cannot rename the temporary file into place");
  }
  committed_ = true;
}

}  // namespace gp
