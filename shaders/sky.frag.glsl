// sky.frag.glsl: a gradient from the horizon colour (which the ground fades
// into) up to the zenith, computed from each pixel's view ray.
in vec2 v_ndc;

uniform mat4 u_inv_view_proj;
uniform vec3 u_eye;

out vec4 frag_color;

void main() {
  vec4 far_point = u_inv_view_proj * vec4(v_ndc, 1.0, 1.0);
  vec3 dir = normalize(far_point.xyz / far_point.w - u_eye);
  vec3 c = mix(SKY_HORIZON, SKY_ZENITH, pow(max(dir.y, 0.0), 0.6));
  frag_color = vec4(to_srgb(c), 1.0);
}
