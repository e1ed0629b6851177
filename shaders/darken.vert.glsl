// darken.vert.glsl: a rectangle on the ground (u_rect: x0, z0, x1, z1)
// around every blob shadow of the frame, so only those pixels are touched.
uniform mat4 u_view_proj;
uniform vec4 u_rect;
uniform float u_ground_y;

void main() {
  vec2 corner = vec2(float(gl_VertexID & 1), float((gl_VertexID >> 1) & 1));
  vec2 p = mix(u_rect.xy, u_rect.zw, corner);
  gl_Position = u_view_proj * vec4(p.x, u_ground_y, p.y, 1.0);
}
