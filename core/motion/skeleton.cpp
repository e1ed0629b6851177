#include "core/motion/skeleton.h"

namespace saae {

const char* channel_name(Channel c) {
  switch (c) {
    case Channel::Xposition: return "Xposition";
    case Channel::Yposition: return "Yposition";
    case Channel::Zposition: return "Zposition";
    case Channel::Xrotation: return "Xrotation";
    case Channel::Yrotation: return "Yrotation";
    case Channel::Zrotation: return "Zrotation";
  }
  return "?";
}

int Skeleton::channel_count() const {
  int n = 0;
  for (const Joint& j : joints) n += static_cast<int>(j.channels.size());
  return n;
}

int Skeleton::find(const std::string& name) const {
  for (int i = 0; i < joint_count(); ++i)
    if (joints[i].name == name) return i;
  return -1;
}

std::array<int, 3> Skeleton::rotation_order(int joint) const {
  std::array<int, 3> order{};
  int n = 0;
  for (Channel c : joints[joint].channels)
    if (is_rotation(c) && n < 3) order[n++] = channel_axis(c);
  if (n == 3) return order;
  return {2, 0, 1};
}

std::string Skeleton::rotation_order_name(int joint) const {
  std::string s;
  for (int a : rotation_order(joint)) s += static_cast<char>('X' + a);
  return s;
}

bool Skeleton::has_position_channels(int joint) const {
  for (Channel c : joints[joint].channels)
    if (is_position(c)) return true;
  return false;
}

}  // namespace saae
