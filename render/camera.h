// render/camera.h: an orbit camera as a plain struct and free functions.
//
// The camera looks at `target` from `distance` away, at `yaw` degrees about
// the up axis (Y) and `pitch` degrees above the horizon. Every length is in
// the clip's own units, so framing from the clip's bounds makes centimetre,
// metre and inch skeletons look the same; near and far planes follow the
// distance for the same reason.
#pragma once

#include <glm/glm.hpp>

namespace saae {

struct Camera {
  glm::vec3 target{0.0f};
  float yaw_deg = 30.0f;    // 0 looks along -Z (from +Z towards the origin)
  float pitch_deg = 12.0f;  // positive looks down on the scene
  float distance = 5.0f;
  float fov_y_deg = 35.0f;
};

// Rotates about the target (degrees); pitch stays within (-89, 89).
void orbit(Camera& cam, float dyaw_deg, float dpitch_deg);
// Moves the target in the view plane by fractions of the visible height
// (dx = 1 moves it one screen height to the right).
void pan(Camera& cam, float dx, float dy);
// Multiplies the distance by `factor` (< 1 zooms in).
void zoom(Camera& cam, float factor);
// Chooses target and distance so the box [lo, hi] fills the view at this
// yaw and pitch, with `margin` (fraction of the view) left free at the edges.
void frame_bounds(Camera& cam, const glm::vec3& lo, const glm::vec3& hi, float aspect,
                  float margin = 0.08f);
// Follows a moving root: the target takes the root's horizontal position and
// keeps its height, so the ground grid shows the travel.
void follow(Camera& cam, const glm::vec3& root);

glm::vec3 eye_position(const Camera& cam);
glm::mat4 view_matrix(const Camera& cam);
glm::mat4 projection_matrix(const Camera& cam, float aspect);

}  // namespace saae
