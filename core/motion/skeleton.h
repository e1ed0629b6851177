// core/motion/skeleton.h: a joint tree with its offsets and BVH channel layout.
//
// Joints are stored in depth-first order as they appear in a BVH file, so a
// parent always comes before its children (parent index < own index) and
// forward kinematics is one pass. The channel layout is kept because BVH
// export writes rotations back in each joint's own Euler order.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace saae {

enum class Channel : std::uint8_t { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

inline bool is_position(Channel c) { return c <= Channel::Zposition; }
inline bool is_rotation(Channel c) { return c >= Channel::Xrotation; }
// Axis index 0, 1, 2 for X, Y, Z of either kind.
inline int channel_axis(Channel c) { return static_cast<int>(c) % 3; }
const char* channel_name(Channel c);

struct Joint {
  std::string name;
  int parent = -1;                         // index into Skeleton::joints, -1 for the root
  Eigen::Vector3f offset = Eigen::Vector3f::Zero();  // rest translation from the parent
  std::vector<Channel> channels;           // in file order
  bool has_end_site = false;
  Eigen::Vector3f end_site = Eigen::Vector3f::Zero();  // End Site offset, when present
};

struct Skeleton {
  std::vector<Joint> joints;

  int joint_count() const { return static_cast<int>(joints.size()); }
  int channel_count() const;
  // Index of the joint with this name, or -1.
  int find(const std::string& name) const;
  // Rotation order of a joint as three axis indices in the order the
  // channels list them (e.g. "ZXY" -> {2, 0, 1}); joints without rotation
  // channels report ZXY, the most common BVH order.
  std::array<int, 3> rotation_order(int joint) const;
  std::string rotation_order_name(int joint) const;  // e.g. "ZXY"
  bool has_position_channels(int joint) const;
};

}  // namespace saae
