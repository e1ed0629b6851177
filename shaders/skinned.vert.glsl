// skinned.vert.glsl: a character's mesh, linear blend skinned. Each vertex
// goes to sum_k w_k * S(j_k) * position, S(j) being joint j's skinning
// matrix (its world transform times its inverse bind matrix), as glTF
// defines skinning. The matrices come from a texture, four RGBA32F texels
// (the columns) per joint, one row per joint, rather than from a uniform
// array: GL 3.3 promises only 1024 vertex uniform components, which a 64-joint
// array alone would use up, and a texture takes any rig.
layout(location = 0) in vec3 a_position;  // bind space
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec4 a_joints;  // joint indices (exact small integers)
layout(location = 4) in vec4 a_weights;
layout(location = 5) in vec4 a_color;  // COLOR_0 (linear), white where the mesh has none

uniform mat4 u_view_proj;
uniform sampler2D u_joint_matrices;  // 4 x joints, RGBA32F
uniform int u_joint_base;            // this figure's first row

out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
out vec3 v_color;

mat4 joint_matrix(float joint) {
  int row = u_joint_base + int(joint + 0.5);
  return mat4(texelFetch(u_joint_matrices, ivec2(0, row), 0), texelFetch(u_joint_matrices, ivec2(1, row), 0),
              texelFetch(u_joint_matrices, ivec2(2, row), 0), texelFetch(u_joint_matrices, ivec2(3, row), 0));
}

void main() {
  // Weights are read as they are; a vertex whose weights do not sum to one
  // (a broken file the loader let through) is renormalised rather than
  // shrunk towards the origin.
  float total = a_weights.x + a_weights.y + a_weights.z + a_weights.w;
  vec4 w = total > 1e-6 ? a_weights / total : vec4(1.0, 0.0, 0.0, 0.0);
  mat4 skin = w.x * joint_matrix(a_joints.x);
  if (w.y > 0.0) skin += w.y * joint_matrix(a_joints.y);
  if (w.z > 0.0) skin += w.z * joint_matrix(a_joints.z);
  if (w.w > 0.0) skin += w.w * joint_matrix(a_joints.w);
  vec4 world = skin * vec4(a_position, 1.0);
  v_world = world.xyz;
  // The skinning matrices are rigid (rotation and translation, perhaps a
  // uniform scale), so the normal goes through their upper 3x3 unchanged.
  v_normal = mat3(skin) * a_normal;
  v_uv = a_uv;
  v_color = a_color.rgb;
  gl_Position = u_view_proj * world;
}
