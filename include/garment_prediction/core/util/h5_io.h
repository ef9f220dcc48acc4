#pragma once
// Small HDF5 reader and atomic writer for the package's files (body models, sequences, datasets).
// HDF5's own headers stay in the source; errors become FileError naming the file and the dataset.

#include <memory>
#include <string>
#include <vector>

namespace gp {

/// A dense n-d array read from a file: row-major values and their dimensions.
struct H5Array {
  std::vector<double> values;
  std::vector<size_t> dims;
  size_t size() const { return values.size(); }
};

class H5Reader {
 public:
  /// Opens read-only; throws FileError if the file is missing or not HDF5.
  explicit H5Reader(const std::string& path);
  ~H5Reader();
  H5Reader(const H5Reader&) = delete;
  H5Reader& operator=(const H5Reader&) = delete;

  bool has(const std::string& name) const;
  /// Reads a numeric dataset as doubles. Throws FileError if it is absent, not numeric, or its rank or any
  /// fixed dimension differs from `expected_dims` (0 = any size; empty = any shape).
  H5Array read(const std::string& name, const std::vector<size_t>& expected_dims = {}) const;
  /// String attribute of the root group; empty if absent.
  std::string attribute(const std::string& name) const;
  const std::string& path() const { return path_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
};

class H5Writer {
 public:
  /// Creates `path` + ".tmp-<pid>"; nothing appears at `path` until commit().
  explicit H5Writer(const std::string& path);
  /// Without commit() the temporary file is removed.
  ~H5Writer();
  H5Writer(const H5Writer&) = delete;
  H5Writer& operator=(const H5Writer&) = delete;

  void writeDoubles(const std::string& name, const double* data, const std::vector<size_t>& dims);
  void writeFloats(const std::string& name, const float* data, const std::vector<size_t>& dims);
  void writeInts(const std::string& name, const int* data, const std::vector<size_t>& dims);
  void setAttribute(const std::string& name, const std::string& value);
  /// A number as text with 17 significant digits: std::stod gives back the same double.
  void setAttribute(const std::string& name, double value);
  /// Flushes, closes and renames onto the final path; throws FileError.
  void commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  std::string tmp_path_;
  bool committed_ = false;
};

}  // namespace gp
