// blob.frag.glsl: how much light a soft capsule shadow leaves, written to
// the alpha channel only and combined with MIN blending, so overlapping
// blobs never darken twice; a later pass multiplies the colour by it.
in vec2 v_xz;
flat in vec4 v_segment;
flat in vec2 v_radius_strength;

out vec4 frag_color;

void main() {
  vec2 a = v_segment.xy, b = v_segment.zw;
  vec2 ab = b - a;
  float t = clamp(dot(v_xz - a, ab) / max(dot(ab, ab), 1e-12), 0.0, 1.0);
  float q = length(v_xz - a - ab * t) / v_radius_strength.x;
  float shade = v_radius_strength.y * (1.0 - smoothstep(0.35, 1.0, q));
  frag_color = vec4(0.0, 0.0, 0.0, 1.0 - shade);
}
