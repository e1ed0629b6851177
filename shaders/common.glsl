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

vec3 to_srgb(vec3 c) { return pow(clamp(c, 0.0, 1.0), vec3(1.0 / 2.2)); }

// Fraction of the key light reaching `world` (1 = lit), from the shadow map,
// averaged over a 4x4 grid of hardware-filtered taps so the edge is soft.
float key_visibility(sampler2DShadow shadow_map, mat4 light_view_proj, vec3 world, float bias) {
  vec4 p = light_view_proj * vec4(world, 1.0);
  vec3 q = p.xyz / p.w * 0.5 + 0.5;
  if (q.x <= 0.0 || q.x >= 1.0 || q.y <= 0.0 || q.y >= 1.0 || q.z >= 1.0) return 1.0;
  vec2 texel = 1.0 / vec2(textureSize(shadow_map, 0));
  float sum = 0.0;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      vec2 o = (vec2(x, y) - 1.5) * SHADOW_SOFTNESS * texel;
      sum += texture(shadow_map, vec3(q.xy + o, q.z - bias));
    }
  return sum / 16.0;
}
