// sky_fast.vert.glsl: the fast sky, a strip of SKY_ROWS horizontal bands
// across the screen on the far plane (gl_VertexID 0 .. 2 * SKY_ROWS + 1),
// coloured per vertex from its view ray with the gradient of sky.frag.glsl.
// With no roll the gradient varies almost only with the screen's height, so
// a few bands look the same as shading every pixel, at a fraction of the cost.
uniform mat4 u_inv_view_proj;
uniform vec3 u_eye;
uniform int u_rows;

out vec3 v_color;

void main() {
  int row = gl_VertexID >> 1;
  vec2 ndc = vec2(float(gl_VertexID & 1) * 2.0 - 1.0, float(row) / float(u_rows) * 2.0 - 1.0);
  vec4 far_point = u_inv_view_proj * vec4(ndc, 1.0, 1.0);
  vec3 dir = normalize(far_point.xyz / far_point.w - u_eye);
  v_color = to_srgb(mix(SKY_HORIZON, SKY_ZENITH, sqrt(max(dir.y, 0.0))));
  gl_Position = vec4(ndc, 1.0, 1.0);
}
