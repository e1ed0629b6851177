#include "render/camera.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

namespace saae {

namespace {

// Unit vector from the target towards the eye.
glm::vec3 back_direction(const Camera& cam) {
  const float yaw = glm::radians(cam.yaw_deg), pitch = glm::radians(cam.pitch_deg);
  return {std::cos(pitch) * std::sin(yaw), std::sin(pitch), std::cos(pitch) * std::cos(yaw)};
}

}  // namespace

void orbit(Camera& cam, float dyaw_deg, float dpitch_deg) {
  cam.yaw_deg = std::fmod(cam.yaw_deg + dyaw_deg, 360.0f);
  cam.pitch_deg = std::clamp(cam.pitch_deg + dpitch_deg, -89.0f, 89.0f);
}

void pan(Camera& cam, float dx, float dy) {
  const glm::vec3 back = back_direction(cam);
  const glm::vec3 right = glm::normalize(glm::cross(glm::vec3(0, 1, 0), back));
  const glm::vec3 up = glm::cross(back, right);
  const float height = 2.0f * cam.distance * std::tan(glm::radians(cam.fov_y_deg) * 0.5f);
  cam.target += (right * dx + up * dy) * height;
}

void zoom(Camera& cam, float factor) {
  if (factor > 0) cam.distance = std::max(cam.distance * factor, 1e-6f);
}

void frame_bounds(Camera& cam, const glm::vec3& lo, const glm::vec3& hi, float aspect,
                  float margin) {
  cam.target = 0.5f * (lo + hi);
  const glm::vec3 back = back_direction(cam);
  const glm::vec3 right = glm::normalize(glm::cross(glm::vec3(0, 1, 0), back));
  const glm::vec3 up = glm::cross(back, right);
  const float tan_v = std::tan(glm::radians(cam.fov_y_deg) * 0.5f) * (1.0f - 2.0f * margin);
  const float tan_h = tan_v * aspect;
  // A corner at (x, y) in the view plane and z towards the eye projects
  // inside the view when |x| <= tan_h (d - z) and |y| <= tan_v (d - z).
  float d = 0.0f;
  for (int i = 0; i < 8; ++i) {
    const glm::vec3 c((i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z);
    const glm::vec3 r = c - cam.target;
    const float x = glm::dot(r, right), y = glm::dot(r, up), z = glm::dot(r, back);
    d = std::max(d, z + std::max(std::abs(x) / tan_h, std::abs(y) / tan_v));
  }
  const float size = glm::length(hi - lo);
  cam.distance = std::max(d, std::max(size, 1e-6f) * 0.5f);
}

void follow(Camera& cam, const glm::vec3& root) {
  cam.target.x = root.x;
  cam.target.z = root.z;
}

glm::vec3 eye_position(const Camera& cam) { return cam.target + back_direction(cam) * cam.distance; }

glm::mat4 view_matrix(const Camera& cam) {
  return glm::lookAt(eye_position(cam), cam.target, glm::vec3(0, 1, 0));
}

glm::mat4 projection_matrix(const Camera& cam, float aspect) {
  // Near and far scale with the distance, keeping depth precision the same
  // for any skeleton size; the ground fades out well before `far`.
  return glm::perspective(glm::radians(cam.fov_y_deg), aspect, cam.distance * 0.02f,
                          cam.distance * 60.0f);
}

}  // namespace saae
