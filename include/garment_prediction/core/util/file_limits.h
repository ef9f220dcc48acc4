#pragma once
// What every reader checks before it allocates: the file exists, is not empty and not larger than a stated bound,
// and, for text formats, is text. Counts a header claims are checked against the file's size by each reader.

#include <cstddef>
#include <string>

namespace gp {

constexpr size_t kMiB = size_t(1) << 20;
constexpr size_t kMaxYamlBytes = 1 * kMiB;     ///< configuration, joint maps, scenes, plans
constexpr size_t kMaxMeshBytes = 512 * kMiB;   ///< OBJ / PLY / OFF
constexpr size_t kMaxBvhBytes = 512 * kMiB;    ///< ~2 hours of 120 Hz capture of a 30-joint skeleton
constexpr size_t kMaxMeshElements = 20000000;  ///< vertices or faces of one mesh
/// Elements of one HDF5 dataset (2 GiB as doubles); and at most this many elements per stored byte for compressed
/// datasets (deflate's own limit is about 1032).
constexpr size_t kMaxDatasetElements = size_t(1) << 28;
constexpr size_t kMaxElementsPerCompressedByte = 1100;

/// The file's size [bytes]. Throws FileError "<path>: ..." if it is missing, not a regular file, empty, or larger
/// than `max_bytes` (`what` names the kind of file in the message).
size_t checkedFileSize(const std::string& path, size_t max_bytes, const std::string& what);

/// The whole file as text after checkedFileSize; throws FileError if it holds a NUL byte or is not UTF-8.
std::string readTextFile(const std::string& path, size_t max_bytes, const std::string& what);

}  // namespace gp
