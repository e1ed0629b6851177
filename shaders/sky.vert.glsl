// sky.vert.glsl: one triangle covering the screen (gl_VertexID 0..2).
out vec2 v_ndc;

void main() {
  v_ndc = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2)) * 2.0 - 1.0;
  gl_Position = vec4(v_ndc, 0.0, 1.0);
}
