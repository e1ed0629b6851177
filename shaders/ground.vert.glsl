// ground.vert.glsl: a square on the ground plane around `u_center`, made
// from gl_VertexID (drawn as a 4-vertex triangle strip, no vertex buffer).
uniform mat4 u_view_proj;
uniform vec3 u_center;   // y is the ground height
uniform float u_extent;  // half the square's side

out vec3 v_world;

void main() {
  vec2 corner = vec2(float(gl_VertexID & 1), float((gl_VertexID >> 1) & 1)) * 2.0 - 1.0;
  v_world = vec3(u_center.x + corner.x * u_extent, u_center.y, u_center.z + corner.y * u_extent);
  gl_Position = u_view_proj * vec4(v_world, 1.0);
}
