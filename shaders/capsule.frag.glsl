// capsule.frag.glsl: the capsules' shading (lit_surface in common.glsl, which
// the skinned meshes share), with the key light's shadow.
in vec3 v_world;
in vec3 v_normal;
in vec3 v_color;

uniform vec3 u_eye;
uniform vec3 u_key_dir;  // towards the light
uniform mat4 u_light_view_proj;
uniform sampler2DShadow u_shadow_map;
uniform float u_shadow_bias;
uniform float u_normal_offset;  // world units: pushes shadow lookups off the surface
uniform float u_shadows;        // 1 with shadows, 0 without

out vec4 frag_color;

void main() {
  vec3 n = normalize(v_normal);
  vec3 v = normalize(u_eye - v_world);
  float ndl = max(dot(n, u_key_dir), 0.0);
  float vis = 1.0;
  if (u_shadows > 0.5 && ndl > 0.0)
    vis = key_visibility(u_shadow_map, u_light_view_proj, v_world + n * u_normal_offset,
                         u_shadow_bias);
  vec3 c = lit_surface(n, v, u_key_dir, v_color, vis, ndl);
  frag_color = vec4(to_srgb(c), 1.0);
}
