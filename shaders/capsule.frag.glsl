// capsule.frag.glsl: the character's shading. Hemispheric ambient (sky above,
// warm bounce from the ground below) keeps the side away from the key light
// readable; the key light casts the shadow; a faint rim separates the
// silhouette from the background.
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
  vec3 ambient = mix(AMBIENT_GROUND, AMBIENT_SKY, n.y * 0.5 + 0.5);
  vec3 h = normalize(u_key_dir + v);
  float spec = pow(max(dot(n, h), 0.0), 40.0) * 0.18 * vis * step(0.0, ndl);
  float rim = pow(1.0 - max(dot(n, v), 0.0), 3.0) * 0.22;
  vec3 c = v_color * (ambient * 0.95 + KEY_COLOR * ndl * vis * 1.0) + KEY_COLOR * spec +
           AMBIENT_SKY * rim;
  frag_color = vec4(to_srgb(c), 1.0);
}
