// blob.vert.glsl: the fast shadows, soft capsules lying on the ground. Each
// instance is a segment on the floor (a bone or joint projected along the
// key light, or a joint's contact spot below it) drawn as a quad just
// covering it (gl_VertexID 0..3, a triangle strip).
layout(location = 0) in vec4 i_segment;   // x0, z0, x1, z1 on the ground
layout(location = 1) in vec2 i_radius_strength;

uniform mat4 u_view_proj;
uniform float u_ground_y;  // already lifted above the floor

out vec2 v_xz;
flat out vec4 v_segment;
flat out vec2 v_radius_strength;

void main() {
  vec2 a = i_segment.xy, b = i_segment.zw;
  float r = i_radius_strength.x;
  vec2 d = b - a;
  float len = length(d);
  vec2 u = len > 1e-9 ? d / len : vec2(1.0, 0.0);
  vec2 n = vec2(-u.y, u.x);
  vec2 corner = vec2(float(gl_VertexID & 1), float((gl_VertexID >> 1) & 1));
  vec2 p = mix(a - u * r, b + u * r, corner.x) + n * r * (corner.y * 2.0 - 1.0);
  v_xz = p;
  v_segment = i_segment;
  v_radius_strength = i_radius_strength;
  gl_Position = u_view_proj * vec4(p.x, u_ground_y, p.y, 1.0);
}
