#include "garment_prediction/core/motion/bvh_clip.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>

#include <assimp/Importer.hpp>
#include <assimp/scene.h>

#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/file_limits.h"

namespace gp {

int BvhClip::jointIndex(const std::string& name) const {
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

namespace {

constexpr int kMaxBvhJoints = 1000;
constexpr int kMaxBvhDepth = 200;

/// What the hierarchy says of a joint's channels (assimp's animation channels do not say which the file had).
struct JointChannels {
  bool position = false, rotation = false;
};

/// assimp's BVH reader recurses once per nesting level and reserves every channel's values for the frame count the
/// header claims before reading them. The hierarchy is scanned here first: keywords, nesting depth and joint count
/// bounded, and the claimed frames x channels checked against the bytes left (each value takes at least "0 ").
/// Returns each ROOT's and JOINT's channels by name.
std::map<std::string, JointChannels> checkBvhHeader(const std::string& path, size_t file_bytes) {
  std::map<std::string, JointChannels> joint_channels;
  std::string joint;
  std::ifstream in(path, std::ios::binary);
  std::string tok;
  if (!(in >> tok) || tok != "HIERARCHY") throw FileError(path + ": not a BVH file (it must start with HIERARCHY)");
  long channels = 0;
  int depth = 0, joints = 0;
  while (in >> tok && tok != "MOTION") {
    if (tok == "{") {
      if (++depth > kMaxBvhDepth) throw FileError(path + ": the hierarchy nests deeper than " + std::to_string(kMaxBvhDepth));
    } else if (tok == "}") {
      if (--depth < 0) throw FileError(path + ": unbalanced '}' in the hierarchy");
    } else if (tok == "ROOT" || tok == "JOINT") {
      if (++joints > kMaxBvhJoints) throw FileError(path + ": more than " + std::to_string(kMaxBvhJoints) + " joints");
      if (!(in >> joint)) throw FileError(path + ": a " + tok + " without a name");
      joint_channels[joint];
    } else if (tok == "CHANNELS") {
      long n = -1;
      if (!(in >> n) || n < 0 || n > 6) throw FileError(path + ": a joint must have 0 to 6 CHANNELS");
      channels += n;
      for (long c = 0; c < n && in >> tok; ++c) {
        if (tok.size() == 9 && tok.compare(1, 8, "position") == 0) joint_channels[joint].position = true;
        if (tok.size() == 9 && tok.compare(1, 8, "rotation") == 0) joint_channels[joint].rotation = true;
      }
    }
  }
  if (tok != "MOTION") throw FileError(path + ": no MOTION section (truncated?)");
  if (depth != 0) throw FileError(path + ": the hierarchy's braces do not balance");
  std::string frames_key, count, time_key1, time_key2, time;
  in >> frames_key >> count >> time_key1 >> time_key2 >> time;
  char* end = nullptr;
  errno = 0;
  const long long frames = std::strtoll(count.c_str(), &end, 10);
  if (frames_key != "Frames:" || count.empty() || *end != '\0' || errno != 0 || frames <= 0) {
    throw FileError(path + ": 'Frames:' must be followed by a positive frame count, got '" + count + "'");
  }
  const double frame_time = std::strtod(time.c_str(), &end);
  if (time_key1 != "Frame" || time_key2 != "Time:" || *end != '\0' || !std::isfinite(frame_time) || !(frame_time > 0)) {
    throw FileError(path + ": 'Frame Time:' must be a positive number of seconds, got '" + time + "'");
  }
  const std::streamoff at = in.tellg();
  const size_t left = at < 0 ? 0 : file_bytes - static_cast<size_t>(at);
  if (channels == 0) throw FileError(path + ": the hierarchy has no channels");
  if (static_cast<unsigned long long>(frames) > left / (2 * static_cast<size_t>(channels))) {
    throw FileError(path + ": the header claims " + count + " frames of " + std::to_string(channels) +
                    " channels, more than the " + std::to_string(left) + " bytes after it can hold");
  }
  return joint_channels;
}

/// The position channels of joint j (channel ch) into the clip: the root's into root_positions, another joint's into
/// local_translations. assimp gives a joint without position channels one key, its offset.
void readPositions(const std::string& path, BvhClip& clip, size_t j, const aiNodeAnim* ch,
                   const std::map<std::string, JointChannels>& joint_channels) {
  const auto found = joint_channels.find(clip.names[j]);
  if (found == joint_channels.end() || !found->second.position) return;
  if (!found->second.rotation && j > 0) {
    throw FileError(path + ": joint '" + clip.names[j] + "' has position channels but no rotation channels, whose "
                    "positions assimp's BVH reader drops (give it rotation channels too)");
  }
  const int n_frames = clip.numFrames();
  if (static_cast<int>(ch->mNumPositionKeys) != n_frames) {
    throw FileError(path + ": joint '" + clip.names[j] + "' has " + std::to_string(ch->mNumPositionKeys) +
                    " position keys for " + std::to_string(n_frames) + " frames");
  }
  clip.translated[j] = true;
  if (j > 0 && clip.local_translations.empty()) {
    clip.local_translations.assign(n_frames, std::vector<Eigen::Vector3d>(clip.names.size(), Eigen::Vector3d::Zero()));
  }
  for (int f = 0; f < n_frames; ++f) {
    const aiVector3D& p = ch->mPositionKeys[f].mValue;
    const Eigen::Vector3d x(p.x, p.y, p.z);
    if (!x.allFinite()) {
      throw FileError(path + ": joint '" + clip.names[j] + "' has a position that is not finite at frame " +
                      std::to_string(f));
    }
    (j == 0 ? clip.root_positions[f] : clip.local_translations[f][j]) = x;
  }
}

}  // namespace

BvhClip loadBvh(const std::string& path) {
  const std::map<std::string, JointChannels> joint_channels =
      checkBvhHeader(path, checkedFileSize(path, kMaxBvhBytes, "BVH file"));
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, 0);
  if (!scene) throw FileError(path + ": cannot read BVH: " + importer.GetErrorString());
  if (!scene->mRootNode || scene->mNumAnimations == 0) throw FileError(path + ": no skeleton or no motion in the file");
  const aiAnimation* anim = scene->mAnimations[0];

  BvhClip clip;
  // Assimp's BVH importer puts the skeleton root directly under the scene root (or is the scene root).
  const aiNode* root = scene->mRootNode;
  std::map<std::string, const aiNodeAnim*> channels;
  for (unsigned c = 0; c < anim->mNumChannels; ++c) channels[anim->mChannels[c]->mNodeName.C_Str()] = anim->mChannels[c];
  std::function<void(const aiNode*, int)> visit = [&](const aiNode* node, int parent) {
    const int index = static_cast<int>(clip.names.size());
    clip.names.push_back(node->mName.C_Str());
    clip.parents.push_back(parent);
    const aiMatrix4x4& m = node->mTransformation;
    clip.offsets.emplace_back(m.a4, m.b4, m.c4);
    for (unsigned i = 0; i < node->mNumChildren; ++i) visit(node->mChildren[i], index);
  };
  visit(root, -1);

  const int n_frames = static_cast<int>(channels.count(clip.names[0]) ? channels[clip.names[0]]->mNumRotationKeys : 0);
  if (n_frames <= 0) throw FileError(path + ": the root joint '" + clip.names[0] + "' has no motion channels");
  if (!(anim->mTicksPerSecond > 0)) throw FileError(path + ": frame time is not positive");
  clip.fps = anim->mTicksPerSecond;

  clip.local_rotations.assign(n_frames, std::vector<Eigen::Quaterniond>(clip.names.size(), Eigen::Quaterniond::Identity()));
  clip.root_positions.assign(n_frames, clip.offsets[0]);
  clip.translated.assign(clip.names.size(), false);
  for (size_t j = 0; j < clip.names.size(); ++j) {
    const auto it = channels.find(clip.names[j]);
    if (it == channels.end()) continue;  // end sites carry no channels
    const aiNodeAnim* ch = it->second;
    if (static_cast<int>(ch->mNumRotationKeys) != n_frames) {
      throw FileError(path + ": joint '" + clip.names[j] + "' has " + std::to_string(ch->mNumRotationKeys) +
                      " frames, the root has " + std::to_string(n_frames));
    }
    for (int f = 0; f < n_frames; ++f) {
      const aiQuaternion& q = ch->mRotationKeys[f].mValue;
      Eigen::Quaterniond e(q.w, q.x, q.y, q.z);
      if (!e.coeffs().allFinite() || std::abs(e.norm() - 1.0) > 1e-3) {
        throw FileError(path + ": joint '" + clip.names[j] + "' has an invalid rotation at frame " + std::to_string(f));
      }
      clip.local_rotations[f][j] = e.normalized();
    }
    readPositions(path, clip, j, ch, joint_channels);
  }
  return clip;
}

std::vector<Eigen::Vector3d> bvhForwardKinematics(const BvhClip& clip, int frame,
                                                  std::vector<Eigen::Quaterniond>* global_rotations) {
  const int n = clip.numJoints();
  std::vector<Eigen::Vector3d> pos(n);
  std::vector<Eigen::Quaterniond> rot(n);
  for (int j = 0; j < n; ++j) {
    const Eigen::Quaterniond local = frame < 0 ? Eigen::Quaterniond::Identity() : clip.local_rotations[frame][j];
    const int p = clip.parents[j];
    if (p < 0) {
      pos[j] = frame < 0 ? Eigen::Vector3d::Zero() : clip.root_positions[frame];
      rot[j] = local;
    } else {
      const bool moved = frame >= 0 && !clip.local_translations.empty() && clip.translated[j];
      pos[j] = pos[p] + rot[p] * (moved ? clip.local_translations[frame][j] : clip.offsets[j]);
      rot[j] = rot[p] * local;
    }
  }
  if (global_rotations) *global_rotations = rot;
  return pos;
}

}  // namespace gp
