// skinned.frag.glsl: a character's mesh, shaded as the capsules are
// (lit_surface in common.glsl) with its material's base colour: the factor
// times the base colour texture (sampled from an sRGB texture, so linear
// here) and the vertex colour, times the figure's tint (white unless the
// view tells characters apart by colour).
in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
in vec3 v_color;

uniform vec3 u_eye;
uniform vec3 u_key_dir;  // towards the light
uniform mat4 u_light_view_proj;
uniform sampler2DShadow u_shadow_map;
uniform float u_shadow_bias;
uniform float u_normal_offset;
uniform float u_shadows;
uniform vec3 u_base_color;  // linear: the material's factor times the tint
uniform sampler2D u_base_texture;
uniform float u_has_texture;  // 1 when u_base_texture holds the material's texture

out vec4 frag_color;

void main() {
  vec3 n = normalize(v_normal);
  vec3 v = normalize(u_eye - v_world);
  // Seen from behind (a double-sided material, or a mesh that is not
  // closed), the surface is lit as its side that faces the eye.
  if (!gl_FrontFacing) n = -n;
  float ndl = max(dot(n, u_key_dir), 0.0);
  float vis = 1.0;
  if (u_shadows > 0.5 && ndl > 0.0)
    vis = key_visibility(u_shadow_map, u_light_view_proj, v_world + n * u_normal_offset, u_shadow_bias);
  vec3 albedo = u_base_color * v_color;
  if (u_has_texture > 0.5) albedo *= texture(u_base_texture, v_uv).rgb;
  frag_color = vec4(to_srgb(lit_surface(n, v, u_key_dir, albedo, vis, ndl)), 1.0);
}
