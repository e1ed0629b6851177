// flat.vert.glsl: the fast ground. The floor (a tessellated square) and its
// grid lines (line segments lying on it) are lit and faded into the horizon
// per vertex, so the fragment shader only copies a colour: on llvmpipe the
// per-pixel grid of ground.frag.glsl costs more than the whole character.
// The segments are short enough that interpolating the radial fade between
// vertices is invisible.
layout(location = 0) in vec3 a_position;  // world, or [-1, 1] square units for the floor
layout(location = 1) in float a_line;     // 0 floor, 1 minor grid line, 2 major grid line

uniform mat4 u_view_proj;
uniform vec3 u_offset;  // world = u_offset + a_position * u_scale
uniform float u_scale;
uniform vec3 u_center;  // the centre of the fade (y: the ground height)
uniform float u_fade;   // distance from u_center at which the ground is gone
uniform vec3 u_eye;
uniform vec2 u_line_fade;  // eye distances beyond which minor / major lines are too dense to draw
uniform float u_lift;      // lines sit this far above the floor so that they win the depth test
uniform vec3 u_key_dir;

out vec3 v_color;

void main() {
  vec3 world = u_offset + a_position * u_scale;
  float dist_eye = length(world - u_eye);
  vec3 albedo = GROUND_ALBEDO;
  if (a_line > 1.5)
    albedo = mix(albedo, GRID_MAJOR, 0.7 * (1.0 - smoothstep(0.5 * u_line_fade.y, u_line_fade.y, dist_eye)));
  else if (a_line > 0.5)
    albedo = mix(albedo, GRID_MINOR, 0.6 * (1.0 - smoothstep(0.5 * u_line_fade.x, u_line_fade.x, dist_eye)));
  float ndl = max(u_key_dir.y, 0.0);
  vec3 c = albedo * (AMBIENT_SKY * 1.2 + KEY_COLOR * ndl * 0.85);
  float fade = smoothstep(u_fade * 0.3, u_fade, length(world.xz - u_center.xz));
  v_color = to_srgb(mix(c, SKY_HORIZON, fade));
  if (a_line > 0.5) world.y += u_lift;
  gl_Position = u_view_proj * vec4(world, 1.0);
}
