// sky.vert.glsl: one triangle covering the screen (gl_VertexID 0..2) on the
// far plane, drawn last with depth test LEQUAL so that only the pixels
// nothing else covered are shaded.
out vec2 v_ndc;

void main() {
  v_ndc = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2)) * 2.0 - 1.0;
  gl_Position = vec4(v_ndc, 1.0, 1.0);
}
