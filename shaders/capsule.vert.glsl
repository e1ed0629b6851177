// capsule.vert.glsl: instanced capsules between two joints (a joint sphere
// is a capsule whose ends coincide). The mesh is a unit sphere split at its
// equator: vertices of the lower half (a_end = 0) sit at the start joint and
// those of the upper half (a_end = 1) at the end joint, so the radius stays
// round whatever the bone's length.
layout(location = 0) in vec3 a_dir;          // unit direction in capsule space, +Y along the bone
layout(location = 1) in float a_end;         // 0: start hemisphere, 1: end hemisphere
layout(location = 2) in vec3 i_start;
layout(location = 3) in vec3 i_end;
layout(location = 4) in vec4 i_color_radius;  // linear rgb, radius

uniform mat4 u_view_proj;

out vec3 v_world;
out vec3 v_normal;
out vec3 v_color;

void main() {
  vec3 axis = i_end - i_start;
  float len = length(axis);
  vec3 y = len > 1e-12 ? axis / len : vec3(0.0, 1.0, 0.0);
  vec3 helper = abs(y.y) < 0.99 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
  vec3 x = normalize(cross(helper, y));
  vec3 z = cross(y, x);
  vec3 n = x * a_dir.x + y * a_dir.y + z * a_dir.z;
  v_world = mix(i_start, i_end, a_end) + n * i_color_radius.w;
  v_normal = n;
  v_color = i_color_radius.rgb;
  gl_Position = u_view_proj * vec4(v_world, 1.0);
}
