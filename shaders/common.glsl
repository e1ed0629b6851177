// common.glsl: prepended to every shader (after #version and the constants
// the C++ side defines). Colours are linear; to_srgb() encodes the result.

// The sky and the light it sheds. The horizon colour is also the colour the
// ground fades into, so the ground meets the sky without a seam.
const vec3 SKY_ZENITH = vec3(0.30, 0.42, 0.58);
const vec3 SKY_HORIZON = vec3(0.74, 0.76, 0.78);
const vec3 AMBIENT_SKY = vec3(0.36, 0.40, 0.47);
const vec3 AMBIENT_GROUND = vec3(0.20, 0.18, 0.16);
const vec3 KEY_COLOR = vec3(1.00, 0.95, 0.86);

const vec3 GROUND_ALBEDO = vec3(0.54, 0.53, 0.50);
const vec3 GRID_MINOR = vec3(0.36, 0.36, 0.35);
const vec3 GRID_MAJOR = vec3(0.20, 0.20, 0.21);

// Gamma 2.0 rather than 2.2: a square root is one instruction on llvmpipe,
// three pow() calls per pixel are not, and the difference is invisible here.
vec3 to_srgb(vec3 c) { return sqrt(clamp(c, 0.0, 1.0)); }

// Fraction of the key light reaching `world` (1 = lit), from the shadow map,
// averaged over a 2x2 grid of hardware-filtered (2x2 PCF) taps, so the edge
// is soft at a quarter of the cost of a 4x4 grid on a software rasteriser.
float key_visibility(sampler2DShadow shadow_map, mat4 light_view_proj, vec3 world, float bias) {
  vec4 p = light_view_proj * vec4(world, 1.0);
  vec3 q = p.xyz / p.w * 0.5 + 0.5;
  if (q.x <= 0.0 || q.x >= 1.0 || q.y <= 0.0 || q.y >= 1.0 || q.z >= 1.0) return 1.0;
  vec2 texel = 1.0 / vec2(textureSize(shadow_map, 0));
  float sum = 0.0;
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x) {
      vec2 o = (vec2(x, y) - 0.5) * SHADOW_SOFTNESS * texel;
      sum += texture(shadow_map, vec3(q.xy + o, q.z - bias));
    }
  return sum * 0.25;
}

// The characters' shading, capsules and skinned meshes alike. Hemispheric
// ambient (sky above, warm bounce from the ground below) keeps the side away
// from the key light readable; the key light, seen through `vis` (its
// shadow), lights the rest; a faint rim separates the silhouette from the
// background. n and v are unit vectors (the normal, towards the eye), ndl is
// max(dot(n, key_dir), 0); the result is linear.
vec3 lit_surface(vec3 n, vec3 v, vec3 key_dir, vec3 albedo, float vis, float ndl) {
  vec3 ambient = mix(AMBIENT_GROUND, AMBIENT_SKY, n.y * 0.5 + 0.5);
  vec3 h = normalize(key_dir + v);
  float spec = pow(max(dot(n, h), 0.0), 40.0) * 0.18 * vis * step(0.0, ndl);
  float rim = pow(1.0 - max(dot(n, v), 0.0), 3.0) * 0.22;
  return albedo * (ambient * 0.95 + KEY_COLOR * ndl * vis * 1.0) + KEY_COLOR * spec + AMBIENT_SKY * rim;
}
