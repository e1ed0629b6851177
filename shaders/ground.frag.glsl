// ground.frag.glsl: the floor the feet are judged against. An anti-aliased
// grid (minor lines every u_grid, major every 5) shows where the feet are and
// how far they travel; the key light's shadow and soft contact shadows of the
// joints nearest the floor show when a foot touches and whether it slides.
in vec3 v_world;

uniform vec3 u_center;
uniform float u_grid;
uniform float u_fade;  // distance from u_center at which the ground is gone
uniform vec3 u_key_dir;
uniform mat4 u_light_view_proj;
uniform sampler2DShadow u_shadow_map;
uniform float u_shadow_bias;
uniform float u_shadows;
uniform vec4 u_contacts[MAX_CONTACTS];  // xyz centre, w radius
uniform int u_contact_count;

out vec4 frag_color;

// 1 on a line of the unit grid over `coord`, 0 between lines, about
// `width` pixels wide whatever the distance; lines too dense to draw fade.
float grid_line(vec2 coord, float width) {
  vec2 w = fwidth(coord);
  vec2 g = abs(fract(coord - 0.5) - 0.5) / max(w, vec2(1e-6));
  float line = 1.0 - min(min(g.x, g.y) / width, 1.0);
  return line * (1.0 - smoothstep(0.15, 0.5, max(w.x, w.y)));
}

void main() {
  vec2 p = v_world.xz;
  vec3 albedo = GROUND_ALBEDO;
  albedo = mix(albedo, GRID_MINOR, grid_line(p / u_grid, 1.0) * 0.6);
  albedo = mix(albedo, GRID_MAJOR, grid_line(p / (u_grid * 5.0), 1.4) * 0.7);

  float vis = 1.0;
  float ao = 1.0;
  if (u_shadows > 0.5) {
    vis = key_visibility(u_shadow_map, u_light_view_proj, v_world, u_shadow_bias);
    // Occlusion of the sky by a sphere above a plane (solid-angle estimate
    // cos(theta) r^2 / d^2), multiplied over the nearby joints.
    for (int i = 0; i < u_contact_count; ++i) {
      vec3 d = u_contacts[i].xyz - v_world;
      float l2 = max(dot(d, d), 1e-12);
      float r = u_contacts[i].w;
      ao *= 1.0 - clamp(d.y * inversesqrt(l2) * (r * r) / l2, 0.0, 1.0) * 0.85;
    }
  }
  float ndl = max(u_key_dir.y, 0.0);
  vec3 c = albedo * (AMBIENT_SKY * 1.2 * ao + KEY_COLOR * ndl * vis * 0.85 * mix(1.0, ao, 0.5));
  float fade = smoothstep(u_fade * 0.3, u_fade, length(p - u_center.xz));
  frag_color = vec4(to_srgb(mix(c, SKY_HORIZON, fade)), 1.0);
}
